import numpy as np
import pytest

from safeadmit_drake.laws.admittance import admittance_command
from safeadmit_drake.laws.invariance_control import (
    axis_invariance_command,
    box_invariance_values,
    invariance_command,
)

GAMMA = -2.0
PULL_BACK = 100.0


def _phi_after(delta, u, xi, xi_dot, k, k_dot, k_ddot):
    """Φ (upper, lower) after ``delta`` seconds of ``ξ̈ = u`` and a bound moving with ``k̈``."""
    xi_next = xi + delta * xi_dot + 0.5 * delta**2 * u
    xi_dot_next = xi_dot + delta * u
    k_next = k + delta * k_dot + 0.5 * delta**2 * k_ddot
    return box_invariance_values(xi_next, xi_dot_next, k_next, k_dot + delta * k_ddot, GAMMA)


def _boundary_state(side, h_dot, k, k_dot):
    """A state with Φ = 0 on the ``side`` constraint of a single axis."""
    h = h_dot**2 / (2 * GAMMA) if h_dot > 0 else 0.0
    if side == "upper":
        return np.array([k + h]), np.array([k_dot + h_dot])
    return np.array([-k - h]), np.array([-k_dot - h_dot])


@pytest.mark.parametrize("side", ["upper", "lower"])
@pytest.mark.parametrize("h_dot", [0.3, 0.05, 0.0, -0.1])
@pytest.mark.parametrize("u_nom", [-5.0, 0.0, 0.5, 3.0, 20.0])
@pytest.mark.parametrize("k_ddot", [0.0056, -0.5])
@pytest.mark.parametrize("blend_band", [None, 0.01])
def test_corrective_input_holds_phi_on_the_boundary(side, h_dot, u_nom, k_ddot, blend_band):
    k, k_dot, k_ddot = np.array([0.25]), np.array([-0.0075]), np.array([k_ddot])
    xi, xi_dot = _boundary_state(side, h_dot, k[0], k_dot[0])
    phi = box_invariance_values(xi, xi_dot, k, k_dot, GAMMA)[0 if side == "upper" else 1]
    np.testing.assert_allclose(phi, 0.0, atol=1e-15)
    signed_u_nom = np.array([u_nom if side == "upper" else -u_nom])
    terms = invariance_command(signed_u_nom, xi, xi_dot, k, k_dot, k_ddot, GAMMA, PULL_BACK, blend_band)
    h_ddot = (terms.u - k_ddot) if side == "upper" else (-terms.u - k_ddot)
    if h_dot > 0:
        assert h_ddot[0] <= GAMMA + 1e-12
    delta = 1e-6
    phi_next = _phi_after(delta, terms.u, xi, xi_dot, k, k_dot, k_ddot)[0 if side == "upper" else 1]
    assert phi_next[0] / delta <= 1e-5


@pytest.mark.parametrize("h_dot", [0.2, -0.2])
def test_pull_back_drives_phi_down_once_positive(h_dot):
    k, k_dot, k_ddot = np.array([0.25]), np.zeros(1), np.zeros(1)
    xi, xi_dot = np.array([0.251]), np.array([h_dot])
    phi = box_invariance_values(xi, xi_dot, k, k_dot, GAMMA)[0]
    assert phi[0] > 0
    terms = invariance_command(np.array([1.0]), xi, xi_dot, k, k_dot, k_ddot, GAMMA, PULL_BACK)
    delta = 1e-6
    phi_next = _phi_after(delta, terms.u, xi, xi_dot, k, k_dot, k_ddot)[0]
    assert (phi_next[0] - phi[0]) / delta < -1e-3


def test_nominal_input_passes_inside_the_set():
    xi, xi_dot = np.array([0.1, -0.2]), np.array([0.05, -0.05])
    k, zero = np.array([0.25, 0.35]), np.zeros(2)
    u_nom = np.array([3.0, -3.0])
    terms = invariance_command(u_nom, xi, xi_dot, k, zero, zero, GAMMA, PULL_BACK)
    assert np.all(np.maximum(terms.phi_upper, terms.phi_lower) < 0)
    np.testing.assert_array_equal(terms.u, u_nom)


def test_blended_input_is_nominal_below_the_band_and_mixed_inside_it():
    k, zero = np.array([0.25]), np.zeros(1)
    u_nom = np.array([1.0])
    far = invariance_command(u_nom, np.array([0.23]), zero, k, zero, zero, GAMMA, PULL_BACK, 0.01)
    mixed = invariance_command(u_nom, np.array([0.245]), zero, k, zero, zero, GAMMA, PULL_BACK, 0.01)
    np.testing.assert_array_equal(far.u, u_nom)
    np.testing.assert_allclose(mixed.u, 0.5 * u_nom + 0.5 * GAMMA)


def _sampled_run(period, duration, disturbance):
    """One axis ``ξ̈ = u + d`` under a 2 N push toward ``k_c = 0.25``; ``u`` held per sample."""
    dt = 1e-4
    hold = int(round(period / dt))
    xi, xi_dot, u = 0.1, 0.0, 0.0
    k, zero = np.array([0.25]), np.zeros(1)
    heights, corrective = [], []
    for step in range(int(round(duration / dt))):
        if step % hold == 0:
            u_nom = admittance_command(xi - 0.1, xi_dot, 2.0, 1.0, 15.0, 10.0)
            terms = invariance_command(
                np.array([u_nom]), np.array([xi]), np.array([xi_dot]), k, zero, zero, GAMMA, PULL_BACK
            )
            u = terms.u[0]
            corrective.append(u != u_nom)
        xi_dot += dt * (u + disturbance(step * dt))
        xi += dt * xi_dot
        heights.append(xi - 0.25)
    return np.array(heights), np.array(corrective)


@pytest.mark.parametrize("disturbance", [lambda t: 0.0, lambda t: 0.1 * np.sin(50 * t) + 0.05])
def test_sampled_switch_keeps_the_box_and_chatters(disturbance):
    heights, corrective = _sampled_run(1e-3, 4.0, disturbance)
    assert np.max(heights) < 2e-4
    assert np.max(heights) > -1e-3
    switches = np.count_nonzero(np.diff(corrective.astype(int)))
    assert switches > 100


@pytest.mark.parametrize("blend_band", [None, 0.01])
def test_the_axis_path_returns_the_command_and_both_invariance_values(blend_band):
    rng = np.random.default_rng(3)
    for _ in range(200):
        u_nom, xi, xi_dot, k_dot, k_ddot = rng.normal(size=(5, 3)) * [[2.0], [0.2], [0.3], [0.01], [0.01]]
        k = rng.uniform(0.2, 0.4, size=3)
        values = [v.tolist() for v in (u_nom, xi, xi_dot, k, k_dot, k_ddot)]
        u, phi_upper, phi_lower = axis_invariance_command(*values, GAMMA, PULL_BACK, blend_band)
        terms = invariance_command(u_nom, xi, xi_dot, k, k_dot, k_ddot, GAMMA, PULL_BACK, blend_band)
        assert isinstance(u, list)
        np.testing.assert_array_equal(u, terms.u)
        phi = box_invariance_values(xi, xi_dot, k, k_dot, GAMMA)
        np.testing.assert_array_equal((phi_upper, phi_lower), phi)
