"""Interaction force profiles (eq:external_force).

As printed, ``a(1 - cos(0.3πt))`` on ``[10, 11)`` and ``a(1 + cos(0.3πt))``
on ``[20, 21)`` make the force jump at t = 10, 11 and 21. ``paper-smooth``
uses the evidently intended half-cosine ramps ``a(1 - cos(π(t-10)))`` and
``a(1 + cos(π(t-20)))``, continuous with a continuous derivative; it is the
default. ``paper-literal`` is the formula as printed.

``bumps`` is the smooth family of the verification campaigns: pushes that
rise, hold and fall with raised-cosine flanks, each with its centre, flank
width, plateau and peak per axis.
"""

import numpy as np

PROFILES = ("paper-smooth", "paper-literal", "table", "bumps")


def paper_force(t, amplitude, variant="paper-smooth"):
    """Force of eq:external_force at time ``t`` for amplitude vector ``a``."""
    a = np.asarray(amplitude, dtype=float)
    if t < 10.0 or t >= 21.0:
        shape = 0.0
    elif t < 11.0:
        phase = np.pi * (t - 10.0) if variant == "paper-smooth" else 0.3 * np.pi * t
        shape = 1.0 - np.cos(phase)
    elif t < 20.0:
        shape = 2.0
    else:
        phase = np.pi * (t - 20.0) if variant == "paper-smooth" else 0.3 * np.pi * t
        shape = 1.0 + np.cos(phase)
    return shape * a


def table_force(t, times, values):
    """Piecewise-linear force through ``(times[k], values[k])``, held at the ends."""
    values = np.asarray(values, dtype=float)
    return np.array([np.interp(t, times, values[:, i]) for i in range(values.shape[1])])


def bump_force(t, bumps):
    """``Σ_k a_k φ_k(t)``: pushes that rise, hold and fall, with raised-cosine flanks.

    ``bumps`` (K, 3 + m) holds one push per row: ``c_k, w_k, h_k, a_k``.
    ``φ_k`` is 1 on the plateau ``|t - c_k| ≤ h_k / 2`` and
    ``(1 + cos(π s)) / 2`` on the flanks, ``s = (|t - c_k| - h_k / 2) / w_k < 1``,
    else 0. A push is C¹, peaks at ``a_k``, and changes at most at
    ``π |a_k| / (2 w_k)`` per second; ``h_k = 0`` is a bump, and the paper's
    push of eq:external_force (paper-smooth) is ``c = 15.5, w = 1, h = 9, a = 2a``.
    """
    bumps = np.asarray(bumps, dtype=float)
    s = (np.abs(t - bumps[:, 0]) - 0.5 * bumps[:, 2]) / bumps[:, 1]
    shape = np.where(s <= 0.0, 1.0, np.where(s < 1.0, 0.5 * (1.0 + np.cos(np.pi * s)), 0.0))
    return shape @ bumps[:, 3:]


def bump_force_rate_bound(bumps):
    """The largest ``|df_i/dt|`` of :func:`bump_force` with disjoint pushes, per axis."""
    bumps = np.asarray(bumps, dtype=float)
    return np.max(np.pi * np.abs(bumps[:, 3:]) / (2.0 * bumps[:, 1:2]), axis=0)
