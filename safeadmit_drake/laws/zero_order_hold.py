"""Exact discretization of ``ẋ = A x + B u`` with ``u`` held over each sample."""

import numpy as np


def zero_order_hold(A, B, period):
    """``(A_d, B_d)`` with ``x_{k+1} = A_d x_k + B_d u_k`` (zero-order hold).

    ``A_d = e^{AT}`` and ``B_d = ∫₀ᵀ e^{As} ds B``, read off the exponential
    of the block matrix ``[[A, B], [0, 0]] T``, computed by scaling and
    squaring with a Taylor series.
    """
    A = np.asarray(A, dtype=float)
    B = np.asarray(B, dtype=float).reshape(A.shape[0], -1)
    n, m = B.shape
    M = np.zeros((n + m, n + m))
    M[:n, :n] = A * period
    M[:n, n:] = B * period
    E = _expm(M)
    return E[:n, :n], E[:n, n:]


def _expm(M):
    norm = np.max(np.sum(np.abs(M), axis=1))
    squarings = max(0, int(np.ceil(np.log2(norm))) + 1) if norm > 0 else 0
    X = M / 2.0**squarings
    term = np.eye(M.shape[0])
    result = term.copy()
    for j in range(1, 20):
        term = term @ X / j
        result = result + term
    for _ in range(squarings):
        result = result @ result
    return result
