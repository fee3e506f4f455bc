"""Invariance function Φ of a relative-degree-2 constraint (eq.Phidef).

For ``y = h ≤ 0`` with braking deceleration ``γ < 0``, ``Φ = h`` when
``ḣ ≤ 0`` and ``Φ = h - ḣ²/(2γ)`` otherwise: the highest value ``h`` reaches
if ``ḧ = γ`` from now on. ``G = {Φ ≤ 0}`` is invariant when ``ḧ ≤ γ`` holds
on its boundary (Wolff and Buss 2004, as stated in the paper's section II-A).
"""

import math

import numpy as np


def invariance_function(h, h_dot, gamma):
    """Φ of eq.Phidef for scalars; ``+inf`` where ``ḣ > 0`` and ``γ ≥ 0``.

    A ``γ ≥ 0`` means the stiff mode cannot brake the constraint output, so
    the braking distance is infinite (the A_2 condition, eq.A2cond, fails).
    Use :data:`invariance_function_array` on arrays.
    """
    if h_dot <= 0.0:
        return h
    if gamma >= 0.0:
        return math.inf
    return h - h_dot * h_dot / (2.0 * gamma)


invariance_function_array = np.vectorize(invariance_function, otypes=[float])
"""Elementwise :func:`invariance_function`."""


def box_axis_terms(e_r, e_r_dot, force_accel, stiffness, xi_d, eta, eta_dot, eta_ddot):
    """``(h, ḣ, γ)`` of one axis's upper and lower reference constraints.

    The reference position is ``ξ_r = ξ_d + e_r`` (``ξ_d`` constant) and the
    bound is the shrunken ``η̄(t) = k_c(t) - D̄``. The upper constraint is
    ``h = ξ_r - η̄`` with ``ḣ = ė_r - η̄̇``; the lower one, ``-ξ_r - η̄``,
    mirrors the signs.

    ``γ ≜ A_2 Ē_r + B_a f_ext`` projected on the constraint, with the bound's
    own second derivative, where ``Ē_r`` is the reference at rest on the
    constraint boundary, as in eq.A2cond: the stiff mode's ``ḧ`` where a
    braking reference comes to rest. Under eq.A2cond this ``γ`` is negative
    everywhere, as the paper states, so Φ is finite and continuous. It is
    conservative: along the braking path the stiff mode's damping adds more
    deceleration than its spring lacks before the boundary. (Evaluated at
    the current position instead, ``γ`` turns positive near ``ξ_d`` and Φ
    jumps to infinity.)

    Parameters
    ----------
    force_accel : float
        ``(B_a f_ext)_i``, the force's acceleration on the axis.
    stiffness : float
        Magnitude of the stiff mode's stiffness (``A_2``'s lower-left ``-k``).

    Returns
    -------
    upper, lower : tuple of float
        Each ``(h, ḣ, γ)``.
    """
    xi_r = xi_d + e_r
    upper_accel = force_accel - stiffness * (eta - xi_d)
    lower_accel = force_accel - stiffness * (-eta - xi_d)
    upper = (xi_r - eta, e_r_dot - eta_dot, upper_accel - eta_ddot)
    lower = (-xi_r - eta, -e_r_dot - eta_dot, -lower_accel - eta_ddot)
    return upper, lower


def axis_invariance_value(upper, lower):
    """``Φ_max = max(Φ_upper, Φ_lower)`` of one axis (section II-A)."""
    return max(invariance_function(*upper), invariance_function(*lower))


def literal_indicator_value(upper, lower):
    """``max(Φ, ḣ)`` of the nearer constraint (the one with larger ``h``).

    The paper's indicator (eq.indicatorfn) read literally: mode 1 only while
    ``Φ ≤ 0`` and ``ḣ ≤ 0``, i.e. while this value is ``≤ 0``.
    """
    h, h_dot, gamma = upper if upper[0] >= lower[0] else lower
    return max(invariance_function(h, h_dot, gamma), h_dot)


def a2_condition_margin(stiff_stiffness, shrunken_min, xi_d, force_bound, mass):
    """Margin of eq.A2cond, ``|A_2 Ē_r| - 2|B_a f_ext|`` per axis, at rest.

    ``Ē_r`` is a reference at rest on the shrunken boundary, on whichever
    side is nearer ``ξ_d``; the stiff mode must pull it back with at least
    twice the acceleration the largest force can push. Nonnegative means
    the condition holds.
    """
    k2 = np.asarray(stiff_stiffness, dtype=float)
    nearest = shrunken_min - np.abs(np.asarray(xi_d, dtype=float))
    return k2 * nearest - 2.0 * np.abs(np.asarray(force_bound)) / np.asarray(mass)
