"""The continuous admittance controller's torque, compiled (numba): eq:control to eq.controlinput in one call.

``u_c = K E + f_ext`` (eq:control), ``u = -M_a⁻¹(D_a ė + K_a e - u_c)``
(eq.erroradmittance, :func:`~safeadmit_drake.laws.admittance.admittance_command`
with ``ξ̈_d = 0``) and the computed torque of eq.controlinput
(:meth:`~safeadmit_drake.arms.task_space.TaskSpaceModel.computed_torque`): for a
square 2 × 2 task Jacobian by Cramer's rule (:func:`square_torque`), for a redundant
arm through its compiled torque map ``τ = T_u u + τ₀ - Jᵀ f_ext`` (:func:`mapped_torque`).
Each returns ``[τ; u; status]``; ``status`` is 1 where the Jacobian's cheap conditioning
bound fails, and the caller takes the laws' own path, which raises at a singularity.
"""

import math

import numpy as np

from safeadmit_drake.laws.compiled_cache import compiled


@compiled
def _command(E, force, gain, mass, damping, stiffness, out, start):
    """``u`` of eq.erroradmittance with ``u_c = K E + f_ext``, written to ``out[start:start + m]``."""
    m = force.size
    w = 2 * m
    for i in range(m):
        gain_E = 0.0
        for j in range(w):
            gain_E += gain[i * w + j] * E[j]
        u_c = gain_E + force[i]
        out[start + i] = 0.0 - (damping[i] * E[m + i] + stiffness[i] * E[i] - u_c) / mass[i]


@compiled
def admittance_input(E, force, gain, mass, damping, stiffness):
    """``u`` of eq.erroradmittance with ``u_c = K E + f_ext`` (m,), where neither torque below applies."""
    out = np.empty(force.size)
    _command(E, force, gain, mass, damping, stiffness, out, 0)
    return out


@compiled
def square_torque(
    E, force, gain, mass, damping, stiffness, jacobian, bias_acceleration, mass_matrix, bias_force, tolerance
):
    """``[τ; u; status]`` of a two-joint arm on two task axes (``J`` 2 × 2).

    ``v̇ = J⁻¹ (u - J̇ q̇)`` by Cramer's rule, ``τ = M v̇ + h - Jᵀ f_ext``; ``status``
    1 (and ``τ`` unset) when ``|det J| ≤ tolerance ‖J‖_F``, the bound on ``σ_min(J)`` of
    :func:`~safeadmit_drake.arms.task_space._solve_2x2`.

    Parameters
    ----------
    E, force, gain : (4,), (2,), (8,) ndarray
        ``E = [e; ė]``, ``f_ext`` and the applied ``K`` row-major.
    mass, damping, stiffness : (2,) ndarray
        Diagonals of ``M_a``, ``D_a``, ``K_a``.
    jacobian, bias_acceleration, mass_matrix, bias_force : (2, 2), (2,), (2, 2), (2,) ndarray
        ``J``, ``J̇ q̇``, ``M`` and ``h`` of the state
        (:class:`~safeadmit_drake.arms.task_space.TaskSpaceState`).
    tolerance : float
        Smallest ``σ_min(J)`` accepted.
    """
    out = np.empty(5)
    _command(E, force, gain, mass, damping, stiffness, out, 2)
    a, c, d, e = jacobian[0, 0], jacobian[0, 1], jacobian[1, 0], jacobian[1, 1]
    det = a * e - c * d
    if abs(det) <= tolerance * math.sqrt(a * a + c * c + d * d + e * e):
        out[4] = 1.0
        return out
    b0 = out[2] - bias_acceleration[0]
    b1 = out[3] - bias_acceleration[1]
    v0 = (e * b0 - c * b1) / det
    v1 = (a * b1 - d * b0) / det
    for r in range(2):
        out[r] = (mass_matrix[r, 0] * v0 + mass_matrix[r, 1] * v1 + bias_force[r]) - (
            jacobian[0, r] * force[0] + jacobian[1, r] * force[1]
        )
    out[4] = 0.0
    return out


@compiled
def mapped_torque(E, force, gain, mass, damping, stiffness, torque_gain, torque_offset, jacobian):
    """``[τ; u; 0]`` of a redundant arm: ``τ = T_u u + τ₀ - Jᵀ f_ext`` with its compiled ``(T_u, τ₀)``.

    ``torque_gain``, ``torque_offset`` and ``jacobian`` are ``T_u`` (n × m), ``τ₀`` (n) and
    ``J`` (m × n) (:func:`~safeadmit_drake.laws.compiled_redundancy.redundant_arm_terms`);
    the rest as :func:`square_torque`.
    """
    m = force.size
    n = torque_offset.size
    out = np.empty(n + m + 1)
    _command(E, force, gain, mass, damping, stiffness, out, n)
    for r in range(n):
        s = 0.0
        for j in range(m):
            s += torque_gain[r, j] * out[n + j]
        t = 0.0
        for j in range(m):
            t += jacobian[j, r] * force[j]
        out[r] = (s + torque_offset[r]) - t
    out[n + m] = 0.0
    return out
