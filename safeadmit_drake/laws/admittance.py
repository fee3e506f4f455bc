"""Admittance and reference-model matrices (eq.sysmatrix, eq.refmodels).

Task axes are decoupled: each axis i has a virtual mass, damping and
stiffness. States are ordered ``E = [e; ė]`` with ``e = ξ - ξ_d``.
"""

import numpy as np

from safeadmit_drake.errors import ScenarioError


def second_order_matrix(stiffness, damping):
    """``A = [[0, I], [-diag(k), -diag(d)]]`` for per-axis k, d (eq.refmodels).

    The paper prints the lower blocks with positive entries; they must be
    negative for ``A`` to be Hurwitz, so ``stiffness`` and ``damping`` are
    given here as the positive magnitudes.
    """
    k = np.asarray(stiffness, dtype=float)
    d = np.asarray(damping, dtype=float)
    m = k.size
    A = np.zeros((2 * m, 2 * m))
    A[:m, m:] = np.eye(m)
    A[m:, :m] = -np.diag(k)
    A[m:, m:] = -np.diag(d)
    return A


def input_matrix(mass):
    """``B_a = [0; M_a⁻¹]`` of eq.sysmatrix for the diagonal ``M_a``."""
    M = np.asarray(mass, dtype=float)
    m = M.size
    return np.vstack([np.zeros((m, m)), np.diag(1.0 / M)])


def admittance_matrices(mass, damping, stiffness):
    """``(A_a, B_a)`` of eq.sysmatrix for diagonal ``M_a, D_a, K_a``."""
    M = np.asarray(mass, dtype=float)
    A = second_order_matrix(np.asarray(stiffness) / M, np.asarray(damping) / M)
    return A, input_matrix(M)


def mode_matrix(mode, A_1, A_2):
    """``A_p`` of eq.refmodels for the per-axis mode vector ``p``.

    The axes are decoupled, so axis ``i``'s rows (``e_i`` and ``ė_i``) are
    those of ``A_{p_i}``.

    Parameters
    ----------
    mode : array_like, shape (m,)
        ``p_i ∈ {1, 2}`` per axis.
    A_1, A_2 : ndarray, shape (2m, 2m)
        The compliant and the stiff mode (:func:`second_order_matrix`).
    """
    stiff_rows = np.tile(np.asarray(mode, dtype=float) > 1.5, 2)
    return np.where(stiff_rows[:, None], A_2, A_1)


def reference_model_rate(A_p, B_a, E_r, f_ext):
    """``Ė_r = A_p E_r + B_a f_ext`` of eq.refmodels, for the active mode's ``A_p``."""
    return A_p @ E_r + B_a @ f_ext


def require_hurwitz(A, field):
    """Raise :class:`ScenarioError` on ``field`` unless ``A`` is Hurwitz."""
    eigenvalues = np.linalg.eigvals(A)
    if not np.all(eigenvalues.real < 0):
        raise ScenarioError(
            field,
            f"the matrix is not Hurwitz (eigenvalues {np.round(eigenvalues, 4).tolist()}); "
            "stiffness and damping must be positive magnitudes",
        )


def matching_gain(A_p, A_a, B_a):
    """Nominal gain ``K_p*`` with ``A_p = A_a + B_a K_p*`` (eq. matching)."""
    m = B_a.shape[1]
    M = np.linalg.inv(B_a[m:, :])
    K = M @ (A_p[m:, :] - A_a[m:, :])
    if not np.allclose(A_a + B_a @ K, A_p, atol=1e-12):
        raise ScenarioError("proposed", "the reference models violate the matching condition")
    return K


def admittance_command(e, e_dot, u_c, mass, damping, stiffness, xi_d_ddot=0.0):
    """Task acceleration ``u = ξ̈_d - M_a⁻¹(D_a ė + K_a e - u_c)`` (eq.erroradmittance).

    With ``u_c = f_ext`` and ``ξ̈_d = 0`` this is, up to rounding, the
    acceleration of the plain admittance reference
    (:func:`admittance_reference_acceleration`).

    Parameters
    ----------
    e, e_dot : array_like, shape (m,)
        Error ``ξ - ξ_d`` and its rate.
    u_c : array_like, shape (m,)
        Admittance input (``K_p E + f_ext``, eq:control, or ``f_ext``).
    mass, damping, stiffness : array_like, shape (m,)
        Diagonals of ``M_a``, ``D_a``, ``K_a``.
    xi_d_ddot : array_like or float
        ``ξ̈_d``.
    """
    return xi_d_ddot - (np.asarray(damping) * e_dot + np.asarray(stiffness) * e - u_c) / mass


def axis_admittance_command(e, e_dot, u_c, mass, damping, stiffness):
    """:func:`admittance_command` with ``ξ̈_d = 0`` on lists of Python floats, axis by axis.

    The same operations in the same order, so the same rounding; the
    per-evaluation path of the invariance controller.
    """
    axes = zip(e, e_dot, u_c, mass, damping, stiffness, strict=True)
    return [0.0 - (d * e_i_dot + k * e_i - u_i) / m_i for e_i, e_i_dot, u_i, m_i, d, k in axes]


def admittance_reference_acceleration(e_m, e_m_dot, f_ext, mass, damping, stiffness):
    """``ë_m = M_a⁻¹(f_ext - D_a ė_m - K_a e_m)`` of the plain admittance reference.

    The reference the baselines track, ``M_a ë_m + D_a ė_m + K_a e_m = f_ext``
    (eq.admittance with ``u_c = f_ext``). It equals
    ``admittance_command(e_m, e_m_dot, f_ext, mass, damping, stiffness)`` up to
    rounding: the sums are taken in the order of eq.admittance, not of
    eq.erroradmittance.

    Parameters
    ----------
    e_m, e_m_dot : array_like, shape (m,)
        Reference error ``ξ_m - ξ_d`` and its rate.
    f_ext : array_like, shape (m,)
    mass, damping, stiffness : array_like, shape (m,)
        Diagonals of ``M_a``, ``D_a``, ``K_a``.
    """
    return (f_ext - damping * e_m_dot - stiffness * e_m) / mass
