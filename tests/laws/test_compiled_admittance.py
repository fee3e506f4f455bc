"""The continuous admittance controller's compiled torque against eq.erroradmittance and eq.controlinput."""

import numpy as np
import pytest

from safeadmit_drake.arms.task_space import TaskSpaceModel, TaskSpaceState
from safeadmit_drake.laws.admittance import admittance_command
from safeadmit_drake.laws.compiled_admittance import admittance_input, mapped_torque, square_torque

EPS = np.finfo(float).eps
TOLERANCE = 1e-3


def _laws(rng, m):
    """``(E, f, K, mass, damping, stiffness)`` and ``u`` from admittance_command."""
    E, f, K = rng.normal(size=2 * m), rng.normal(size=m), rng.normal(size=(m, 2 * m))
    mass, damping, stiffness = rng.uniform(1, 3, m), rng.uniform(5, 20, m), rng.uniform(10, 50, m)
    u = admittance_command(E[:m], E[m:], K @ E + f, mass, damping, stiffness)
    return (E, f, K.ravel(), mass, damping, stiffness), u


def _close(got, expected):
    np.testing.assert_allclose(got, expected, rtol=64 * EPS, atol=64 * EPS * np.abs(expected).max())


@pytest.mark.parametrize("seed", range(20))
def test_the_square_torque_is_the_computed_torque_of_the_command(seed):
    """``[τ; u]`` of a 2 × 2 arm: u of eq.erroradmittance, τ = M J⁻¹(u - J̇q̇) + h - Jᵀ f."""
    rng = np.random.default_rng(seed)
    laws, u = _laws(rng, 2)
    J = rng.normal(size=(2, 2)) + 2 * np.eye(2)
    M = np.eye(2) + 0.1 * rng.normal(size=(2, 2))
    state = TaskSpaceState(
        position=np.zeros(2),
        velocity=np.zeros(2),
        jacobian=J,
        bias_acceleration=rng.normal(size=2),
        mass_matrix=M,
        bias_force=rng.normal(size=2),
        v=np.zeros(2),
    )
    out = square_torque(*laws, J, state.bias_acceleration, M, state.bias_force, TOLERANCE)
    assert out[-1] == 0.0
    _close(out[2:4], u)
    _close(out[:2], TaskSpaceModel.computed_torque(state, u, laws[1]))


def test_the_square_torque_hands_a_near_singular_jacobian_back():
    """``|det J| ≤ tol ‖J‖_F``: status 1, so the controller takes the path that raises."""
    laws, _ = _laws(np.random.default_rng(0), 2)
    J = np.array([[1.0, 2.0], [0.5, 1.0 + 1e-5]])
    out = square_torque(*laws, J, np.zeros(2), np.eye(2), np.zeros(2), TOLERANCE)
    assert out[-1] == 1.0


@pytest.mark.parametrize("seed", range(20))
def test_the_mapped_torque_is_the_torque_map_of_the_command(seed):
    """``τ = T_u u + τ₀ - Jᵀ f`` of a redundant arm's compiled map, as computed_torque takes it."""
    rng = np.random.default_rng(seed)
    m, n = 3, 7
    laws, u = _laws(rng, m)
    T_u, tau0, J = rng.normal(size=(n, m)), rng.normal(size=n), rng.normal(size=(m, n))
    state = TaskSpaceState(
        position=np.zeros(m),
        velocity=np.zeros(m),
        jacobian=J,
        bias_acceleration=np.zeros(m),
        mass_matrix=np.eye(n),
        bias_force=np.zeros(n),
        v=np.zeros(n),
        torque_map=(T_u, tau0),
    )
    out = mapped_torque(*laws, T_u, tau0, J)
    _close(out[n : n + m], u)
    _close(out[:n], TaskSpaceModel.computed_torque(state, u, laws[1]))
    _close(admittance_input(*laws), u)
