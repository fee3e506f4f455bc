"""The continuous switched reference model's laws, compiled (numba): its rate and its guards.

What :class:`~safeadmit_drake.systems.switched_reference_model.SwitchedReferenceModel`
computes at every derivative evaluation and every witness evaluation, each in one call:

- :func:`reference_rate`, ``Ė_r = A_p E_r + B_a f_ext`` of eq.refmodels
  (:func:`~safeadmit_drake.laws.admittance.reference_model_rate`) axis by axis,
  ``A_p``'s rows those of the axis's mode;
- :func:`reference_guards`, each axis's switching-law guard
  (:meth:`~safeadmit_drake.laws.switching.SwitchingLaw.guard` on
  :meth:`~safeadmit_drake.laws.switching.ReferenceBox.axis_terms`, eq.Phidef and
  eq.indicatorfn) and ``Φ_max``, from the sampled controller's own per-axis law
  (:func:`~safeadmit_drake.laws.compiled_proposed.axis_mode`).
"""

import numpy as np

from safeadmit_drake.laws.compiled_cache import compiled
from safeadmit_drake.laws.compiled_proposed import axis_mode, axis_table


@compiled
def reference_rate(reference, modes, compliant, stiff, inverse_mass, force):
    """``Ė_r = A_p E_r + B_a f_ext`` (eq.refmodels) for the mode vector ``p``.

    Parameters
    ----------
    reference : (2m,) ndarray
        ``E_r = [e_r; ė_r]``.
    modes : (m,) ndarray
        ``p_i ∈ {1.0, 2.0}``.
    compliant, stiff : (2, m) ndarray
        Rows ``(stiffness, damping)`` magnitudes of ``A_1`` and ``A_2``.
    inverse_mass : (m,) ndarray
        ``M_a⁻¹``'s diagonal, ``B_a``'s lower block.
    force : (m,) ndarray
        ``f_ext``.
    """
    m = modes.size
    rate = np.empty(2 * m)
    for i in range(m):
        gains = stiff if modes[i] > 1.5 else compliant
        rate[i] = reference[m + i]
        spring = -gains[0, i] * reference[i] - gains[1, i] * reference[m + i]
        rate[m + i] = spring + inverse_mass[i] * force[i]
    return rate


def guard_table(bound, desired_position, virtual_mass, stiff_stiffness):
    """:func:`reference_guards`' ``axes`` (m × 9): the columns its law reads, ``ξ_d``, ``M_a``, the
    bound's and the stiff mode's stiffness; the admittance's damping and stiffness, which it does
    not read, zero."""
    return axis_table(
        np.size(desired_position),
        desired_position=desired_position,
        mass=virtual_mass,
        damping=0.0,
        stiffness=0.0,
        offset=bound.offset,
        amplitude=bound.amplitude,
        frequency=bound.frequency,
        phase=bound.phase,
        stiff_stiffness=stiff_stiffness,
    )


@compiled
def reference_guards(t, reference, force, modes, axes, envelope, law, hysteresis, cap):
    """Each axis's guard, capped at ``cap``, and ``Φ_max``: a (2, m) array.

    Parameters
    ----------
    t : float
    reference, force, modes : (2m,), (m,), (m,) ndarray
        ``E_r``, ``f_ext`` and ``p``.
    axes : (m, 9) ndarray
        The :data:`~safeadmit_drake.laws.compiled_proposed.AXIS_COLUMNS` of each axis
        (:func:`guard_table`).
    envelope, law, hysteresis : float, int, float
        ``D̄``, the switching law's :data:`~safeadmit_drake.laws.compiled_proposed.LAW_CODES`
        entry and ``ε``.
    cap : float
        The finite stand-in for ``g = +∞`` (no braking possible) a witness needs.

    Returns
    -------
    (2, m) ndarray
        Row 0 the guards ``min(g_i, cap)`` under the current modes, row 1 ``Φ_max`` per axis.
    """
    m = modes.size
    out = np.empty((2, m))
    for i in range(m):
        _, phi, guard = axis_mode(
            t, reference[i], reference[m + i], force[i], axes[i], envelope, law, hysteresis, int(modes[i])
        )
        out[0, i] = min(guard, cap)
        out[1, i] = phi
    return out
