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


def admittance_matrices(mass, damping, stiffness):
    """``(A_a, B_a)`` of eq.sysmatrix for diagonal ``M_a, D_a, K_a``."""
    M = np.asarray(mass, dtype=float)
    A = second_order_matrix(np.asarray(stiffness) / M, np.asarray(damping) / M)
    m = M.size
    B = np.vstack([np.zeros((m, m)), np.diag(1.0 / M)])
    return A, B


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
    """Task acceleration ``u = ξ̈_d - M_a⁻¹(D_a ė + K_a e - u_c)`` (eq.erroradmittance)."""
    return xi_d_ddot - (np.asarray(damping) * e_dot + np.asarray(stiffness) * e - u_c) / mass
