"""Adaptive gain law of the switched model-reference controller (eq.Kuplaw)."""

import functools

import numpy as np


def adaptation_matrix(adaptation_rate, B_a, P):
    """``Γ B_aᵀ 𝒫`` (m × 2m), the constant factor of eq.Kuplaw."""
    return np.asarray(adaptation_rate, dtype=float)[:, None] * (B_a.T @ P)


def switched_gain_rates(adaptation, e_a, E, mode):
    """``K̇_1, K̇_2`` under switching: eq.Kuplaw on the active rows only.

    Row ``i`` of ``K_{p_i}`` (the row :func:`active_gain` applies) follows
    ``K̇ = -Γ B_aᵀ 𝒫 e_a Eᵀ`` (eq.Kuplaw); the rows of the inactive mode are
    frozen, as the theorem's "Γ_p following the switching rule" asks.

    Parameters
    ----------
    adaptation : ndarray, shape (m, 2m)
        ``Γ B_aᵀ 𝒫`` (:func:`adaptation_matrix`).
    e_a : ndarray, shape (2m,)
        Tracking error ``E - E_r``.
    E : ndarray, shape (2m,)
        Error state ``[e; ė]`` of the arm.
    mode : array_like, shape (m,)
        Mode ``p_i ∈ {1, 2}`` of each axis.

    Returns
    -------
    ndarray, shape (2, m, 2m)
        The rates of ``K_1`` and ``K_2``, zero on the inactive rows.
    """
    rates = np.zeros(2 * adaptation.size)
    rates[active_entries(mode)] = np.outer(adaptation @ -e_a, E).ravel()
    return rates.reshape((2,) + adaptation.shape)


def active_gain(estimates, mode):
    """Applied gain: row ``i`` of ``K_{p_i}``, the estimate of axis i's mode.

    Parameters
    ----------
    estimates : ndarray, shape (2, m, 2m)
        ``K_1`` and ``K_2``.
    mode : array_like, shape (m,)
        Mode ``p_i ∈ {1, 2}`` of each axis.
    """
    estimates = np.asarray(estimates)
    return estimates.reshape(-1)[active_entries(mode)].reshape(estimates.shape[1:])


def active_entries(mode):
    """Flat indices of the applied gain (:func:`active_gain`) in the row-major ``[K_1, K_2]``.

    Row ``i`` of the applied gain is row ``i`` of ``K_{p_i}``: the ``2m``
    entries from ``(p_i - 1) m 2m + i 2m`` on.
    """
    return _entries_of_modes(tuple(mode.tolist() if isinstance(mode, np.ndarray) else mode))


@functools.cache
def _entries_of_modes(modes):
    """:func:`active_entries` of a tuple of modes."""
    m = len(modes)
    n = 2 * m
    return np.concatenate([(int(p) - 1) * m * n + i * n + np.arange(n) for i, p in enumerate(modes)])


def per_axis_lyapunov(P_axis, m):
    """``𝒫 = P ⊗ I_m`` for the ``[e; ė]`` ordering, from a 2 × 2 per-axis P."""
    return np.kron(np.asarray(P_axis, dtype=float), np.eye(m))
