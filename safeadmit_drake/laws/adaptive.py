"""Adaptive gain law of the switched model-reference controller (eq.Kuplaw)."""

import numpy as np


def adaptation_matrix(adaptation_rate, B_a, P):
    """``Γ B_aᵀ 𝒫`` (m × 2m), the constant factor of eq.Kuplaw."""
    return np.asarray(adaptation_rate, dtype=float)[:, None] * (B_a.T @ P)


def adaptive_gain_rate(adaptation_rate, B_a, P, e_a, E):
    """``K̇ = -Γ B_aᵀ 𝒫 e_a Eᵀ`` (eq.Kuplaw), an ``m × 2m`` matrix.

    Parameters
    ----------
    adaptation_rate : array_like, shape (m,)
        Diagonal of ``Γ``.
    B_a : ndarray, shape (2m, m)
    P : ndarray, shape (2m, 2m)
        Common quadratic Lyapunov function of the reference modes.
    e_a : ndarray, shape (2m,)
        Tracking error ``E - E_r``.
    E : ndarray, shape (2m,)
        Error state ``[e; ė]`` of the arm.
    """
    return -np.outer(adaptation_matrix(adaptation_rate, B_a, P) @ e_a, E)


def active_gain(estimates, mode):
    """Applied gain: row ``i`` of ``K_{p_i}``, the estimate of axis i's mode.

    Parameters
    ----------
    estimates : ndarray, shape (2, m, 2m)
        ``K_1`` and ``K_2``.
    mode : array_like, shape (m,)
        Mode ``p_i ∈ {1, 2}`` of each axis.
    """
    rows = np.arange(estimates.shape[1])
    return estimates[np.asarray(mode, dtype=int) - 1, rows, :]


def per_axis_lyapunov(P_axis, m):
    """``𝒫 = P ⊗ I_m`` for the ``[e; ė]`` ordering, from a 2 × 2 per-axis P."""
    return np.kron(np.asarray(P_axis, dtype=float), np.eye(m))
