"""C² soft clip that keeps a reference strictly inside a box.

Tee, Yan and Li (ICRA 2010) require the reference of the asymmetric-BLF
controller to stay strictly inside the constrained task space, but their
mechanism could not be retrieved. This module is the reconstruction used
for the ABLF and PPC baselines: the admittance output ``s = ξ_d + e_r`` is
passed through

``σ(s, c) = s`` for ``|s| ≤ c - w``, otherwise
``σ(s, c) = sign(s) (c - w + w tanh((|s| - c + w)/w))``,

with half-width ``c(t) > w`` and band ``w > 0``. ``|σ| < c`` everywhere, σ
is the identity deep inside (unlike ``c tanh(s/c)``, which distorts the
admittance everywhere), and it is C² in ``s`` and ``c``, so the tracked
reference has the continuous second derivative a backstepping law needs.
"""

import numpy as np


def soft_clip(s, s_dot, s_ddot, c, c_dot, c_ddot, band):
    """``σ(s, c)`` and its first two time derivatives, elementwise.

    With the partial derivatives ``σ_s, σ_c, σ_ss, σ_sc, σ_cc``:
    ``σ̇ = σ_s ṡ + σ_c ċ`` and
    ``σ̈ = σ_s s̈ + σ_c c̈ + σ_ss ṡ² + 2 σ_sc ṡ ċ + σ_cc ċ²``.

    Parameters
    ----------
    s, s_dot, s_ddot : array_like
        The unclipped signal and its derivatives.
    c, c_dot, c_ddot : array_like
        The half-width ``c(t)`` (must exceed ``band``) and its derivatives.
    band : float or array_like
        ``w``, the width of the band below ``c`` in which σ bends.

    Returns
    -------
    r, r_dot, r_ddot : ndarray
        ``σ`` and its time derivatives.
    """
    s = np.asarray(s, dtype=float)
    c = np.asarray(c, dtype=float)
    knee = c - band
    a = np.abs(s) - knee
    outer = a > 0.0
    sign = np.sign(s)
    T = np.tanh(np.where(outer, a, 0.0) / band)
    S2 = 1.0 - T * T
    curvature = 2.0 * T * S2 / band
    r = np.where(outer, sign * (knee + band * T), s)
    sigma_s = np.where(outer, S2, 1.0)
    sigma_c = sign * T * T
    r_dot = sigma_s * s_dot + sigma_c * c_dot
    r_ddot = (
        sigma_s * s_ddot
        + sigma_c * c_ddot
        - sign * curvature * s_dot * s_dot
        + 2.0 * curvature * s_dot * c_dot
        - sign * curvature * c_dot * c_dot
    )
    return r, r_dot, r_ddot
