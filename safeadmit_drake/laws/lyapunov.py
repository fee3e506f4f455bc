"""Common quadratic Lyapunov functions for the reference modes.

The theorem of section III needs ``𝒫 > 0`` with ``A_pᵀ𝒫 + 𝒫A_p < 0`` for
every mode; ``= -I`` as printed has no solution for two different ``A_p``,
but ``≤ -I`` (after scaling) is all the proof's ``V̇ ≤ -½|e_a|²`` uses.
"""

import numpy as np

PAPER_LYAPUNOV = np.array([[244.4, 35.05], [35.05, 42.54]])
"""The paper's per-axis 𝒫 (simulation section)."""


class NoCommonLyapunovError(ValueError):
    """No common quadratic Lyapunov function exists for the given matrices."""


def lyapunov_decrease(P, A):
    """Largest eigenvalue of ``AᵀP + PA`` (negative for a decrease)."""
    return float(np.max(np.linalg.eigvalsh(A.T @ P + P @ A)))


def is_common_lyapunov(P, matrices, tolerance=0.0):
    """True when ``P > 0`` and ``AᵀP + PA < -tolerance`` for every ``A``."""
    P = np.asarray(P, dtype=float)
    if not np.allclose(P, P.T) or np.min(np.linalg.eigvalsh(P)) <= 0:
        return False
    return all(lyapunov_decrease(P, A) < -tolerance for A in matrices)


def common_lyapunov_function(matrices):
    """Solve the LMI ``P ⪰ I``, ``AᵀP + PA ⪯ -I`` (all A) for min ``tr P``.

    Uses Drake's ``MathematicalProgram`` with the default SDP solver
    (Clarabel in the pip wheel).

    Raises
    ------
    NoCommonLyapunovError
        When the LMI is infeasible.
    """
    from pydrake.solvers import MathematicalProgram, Solve

    n = matrices[0].shape[0]
    prog = MathematicalProgram()
    P = prog.NewSymmetricContinuousVariables(n, "P")
    prog.AddPositiveSemidefiniteConstraint(_affine(P, lambda i, j: P[i, j], -np.eye(n)))
    for A in matrices:
        lyapunov = _affine(
            P,
            lambda i, j, A=A: -sum(A[k, i] * P[k, j] + P[i, k] * A[k, j] for k in range(n)),
            -np.eye(n),
        )
        prog.AddPositiveSemidefiniteConstraint(lyapunov)
    prog.AddLinearCost(sum(P[i, i] for i in range(n)))
    result = Solve(prog)
    if not result.is_success():
        raise NoCommonLyapunovError(
            f"the LMI for a common Lyapunov function is infeasible ({result.get_solution_result()})"
        )
    P_value = result.GetSolution(P)
    P_value = 0.5 * (P_value + P_value.T)
    if not is_common_lyapunov(P_value, matrices):
        raise NoCommonLyapunovError("the SDP solution is not a common Lyapunov function")
    return P_value


def _affine(P, entry, offset):
    """Symbolic matrix ``entry(i, j) + offset[i, j]`` built entry by entry
    (numpy's object-array arithmetic warns on Drake expressions)."""
    n = P.shape[0]
    return np.array([[entry(i, j) + offset[i, j] for j in range(n)] for i in range(n)])
