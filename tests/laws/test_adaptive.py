import numpy as np

from safeadmit_drake.laws.adaptive import active_gain, adaptive_gain_rate, per_axis_lyapunov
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
        K_dot = adaptive_gain_rate(gamma, B, P, e_a, E)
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
