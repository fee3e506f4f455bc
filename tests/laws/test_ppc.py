import numpy as np
import pytest

from safeadmit_drake.laws.ppc import performance_function, ppc_command

FUNNEL = (0.05, 0.01, 1.0)
GAINS = (2.0, 20.0)


@pytest.mark.parametrize("t", [0.0, 0.3, 1.0, 4.0])
def test_performance_function_and_derivatives(t):
    h = 1e-5
    rho, rho_dot, rho_ddot = performance_function(t, *FUNNEL)
    assert 0.01 < rho <= 0.05
    plus, minus = performance_function(t + h, *FUNNEL), performance_function(t - h, *FUNNEL)
    # Central differences: truncation h²/6 |ρ'''/ρ'| = 2e-11 (rate 1/s), rounding ε ρ / (h |ρ̇|) ≤ 2e-10.
    np.testing.assert_allclose(rho_dot, (plus[0] - minus[0]) / (2 * h), rtol=1e-6)
    np.testing.assert_allclose(rho_ddot, (plus[1] - minus[1]) / (2 * h), rtol=1e-6)


def _lyapunov(e, e_dot, t):
    """``V = (ε² + z₂²)/2`` of the module docstring."""
    rho, rho_dot, _ = performance_function(t, *FUNNEL)
    xi_n = e / rho
    epsilon = np.arctanh(xi_n)
    r = 1.0 / (rho * (1.0 - xi_n**2))
    z2 = e_dot - (e * rho_dot / rho - GAINS[0] * epsilon / r)
    return 0.5 * (epsilon**2 + z2**2), epsilon, z2


@pytest.mark.parametrize("seed", range(8))
def test_lyapunov_function_decreases_without_disturbance(seed):
    rng = np.random.default_rng(seed)
    t = rng.uniform(0.0, 3.0)
    rho_terms = performance_function(t, *FUNNEL)
    e = rng.uniform(-0.95, 0.95) * rho_terms[0]
    e_dot = rng.uniform(-0.2, 0.2)
    xi_r_ddot = rng.uniform(-1.0, 1.0)
    u = ppc_command([e], [e_dot], [xi_r_ddot], *rho_terms, *GAINS).u[0]
    e_ddot = u - xi_r_ddot
    h = 1e-7
    V_plus = _lyapunov(e + h * e_dot + 0.5 * h * h * e_ddot, e_dot + h * e_ddot, t + h)[0]
    V_minus = _lyapunov(e - h * e_dot + 0.5 * h * h * e_ddot, e_dot - h * e_ddot, t - h)[0]
    _, epsilon, z2 = _lyapunov(e, e_dot, t)
    bound = -GAINS[0] * epsilon**2 - GAINS[1] * z2**2
    # Central difference at h = 1e-7 along the second-order Taylor step: truncation O(h²), rounding
    # ε V / h ≈ 1e-9 V (measured ≤ 7e-9 relative).
    np.testing.assert_allclose((V_plus - V_minus) / (2 * h), bound, rtol=1e-3, atol=1e-6)


@pytest.mark.parametrize("fraction", [0.0, 0.5, 0.998, 1.0, 1.2, 20.0, -1.0, -3.0])
def test_finite_at_and_beyond_the_funnel_edge(fraction):
    rho, rho_dot, rho_ddot = performance_function(2.0, *FUNNEL)
    terms = ppc_command([fraction * rho], [0.1], [0.0], rho, rho_dot, rho_ddot, *GAINS)
    assert np.all(np.isfinite(terms.u))
    np.testing.assert_allclose(terms.normalized_error, [fraction])
    assert terms.clipped[0] == (abs(fraction) > 0.999)


def _simulate(e0, duration, dt, disturbance):
    """``ë = u - ξ̈_r + d`` by semi-implicit Euler against a swinging reference."""
    e, e_dot = e0, 0.0
    ratios, clips = [], 0
    for step in range(int(round(duration / dt))):
        t = step * dt
        xi_r_ddot = -0.8 * np.sin(2.0 * t)
        terms = ppc_command([e], [e_dot], [xi_r_ddot], *performance_function(t, *FUNNEL), *GAINS)
        ratios.append(terms.normalized_error[0])
        clips += int(terms.clipped[0])
        e_dot += dt * (terms.u[0] - xi_r_ddot + disturbance(t))
        e += dt * e_dot
    return np.array(ratios), clips


@pytest.mark.parametrize("e0", [0.0, 0.04, -0.045])
def test_error_stays_in_the_shrinking_funnel_under_the_paper_disturbance(e0):
    noise = np.random.default_rng(1).uniform(0.0, 1.0, size=4001)
    ratios, clips = _simulate(
        e0, 4.0, 1e-3, lambda t: 0.1 * np.sin(50 * t) + 0.05 * noise[int(t * 1000)] + 0.1
    )
    assert clips == 0
    assert np.max(np.abs(ratios)) < 1.0


def test_funnel_holds_a_disturbance_that_drives_the_error_near_its_edge():
    ratios, clips = _simulate(0.0, 4.0, 2e-4, lambda t: 20.0 * (1.0 + 0.5 * np.sin(50 * t)))
    assert clips == 0
    assert 0.5 < np.max(np.abs(ratios)) < 1.0
