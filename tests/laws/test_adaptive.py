import numpy as np
import pytest

from safeadmit_drake.laws.adaptive import (
    active_entries,
    active_gain,
    adaptation_matrix,
    per_axis_lyapunov,
    switched_gain_rates,
)
from safeadmit_drake.laws.admittance import admittance_matrices
from safeadmit_drake.laws.lyapunov import PAPER_LYAPUNOV


def test_rate_cancels_the_lyapunov_cross_term():
    # V = ½ e_aᵀ𝒫e_a + ½ tr(K̃ᵀΓ⁻¹K̃): the law makes e_aᵀ𝒫B_aK̃E + tr(K̃ᵀΓ⁻¹K̇) = 0.
    rng = np.random.default_rng(3)
    _, B = admittance_matrices([1.0, 2.0], [15, 15], [10, 10])
    P = per_axis_lyapunov(PAPER_LYAPUNOV, 2)
    gamma = np.array([10.0, 8.0])
    for _ in range(20):
        e_a, E = rng.normal(size=(2, 4))
        K_tilde = rng.normal(size=(2, 4))
        K_dot = switched_gain_rates(adaptation_matrix(gamma, B, P), e_a, E, [1, 1])[0]
        cross = e_a @ P @ B @ K_tilde @ E
        trace = np.trace(K_tilde.T @ np.diag(1 / gamma) @ K_dot)
        np.testing.assert_allclose(cross + trace, 0, atol=1e-9)


def test_per_axis_lyapunov_orders_states_as_e_then_e_dot():
    P = per_axis_lyapunov(PAPER_LYAPUNOV, 2)
    assert P[0, 0] == P[1, 1] == 244.4
    assert P[0, 2] == P[1, 3] == 35.05
    assert P[0, 1] == P[0, 3] == 0


def test_active_gain_takes_each_row_from_its_axis_mode():
    K1 = np.zeros((2, 4))
    K2 = np.arange(8.0).reshape(2, 4) + 1
    gain = active_gain(np.stack([K1, K2]), [2, 1])
    np.testing.assert_array_equal(gain[0], K2[0])
    np.testing.assert_array_equal(gain[1], K1[1])


def test_adaptation_matrix_is_gamma_times_b_transpose_p():
    _, B = admittance_matrices([1.0, 2.0], [15, 15], [10, 10])
    P = per_axis_lyapunov(PAPER_LYAPUNOV, 2)
    np.testing.assert_allclose(adaptation_matrix([10.0, 8.0], B, P), np.diag([10.0, 8.0]) @ B.T @ P)


def test_switched_rates_match_a_hand_computation():
    # m = 1, B_a = [0; 1/2], P = [[3, 1], [1, 2]], Γ = 4: Γ B_aᵀ P = [2, 4].
    adaptation = adaptation_matrix([4.0], np.array([[0.0], [0.5]]), np.array([[3.0, 1.0], [1.0, 2.0]]))
    np.testing.assert_array_equal(adaptation, [[2.0, 4.0]])
    # e_a = [0.5, 0.25]: Γ B_aᵀ P e_a = 2·0.5 + 4·0.25 = 2, so K̇ = -2 Eᵀ = [-4, -6] for E = [2, 3].
    rates = switched_gain_rates(adaptation, np.array([0.5, 0.25]), np.array([2.0, 3.0]), [2])
    np.testing.assert_array_equal(rates, [[[0.0, 0.0]], [[-4.0, -6.0]]])


@pytest.mark.parametrize("mode", [[1, 1], [2, 1], [1, 2], [2, 2], [2.0, 1.0]])
def test_only_the_active_rows_integrate(mode):
    rng = np.random.default_rng(5)
    _, B = admittance_matrices([1.0, 2.0], [15, 15], [10, 10])
    adaptation = adaptation_matrix([10.0, 8.0], B, per_axis_lyapunov(PAPER_LYAPUNOV, 2))
    e_a, E = rng.normal(size=(2, 4))
    rates = switched_gain_rates(adaptation, e_a, E, mode)
    assert rates.shape == (2, 2, 4)
    law = -np.outer(adaptation @ e_a, E)  # negated after the product, not before: equal to rounding
    for i in range(2):
        active = int(mode[i]) - 1
        np.testing.assert_allclose(rates[active, i], law[i], rtol=1e-14, atol=0)
        np.testing.assert_array_equal(rates[1 - active, i], 0.0)
    # The rows that adapt are the rows the applied gain takes.
    np.testing.assert_allclose(active_gain(rates, mode), law, rtol=1e-14, atol=0)


@pytest.mark.parametrize("m", [1, 2, 3])
def test_active_entries_pick_the_applied_gain_from_the_flat_estimates(m):
    import itertools

    estimates = np.arange(2 * m * 2 * m, dtype=float).reshape(2, m, 2 * m)
    for mode in itertools.product((1.0, 2.0), repeat=m):
        picked = estimates.ravel()[active_entries(np.array(mode))]
        rows = np.stack([estimates[int(p) - 1, i] for i, p in enumerate(mode)])  # row i of K_{p_i}
        np.testing.assert_array_equal(picked, rows.ravel())
        np.testing.assert_array_equal(active_gain(estimates, mode), rows)
