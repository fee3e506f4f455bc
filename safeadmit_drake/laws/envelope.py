"""Error envelope ``D̄`` of the tracking error (eq.errorbound, eq.errorset)."""

import numpy as np


def envelope_terms(stiffness, damping):
    """Per-axis peaks of the unit-disturbance error response of eq.errorbound.

    For ``A = [[0, 1], [k1, k2]]`` with ``k1 = -stiffness``, ``k2 = -damping``:
    ``Δ = sqrt(k2² + 4 k1)``, ``λ1,2 = (k2 ∓ Δ)/2``. The position row rises
    monotonically to ``-1/k1``; the velocity row peaks at
    ``t_s = ln(λ2/λ1)/(λ1 - λ2)`` with value ``β = (e^{λ2 t_s} - e^{λ1 t_s})/Δ``.

    Returns
    -------
    position_peak, beta, t_s : ndarray
        One entry per axis.
    """
    k1 = -np.asarray(stiffness, dtype=float)
    k2 = -np.asarray(damping, dtype=float)
    discriminant = k2**2 + 4.0 * k1
    if np.any(discriminant <= 0):
        raise ValueError("eq.errorbound needs real distinct poles (damping² > 4 stiffness)")
    delta = np.sqrt(discriminant)
    lam1 = (k2 - delta) / 2.0
    lam2 = (k2 + delta) / 2.0
    t_s = np.log(lam2 / lam1) / (lam1 - lam2)
    beta = (np.exp(lam2 * t_s) - np.exp(lam1 * t_s)) / delta
    return -1.0 / k1, beta, t_s


def error_envelope(disturbance_bound, modes):
    """``D̄ = max(D [-1/k_11 … -1/k_m1, β_1 … β_m])`` of eq.errorset.

    Parameters
    ----------
    disturbance_bound : float
        ``D`` with ``‖B_a‖‖K̃_p‖‖E‖ ≤ D``.
    modes : sequence of (stiffness, damping)
        Every reference mode; the largest envelope over them is returned
        (the slowest, compliant mode sets it).
    """
    peaks = [np.concatenate(envelope_terms(k, d)[:2]) for k, d in modes]
    return float(disturbance_bound * np.max(peaks))
