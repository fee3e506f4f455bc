"""Prescribed-performance funnel control of a reference (PPC baseline).

Baseline (ii) of the paper's comparison, Meng and Lin, J. Syst. Eng.
Electron. 35(2) 2024 (``meng2024adaptive``). No text of that paper was
available; the law is RECONSTRUCTED as the standard
Bechlioulis–Rovithakis prescribed-performance control (IEEE TAC 2008) with
a backstepping step, per task axis on ``ξ̈ = u`` (eq.controlinput), for the
tracking error ``e = ξ - ξ_r`` to the admittance reference:

- performance function ``ρ(t) = (ρ₀ - ρ_∞) e^{-l t} + ρ_∞`` and the
  symmetric funnel ``|e| < ρ``;
- normalised error ``ξ_n = e/ρ``, transformed error ``ε = atanh(ξ_n)``,
  ``r = 1/(ρ(1 - ξ_n²))`` so that ``ε̇ = r (ė - e ρ̇/ρ)``;
- virtual control ``α_e = e ρ̇/ρ - (k₁/r) ε``, ``z₂ = ė - α_e``;
- ``u = ξ̈_r + α̇_e - k₂ z₂ - r ε`` with
  ``α̇_e = ė ρ̇/ρ + e(ρ̈/ρ - ρ̇²/ρ²) - k₁[(ė - e ρ̇/ρ) + ε(ρ̇(1 - ξ_n²) - 2ρ ξ_n ξ̇_n)]``,
  ``ξ̇_n = (ė - e ρ̇/ρ)/ρ``;

which gives ``V̇ = -k₁ ε² - k₂ z₂² + z₂ d`` for ``V = (ε² + z₂²)/2``: ``ε``
stays finite, hence ``|e| < ρ``, while the disturbance ``d`` is dominated.

``atanh`` is singular at the funnel edge, so ``ξ_n`` is clipped to
``±clip`` (and ``e`` to ``±clip ρ``) before the law is formed, and every
clip is reported.
"""

import dataclasses
import math

import numpy as np


@dataclasses.dataclass
class PpcTerms:
    """The PPC law's output at one state, per axis.

    Attributes
    ----------
    u : ndarray
        Task acceleration command.
    normalized_error : ndarray
        ``e/ρ`` before clipping; inside ``(-1, 1)`` while in the funnel.
    clipped : ndarray of bool
        Axes whose ``e/ρ`` was clipped.
    """

    u: np.ndarray
    normalized_error: np.ndarray
    clipped: np.ndarray


def performance_function(t, rho_initial, rho_final, decay_rate):
    """``(ρ, ρ̇, ρ̈)`` of ``ρ(t) = (ρ₀ - ρ_∞) e^{-l t} + ρ_∞`` at time ``t``."""
    transient = (rho_initial - rho_final) * math.exp(-decay_rate * t)
    return transient + rho_final, -decay_rate * transient, decay_rate * decay_rate * transient


def ppc_command(e, e_dot, xi_r_ddot, rho, rho_dot, rho_ddot, k1, k2, clip=0.999):
    """The PPC backstepping command ``u`` of the module docstring, elementwise.

    Parameters
    ----------
    e, e_dot : array_like
        Tracking error ``ξ - ξ_r`` and its derivative.
    xi_r_ddot : array_like
        Reference acceleration.
    rho, rho_dot, rho_ddot : float
        The performance function and its derivatives.
    k1, k2 : float
        Gains ``k₁, k₂ > 0``.
    clip : float
        Largest ``|ξ_n|`` used in the law.

    Returns
    -------
    PpcTerms
    """
    e_dot = np.asarray(e_dot, dtype=float)
    normalized = np.asarray(e, dtype=float) / rho
    xi_n = np.clip(normalized, -clip, clip)
    clipped = xi_n != normalized
    e = rho * xi_n
    one_minus = 1.0 - xi_n * xi_n
    epsilon = np.arctanh(xi_n)
    r = 1.0 / (rho * one_minus)
    rate = rho_dot / rho
    relative = e_dot - e * rate
    alpha = e * rate - k1 * epsilon / r
    z2 = e_dot - alpha
    xi_n_dot = relative / rho
    alpha_dot = (
        e_dot * rate
        + e * (rho_ddot / rho - rate * rate)
        - k1 * (relative + epsilon * (rho_dot * one_minus - 2.0 * rho * xi_n * xi_n_dot))
    )
    u = xi_r_ddot + alpha_dot - k2 * z2 - r * epsilon
    return PpcTerms(u=u, normalized_error=normalized, clipped=clipped)
