import numpy as np
import pytest
from scipy.linalg import expm

from safeadmit_drake.laws.admittance import second_order_matrix
from safeadmit_drake.laws.envelope import envelope_terms, error_envelope


def _numeric_peaks(stiffness, damping):
    """Peaks over t of e_a(t) = ∫₀ᵗ exp(A τ) B dτ for a unit disturbance."""
    A = second_order_matrix([stiffness], [damping])
    B = np.array([0.0, 1.0])
    t = np.linspace(0, 20, 20001)
    # ∫₀ᵗ e^{Aτ} dτ B = A⁻¹ (e^{At} - I) B
    responses = np.array([np.linalg.solve(A, (expm(A * s) - np.eye(2)) @ B) for s in t])
    return responses.max(axis=0), t[np.argmax(responses[:, 1])]


@pytest.mark.parametrize("stiffness, damping", [(10, 15), (40, 50), (5, 8), (20, 25)])
def test_envelope_terms_match_the_integrated_response(stiffness, damping):
    position, beta, t_s = envelope_terms([stiffness], [damping])
    (peak_position, peak_velocity), t_peak = _numeric_peaks(stiffness, damping)
    # The 1 ms grid (expm, exact to rounding) misses the velocity peak by at most dt/2, so its
    # maximum is low by at most ½ |v''/v| (dt/2)² = ½ k (dt/2)² ≤ 5e-6 (k ≤ 40) and its time off by
    # dt/2; the position's supremum 1/k is approached only as e^{-0.68 t}: low by 1.3e-6 at 20 s.
    np.testing.assert_allclose(position, peak_position, rtol=1e-3)
    np.testing.assert_allclose(beta, peak_velocity, rtol=1e-5)
    np.testing.assert_allclose(t_s, t_peak, atol=2e-3)


def test_the_papers_numbers():
    # Simulation section: D̄ = 0.15/10 = 0.015; β1 = 0.0599 at t_s = 0.222 s (mode 1).
    position, beta, t_s = envelope_terms([10], [15])
    np.testing.assert_allclose(position, 0.1)
    np.testing.assert_allclose(beta, 0.0599, atol=5e-5)
    np.testing.assert_allclose(t_s, 0.222, atol=5e-4)
    position2, beta2, t_s2 = envelope_terms([40], [50])
    np.testing.assert_allclose([position2[0], beta2[0], t_s2[0]], [0.025, 0.0190, 0.085], atol=5e-4)
    modes = [(np.array([10, 10]), np.array([15, 15])), (np.array([40, 40]), np.array([50, 50]))]
    assert error_envelope(0.15, modes) == pytest.approx(0.015)


def test_complex_poles_are_rejected():
    with pytest.raises(ValueError, match="real distinct poles"):
        envelope_terms([10], [2])
