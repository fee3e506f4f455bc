import numpy as np
import pytest

from safeadmit_drake.laws.ablf import ablf_command

GAINS = (5.0, 20.0, 1e-3)


def _reference(t):
    return 0.05 + 0.12 * np.sin(1.3 * t), 0.156 * np.cos(1.3 * t), -0.2028 * np.sin(1.3 * t)


def _bound(t):
    return 0.3 + 0.03 * np.sin(2.0 * t), 0.06 * np.cos(2.0 * t), -0.12 * np.sin(2.0 * t)


def _command(xi, xi_dot, t, clip=0.999):
    return ablf_command(
        np.atleast_1d(xi), np.atleast_1d(xi_dot), *_reference(t), *_bound(t), *GAINS, clip=clip
    )


def _lyapunov(xi, xi_dot, t):
    """``V₂ = V₁ + z₂²/2`` of the asymmetric BLF (module docstring)."""
    xi_r, xi_r_dot, _ = _reference(t)
    k_c, k_c_dot, _ = _bound(t)
    k_b, k_a = k_c - xi_r, k_c + xi_r
    z1 = xi - xi_r
    k = k_b if z1 > 0 else k_a
    rate_a = (k_c_dot + xi_r_dot) / k_a
    rate_b = (k_c_dot - xi_r_dot) / k_b
    k_bar = np.sqrt(rate_a**2 + rate_b**2 + GAINS[2])
    z2 = xi_dot - (xi_r_dot - (GAINS[0] + k_bar) * z1)
    return 0.5 * np.log(k * k / (k * k - z1 * z1)) + 0.5 * z2 * z2, z1, z2, k


@pytest.mark.parametrize("seed", range(8))
def test_lyapunov_function_decreases_without_disturbance(seed):
    rng = np.random.default_rng(seed)
    t = rng.uniform(0.0, 5.0)
    xi_r, _, _ = _reference(t)
    k_c, _, _ = _bound(t)
    xi = rng.uniform(-k_c, k_c) * 0.95 + 0.05 * xi_r
    xi_dot = rng.uniform(-0.5, 0.5)
    u = _command(xi, xi_dot, t).u[0]
    h = 1e-6
    V_plus = _lyapunov(xi + h * xi_dot + 0.5 * h * h * u, xi_dot + h * u, t + h)[0]
    V_minus = _lyapunov(xi - h * xi_dot + 0.5 * h * h * u, xi_dot - h * u, t - h)[0]
    V, z1, z2, k = _lyapunov(xi, xi_dot, t)
    zeta = z1 / (k * k - z1 * z1)
    bound = -GAINS[0] * zeta * z1 - GAINS[1] * z2 * z2
    assert (V_plus - V_minus) / (2 * h) <= bound + 1e-4 * (1 + abs(bound))


@pytest.mark.parametrize("fraction", [0.5, 0.998, 1.0, 1.001, 1.5, 10.0, -0.998, -1.0, -4.0])
def test_finite_at_and_through_the_barrier_edge(fraction):
    t = 0.7
    xi_r, _, _ = _reference(t)
    k_c, _, _ = _bound(t)
    distance = k_c - xi_r if fraction > 0 else k_c + xi_r
    terms = _command(xi_r + fraction * distance, 0.3, t)
    assert np.all(np.isfinite(terms.u))
    np.testing.assert_allclose(terms.barrier_argument, abs(fraction) * np.sign(fraction))
    assert terms.clipped[0] == (abs(fraction) > 0.999)


def test_edge_pushes_back_inward():
    t = 0.7
    xi_r, _, _ = _reference(t)
    k_c, _, _ = _bound(t)
    outward = _command(xi_r + 0.99 * (k_c - xi_r), 0.0, t).u[0]
    inward = _command(xi_r - 0.99 * (k_c + xi_r), 0.0, t).u[0]
    assert outward < -100.0
    assert inward > 100.0


def _simulate(xi0, duration, dt, disturbance):
    """``ξ̈ = u + d`` by semi-implicit Euler, reference at rest near the edge."""
    xi, xi_dot = xi0, 0.0
    k = np.array([0.25])
    zero = np.zeros(1)
    arguments, clips = [], 0
    for step in range(int(round(duration / dt))):
        terms = ablf_command([xi], [xi_dot], [0.22], zero, zero, k, zero, zero, *GAINS)
        assert np.all(np.isfinite(terms.u))
        arguments.append(terms.barrier_argument[0])
        clips += int(terms.clipped[0])
        xi_dot += dt * (terms.u[0] + disturbance(step * dt))
        xi += dt * xi_dot
    return np.array(arguments), clips


def test_barrier_holds_against_an_outward_disturbance():
    arguments, clips = _simulate(0.22, 3.0, 1e-4, lambda t: 0.15 + 0.1 * np.sin(50 * t))
    assert clips == 0
    assert np.max(np.abs(arguments)) < 0.05


def test_recovers_from_a_start_outside_the_barrier():
    arguments, clips = _simulate(0.26, 0.2, 1e-5, lambda t: 0.0)
    assert arguments[0] > 1.0
    assert clips > 0
    assert abs(arguments[-1]) < 1.0
