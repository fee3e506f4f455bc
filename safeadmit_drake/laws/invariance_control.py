"""Invariance control of the plant input on a box (invariance baseline).

Baseline (iii) of the paper's comparison, Kimmel and Hirche, T-RO 2017
(``hirche``), after Wolff and Buss 2004. EXACT, as the paper states them
in section II-A: per constraint ``y ≤ 0`` of relative degree 2 the
invariance function Φ of eq.Phidef with a design ``γ < 0``, the set
``G = {Φ ≤ 0}``, the sufficient condition ``ÿ ≤ γ`` on ``∂G``, and
``Φ_max = max_j Φ_j`` for several constraints. RECONSTRUCTED (baselines.md
§3): the corrective law for this plant, the per-axis combination, the
pull-back and the blending.

On ``ξ̈ = u`` (eq.controlinput) with the box ``|ξ_i| < k_ci(t)``
(eq.xbound, eq.constraints) each axis has an upper constraint
``y = ξ - k_c`` (``ÿ = u - k̈_c``) and a lower one ``y = -ξ - k_c``
(``ÿ = -u - k̈_c``). Their input-output linearising corrective inputs are
``u_cor = γ + k̈_c`` and ``u_cor = -γ - k̈_c``. The nominal input is the
plain admittance law (eq.erroradmittance with ``u_c = f_ext``). The
multi-constraint QP ``min ‖u - u_nom‖`` subject to ``ÿ_j ≤ γ`` for every
constraint with ``Φ_j ≥ 0`` separates by axis:

- upper active (``Φ_upper ≥ 0``): ``u = min(u_nom, γ + k̈_c - c Φ_upper)``;
- lower active (``Φ_lower ≥ 0``): ``u = max(u, -γ - k̈_c + c Φ_lower)``;

the lower bound wins when both are active (only possible for ``k_c ≈ 0``).
For one constraint this is the classic switch: with ``ẏ > 0``,
``Φ̇(u_nom) > 0`` exactly when ``ÿ(u_nom) > γ``. ``Φ ≥ 0`` rather than
``Φ = 0`` makes "on the boundary" meaningful in sampled time.

The pull-back ``-c Φ`` (``c ≥ 0``) is the recovery: once ``Φ > 0`` (after a
sampling overshoot or a disturbance), ``ÿ = γ`` would only hold Φ
constant; ``ÿ = γ - c Φ`` drives it back to 0.

The ``blended`` variant is a RECONSTRUCTION, not Wolff, Weber and Buss
(CDC 2007), whose continuous mode transitions could not be retrieved: over
the band ``-δ < Φ < 0`` it mixes ``u = (1 - λ) u_nom + λ u_switched`` with
``λ = clip((Φ + δ)/δ, 0, 1)``, so ``λ = 1`` on ``∂G`` and the invariance
condition still holds there.
"""

import dataclasses

import numpy as np

from safeadmit_drake.laws.invariance import invariance_function


@dataclasses.dataclass
class InvarianceTerms:
    """The invariance-control law's output at one state, per axis.

    Attributes
    ----------
    u : ndarray
        Task acceleration command.
    phi_upper, phi_lower : ndarray
        Φ of eq.Phidef of the upper and lower constraint.
    """

    u: np.ndarray
    phi_upper: np.ndarray
    phi_lower: np.ndarray


def box_invariance_values(xi, xi_dot, k_c, k_c_dot, gamma):
    """Φ of the upper and lower box constraints of each axis (eq.Phidef).

    Returns
    -------
    phi_upper, phi_lower : ndarray
    """
    phi_upper, phi_lower = _axis_invariance_values(xi, xi_dot, k_c, k_c_dot, gamma)
    return np.array(phi_upper), np.array(phi_lower)


def invariance_command(u_nom, xi, xi_dot, k_c, k_c_dot, k_c_ddot, gamma, pull_back, blend_band=None):
    """The invariance-controlled input ``u`` of the module docstring.

    Parameters
    ----------
    u_nom : array_like, shape (m,)
        Nominal task acceleration (the admittance law).
    xi, xi_dot : array_like, shape (m,)
        End-effector position and velocity.
    k_c, k_c_dot, k_c_ddot : array_like, shape (m,)
        Box half-width and its derivatives (eq.xbound).
    gamma : float
        Braking deceleration ``γ < 0`` of eq.Phidef.
    pull_back : float
        Recovery gain ``c ≥ 0`` (1/s²).
    blend_band : float, optional
        ``δ > 0`` of the blended variant; ``None`` for the switched law.

    Returns
    -------
    InvarianceTerms
    """
    values = (u_nom, xi, xi_dot, k_c, k_c_dot, k_c_ddot)
    u, phi_upper, phi_lower = axis_invariance_command(*map(_floats, values), gamma, pull_back, blend_band)
    return InvarianceTerms(u=np.array(u), phi_upper=np.array(phi_upper), phi_lower=np.array(phi_lower))


def axis_invariance_command(u_nom, xi, xi_dot, k_c, k_c_dot, k_c_ddot, gamma, pull_back, blend_band=None):
    """:func:`invariance_command` on lists of Python floats, axis by axis: ``(u, Φ_upper, Φ_lower)`` lists.

    The per-evaluation path of the continuous controller: the axes are few
    (at most 3) and independent, and no array is made.
    """
    u, phi_upper, phi_lower = [], [], []
    for u_i, x, x_dot, k, k_dot, k_ddot in zip(u_nom, xi, xi_dot, k_c, k_c_dot, k_c_ddot, strict=True):
        phi_u, phi_l = _axis_phi(x, x_dot, k, k_dot, gamma)
        upper_limit = gamma + k_ddot - pull_back * max(phi_u, 0.0)
        lower_limit = -gamma - k_ddot + pull_back * max(phi_l, 0.0)
        if blend_band is None:
            if phi_u >= 0.0:
                u_i = min(u_i, upper_limit)
            if phi_l >= 0.0:
                u_i = max(u_i, lower_limit)
        else:
            weight_upper = min(max((phi_u + blend_band) / blend_band, 0.0), 1.0)
            weight_lower = min(max((phi_l + blend_band) / blend_band, 0.0), 1.0)
            u_i = u_i + weight_upper * (min(u_i, upper_limit) - u_i)
            u_i = u_i + weight_lower * (max(u_i, lower_limit) - u_i)
        u.append(u_i)
        phi_upper.append(phi_u)
        phi_lower.append(phi_l)
    return u, phi_upper, phi_lower


def _floats(values):
    """``values`` (array_like, shape (m,)) as a list of Python floats."""
    return np.asarray(values, dtype=float).tolist()


def _axis_invariance_values(xi, xi_dot, k_c, k_c_dot, gamma):
    """Lists of the upper and lower Φ per axis."""
    values = map(_floats, (xi, xi_dot, k_c, k_c_dot))
    pairs = [_axis_phi(x, x_dot, k, k_dot, gamma) for x, x_dot, k, k_dot in zip(*values, strict=True)]
    return [upper for upper, _ in pairs], [lower for _, lower in pairs]


def _axis_phi(x, x_dot, k, k_dot, gamma):
    """Φ of one axis's upper constraint ``ξ - k_c`` and lower one ``-ξ - k_c`` (eq.Phidef)."""
    upper = invariance_function(x - k, x_dot - k_dot, gamma)
    return upper, invariance_function(-x - k, -x_dot - k_dot, gamma)
