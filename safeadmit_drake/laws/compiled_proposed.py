"""One sample of the proposed controller's laws, compiled (numba).

Steps 1-4 of :class:`~safeadmit_drake.systems.sampled_proposed_controller.SampledProposedController`
in one call of compiled code, from the same laws:

1. per axis, the bound ``k_c(t)`` (:class:`~safeadmit_drake.laws.box_bound.BoxBound`),
   the constraint terms (:func:`~safeadmit_drake.laws.invariance.box_axis_terms`),
   ``Φ_max`` (eq.Phidef, :func:`~safeadmit_drake.laws.invariance.axis_invariance_value`)
   and the switching law's guard and next mode
   (:class:`~safeadmit_drake.laws.switching.SwitchingLaw`);
2. ``u_c = K_p E + f`` (eq:control) with the active gain rows
   (:func:`~safeadmit_drake.laws.adaptive.active_entries`) and ``u`` of
   eq.erroradmittance (:func:`~safeadmit_drake.laws.admittance.admittance_command`);
3. ``E_r,k+1 = A_d E_r,k + B_d f_k`` (eq.refmodels under the new modes, zero-order hold);
4. one Euler step of eq.Kuplaw on the active rows
   (:func:`~safeadmit_drake.laws.adaptive.switched_gain_rates`).
"""

import math

import numpy as np

from safeadmit_drake.laws.compiled_cache import compiled

#: The codes of the switching laws in :func:`proposed_sample`, by name.
LAW_CODES = {"hysteresis": 0, "literal": 1, "off": 2}

#: The columns of :func:`proposed_sample`'s ``axes`` argument, one row per task axis.
AXIS_COLUMNS = (
    "desired_position",
    "mass",
    "damping",
    "stiffness",
    "offset",
    "amplitude",
    "frequency",
    "phase",
    "stiff_stiffness",
)


def axis_table(m, **columns):
    """:func:`proposed_sample`'s ``axes`` (m × 9) from the :data:`AXIS_COLUMNS`, scalars or shape (m,)."""
    return np.column_stack(
        [np.broadcast_to(np.asarray(columns[name], dtype=float), (m,)) for name in AXIS_COLUMNS]
    )


@compiled
def _invariance_function(h, h_dot, gamma):
    """Φ of eq.Phidef (:func:`~safeadmit_drake.laws.invariance.invariance_function`)."""
    if h_dot <= 0.0:
        return h
    if gamma >= 0.0:
        return math.inf
    return h - h_dot * h_dot / (2.0 * gamma)


@compiled
def axis_mode(t, e_r, e_r_dot, force, axis, envelope, law, hysteresis, mode):
    """``(p, Φ_max, g)`` of one axis: ``k_c(t)`` and its rates, the upper and lower constraint
    terms (:func:`~safeadmit_drake.laws.invariance.box_axis_terms`), ``Φ_max`` and the
    switching law's guard and next mode."""
    xi_d, mass, offset, amplitude, frequency, phase, k2 = (
        axis[0],
        axis[1],
        axis[4],
        axis[5],
        axis[6],
        axis[7],
        axis[8],
    )
    angle = frequency * t + phase
    s, c = math.sin(angle), math.cos(angle)
    eta = offset + amplitude * s - envelope
    eta_dot = amplitude * frequency * c
    eta_ddot = -amplitude * frequency * frequency * s
    force_accel = force / mass
    xi_r = xi_d + e_r
    upper = (xi_r - eta, e_r_dot - eta_dot, force_accel - k2 * (eta - xi_d) - eta_ddot)
    lower = (-xi_r - eta, -e_r_dot - eta_dot, -(force_accel - k2 * (-eta - xi_d)) - eta_ddot)
    phi = max(
        _invariance_function(upper[0], upper[1], upper[2]),
        _invariance_function(lower[0], lower[1], lower[2]),
    )
    if law == 1:  # literal: max(Φ, ḣ) of the nearer constraint
        near = upper if upper[0] >= lower[0] else lower
        guard = max(_invariance_function(near[0], near[1], near[2]), near[1])
        return (1 if guard <= 0.0 else 2), phi, guard
    guard = phi if mode == 1 else phi + hysteresis
    if law == 2:
        return 1, phi, guard
    if mode == 2:
        return (1 if guard <= 0.0 else 2), phi, guard
    return (2 if guard >= 0.0 else 1), phi, guard


@compiled
def proposed_sample(
    t,
    position,
    velocity,
    force,
    reference,
    modes,
    estimates,
    torque_gain,
    torque_offset,
    jacobian,
    axes,
    envelope,
    law,
    hysteresis,
    steps,
    inputs,
    adaptation,
    period,
):
    """The sample at ``t``: ``[u, E_r,k+1, p, [K_1, K_2], Φ_max, g, τ, switches]`` in one array.

    Parameters
    ----------
    t : float
    position, velocity, force : (m,) ndarray
        ``ξ``, ``ξ̇`` and ``f`` measured at ``t``.
    reference : (2m,) ndarray
        ``E_r,k``.
    modes : (m,) ndarray
        ``p`` before the sample (1.0 or 2.0).
    estimates : (2·m·2m,) ndarray
        ``[K_1, K_2]`` row-major.
    torque_gain, torque_offset, jacobian : (n, m), (n,), (m, n) ndarray
        ``T_u``, ``τ₀`` and ``J`` of the computed torque ``τ = T_u u + τ₀ - Jᵀ f``
        (:func:`~safeadmit_drake.laws.compiled_redundancy.redundant_arm_terms`).
    axes : (m, 9) ndarray
        Per axis the :data:`AXIS_COLUMNS`: ``ξ_d``, ``M_a``, ``D_a``, ``K_a``,
        the bound's offset, amplitude, angular frequency and phase, and the
        stiff mode's stiffness.
    envelope : float
        ``D̄``.
    law : int
        The switching law's :data:`LAW_CODES` entry.
    hysteresis : float
        ``ε``.
    steps, inputs : (2^m, 2m, 2m) and (2^m, 2m, m) ndarray
        ``A_d`` and ``B_d`` per mode vector, in the order of
        ``itertools.product((1, 2), repeat=m)``.
    adaptation : (m, 2m) ndarray
        ``Γ B_aᵀ 𝒫``.
    period : float
        ``T``.

    Returns
    -------
    (6m + 4m² + n + 1,) ndarray
        ``u``, ``E_r,k+1``, the new modes, the new estimates, ``Φ_max`` and
        the guard per axis, ``τ`` and the number of axes whose mode changed
        (:func:`sample_layout` gives the slices).
    """
    m = position.size
    n = torque_offset.size
    w = 2 * m
    command, reference_next, modes_next, estimates_next, phi, guard, torque_start = _compiled_starts(m)
    out = np.empty(torque_start + n + 1)
    u, E_r_next = out[command:reference_next], out[reference_next:modes_next]
    new_modes = out[modes_next:estimates_next]
    new_estimates = out[estimates_next:phi]
    phis = out[phi:guard]
    guards = out[guard:torque_start]
    torque = out[torque_start:-1]
    switches = 0
    E = np.empty(w)
    for i in range(m):
        E[i] = position[i] - axes[i, 0]
        E[m + i] = velocity[i]
    index = 0
    for i in range(m):
        # 1. Φ_max of the axis and its switching law.
        mode = int(modes[i])
        p, phi, guard = axis_mode(
            t, reference[i], reference[m + i], force[i], axes[i], envelope, law, hysteresis, mode
        )
        switches += p != mode
        new_modes[i] = p
        phis[i] = phi
        guards[i] = guard
        index = 2 * index + (p - 1)
    # 2. u_c = K_p E + f with row i of K_{p_i}, and u of eq.erroradmittance.
    rows = np.empty(m, dtype=np.int64)
    for i in range(m):
        rows[i] = (int(new_modes[i]) - 1) * m * w + i * w
        gain_E = 0.0
        for j in range(w):
            gain_E += estimates[rows[i] + j] * E[j]
        u_c = gain_E + force[i]
        u[i] = 0.0 - (axes[i, 2] * E[m + i] + axes[i, 3] * E[i] - u_c) / axes[i, 1]
    # 3. E_r,k+1 = A_d E_r,k + B_d f_k under the new modes.
    A_d, B_d = steps[index], inputs[index]
    for r in range(w):
        s = 0.0
        for j in range(w):
            s += A_d[r, j] * reference[j]
        for j in range(m):
            s += B_d[r, j] * force[j]
        E_r_next[r] = s
    # 4. K̇ = -Γ B_aᵀ 𝒫 e_a Eᵀ on the active rows, e_a = E - E_r,k: one Euler step.
    new_estimates[:] = estimates
    for i in range(m):
        rate = 0.0
        for j in range(w):
            rate -= adaptation[i, j] * (E[j] - reference[j])
        for j in range(w):
            new_estimates[rows[i] + j] += period * (rate * E[j])
    # τ = T_u u + τ₀ - Jᵀ f (eq.controlinput).
    for r in range(n):
        s = torque_offset[r]
        for j in range(m):
            s += torque_gain[r, j] * u[j] - jacobian[j, r] * force[j]
        torque[r] = s
    out[-1] = switches
    return out


def _field_starts(m):
    """Where each field of :func:`proposed_sample`'s result starts, for ``m`` task axes.

    ``u``, ``E_r,k+1``, the modes, the estimates, ``Φ_max``, the guards and ``τ``; the
    switch count is the last entry.
    """
    sizes = (m, 2 * m, m, 4 * m * m, m, m)
    starts = [0]
    for size in sizes:
        starts.append(starts[-1] + size)
    return starts[0], starts[1], starts[2], starts[3], starts[4], starts[5], starts[6]


_compiled_starts = compiled(_field_starts)


def sample_layout(m):
    """The slices of :func:`proposed_sample`'s result for ``m`` task axes, by name."""
    starts = _field_starts(m)
    names = ("command", "reference", "modes", "estimates", "phis", "guards")
    layout = {name: slice(start, end) for name, start, end in zip(names, starts, starts[1:], strict=False)}
    layout["torque"] = slice(starts[-1], -1)
    layout["switches"] = -1
    return layout
