"""Time-varying asymmetric barrier-Lyapunov backstepping (ABLF baseline).

Baseline (i) of the paper's comparison, Tee, Yan and Li, "Adaptive
admittance control of a robot manipulator under task space constraint",
ICRA 2010
(``tee2010adaptive``). Only that paper's abstract could be read; the law
below is RECONSTRUCTED from the same authors' barrier
Lyapunov functions (Tee, Ge and Tay, Automatica 2009; Tee, Ren and Ge,
Automatica 2011, time-varying constraints), per task axis on ``ξ̈ = u``
(eq.controlinput cancels the arm's dynamics):

- distances of the reference to the box ``|ξ| < k_c(t)`` (eq.xbound):
  ``k_b = k_c - ξ_r > 0``, ``k_a = k_c + ξ_r > 0``;
- ``z₁ = ξ - ξ_r``, ``q = [z₁ > 0]``, ``k = q k_b + (1 - q) k_a`` and
  ``ζ = z₁/(k² - z₁²)``: the gradient of the asymmetric BLF
  ``V₁ = q/2 ln(k_b²/(k_b² - z₁²)) + (1-q)/2 ln(k_a²/(k_a² - z₁²))``,
  ``V̇₁ = ζ (ż₁ - (k̇/k) z₁)``;
- ``k̄ = sqrt((k̇_a/k_a)² + (k̇_b/k_b)² + β)``, so ``k̄ + k̇/k ≥ 0``;
- virtual control ``α = ξ̇_r - (κ₁ + k̄) z₁``, ``z₂ = ξ̇ - α``;
- ``u = α̇ - κ₂ z₂ - ζ`` with
  ``α̇ = ξ̈_r - (κ₁ + k̄)(ξ̇ - ξ̇_r) - k̄̇ z₁`` and
  ``k̄̇ = [(k̇_a/k_a)(k̈_a/k_a - (k̇_a/k_a)²) + (k̇_b/k_b)(k̈_b/k_b - (k̇_b/k_b)²)]/k̄``,

which gives ``V̇₂ ≤ -κ₁ ζ z₁ - κ₂ z₂² + z₂ d`` for ``V₂ = V₁ + z₂²/2``: the
barrier holds ``-k_a < z₁ < k_b`` (so ``|ξ| < k_c``) and, with the
disturbance ``d``, the tracking error is only bounded. The adaptive
parameter estimate of the original vanishes under the exact computed
torque and is omitted.

The barrier gain grows as ``1/(k² - z₁²)``; a sampling jump or a
disturbance could carry ``z₁`` past ``k``, where ``V₁`` is undefined. So
``z₁`` is clipped to ``(-clip k_a, clip k_b)`` before ``ζ`` is formed, and
every clip is reported.
"""

import dataclasses

import numpy as np


@dataclasses.dataclass
class AblfTerms:
    """The ABLF law's output at one state, per axis.

    Attributes
    ----------
    u : ndarray
        Task acceleration command.
    barrier_argument : ndarray
        ``z₁/k`` before clipping; inside ``(-1, 1)`` while the barrier holds.
    clipped : ndarray of bool
        Axes whose ``z₁`` was clipped.
    """

    u: np.ndarray
    barrier_argument: np.ndarray
    clipped: np.ndarray


def ablf_command(
    xi, xi_dot, xi_r, xi_r_dot, xi_r_ddot, k_c, k_c_dot, k_c_ddot, kappa1, kappa2, beta, clip=0.999
):
    """The ABLF backstepping command ``u`` of the module docstring, elementwise.

    Parameters
    ----------
    xi, xi_dot : array_like
        End-effector position and velocity.
    xi_r, xi_r_dot, xi_r_ddot : array_like
        Reference and its derivatives; ``|ξ_r| < k_c`` is required.
    k_c, k_c_dot, k_c_ddot : array_like
        Box half-width and its derivatives (eq.xbound).
    kappa1, kappa2, beta : float
        Gains ``κ₁, κ₂ > 0`` and ``β > 0``.
    clip : float
        Fraction of ``k_a`` or ``k_b`` beyond which ``z₁`` is clipped.

    Returns
    -------
    AblfTerms
    """
    xi = np.asarray(xi, dtype=float)
    xi_r = np.asarray(xi_r, dtype=float)
    k_b = k_c - xi_r
    k_a = k_c + xi_r
    rate_b = (k_c_dot - xi_r_dot) / k_b
    rate_a = (k_c_dot + xi_r_dot) / k_a
    accel_b = (k_c_ddot - xi_r_ddot) / k_b
    accel_a = (k_c_ddot + xi_r_ddot) / k_a

    z1_raw = xi - xi_r
    upper = z1_raw > 0.0
    k = np.where(upper, k_b, k_a)
    barrier_argument = z1_raw / k
    z1 = np.clip(z1_raw, -clip * k_a, clip * k_b)
    clipped = z1 != z1_raw
    zeta = z1 / (k * k - z1 * z1)

    k_bar = np.sqrt(rate_a * rate_a + rate_b * rate_b + beta)
    k_bar_dot = (rate_a * (accel_a - rate_a * rate_a) + rate_b * (accel_b - rate_b * rate_b)) / k_bar
    gain = kappa1 + k_bar
    alpha = xi_r_dot - gain * z1
    z2 = xi_dot - alpha
    alpha_dot = xi_r_ddot - gain * (xi_dot - xi_r_dot) - k_bar_dot * z1
    u = alpha_dot - kappa2 * z2 - zeta
    return AblfTerms(u=u, barrier_argument=barrier_argument, clipped=clipped)
