"""High-order control-barrier-function (HOCBF) safety filter on the admittance reference.

The fifth controller filters the acceleration of the admittance reference
rather than the plant input. The reference ``ξ_r = ξ_d + e_r`` has the
state ``(ξ_r, ξ̇_r)`` and integrates a commanded acceleration ``a_r = ξ̈_r``;
its nominal value is the plain admittance acceleration of
eq.erroradmittance with ``u_c = f_ext``,

    a_nom = ξ̈_d - M_a⁻¹(D_a ė_r + K_a e_r - f_ext)

(:func:`nominal_acceleration`). The filter replaces it, at every
evaluation, by the solution of

    minimize ‖a_r - a_nom‖²  subject to  ψ₂,j = ψ̇₁,j + α₂ ψ₁,j ≥ 0  for every constraint j,

the HOCBF conditions below.

References
----------
A. D. Ames, S. Coogan, M. Egerstedt, G. Notomista, K. Sreenath and
P. Tabuada, "Control barrier functions: theory and applications", European
Control Conference (ECC), 2019.

W. Xiao and C. Belta, "Control barrier functions for systems with high
relative degree", IEEE Conference on Decision and Control (CDC), 2019; and
"High-order control barrier functions", IEEE Transactions on Automatic
Control 67(7), 2022 (early access 2021).

Constraints
-----------
The box of eq.xbound, tightened by ``margin ≥ 0``, ``k̄_i(t) = k_i(t) -
margin``, gives two constraints ``h ≤ 0`` per axis (the layout of
:func:`~safeadmit_drake.laws.box_bound.box_constraint_values`, rows upper
then lower):

    h_upper,i = ξ_r,i - k̄_i(t),        h_lower,i = -ξ_r,i - k̄_i(t).

Each has relative degree 2 in ``a_r``. With ``b = -h ≥ 0`` on the safe side
and linear class-K functions of gains ``α₁, α₂ > 0``,

    ψ₀ = b,    ψ₁ = ḃ + α₁ b,    ψ₂ = ψ̇₁ + α₂ ψ₁ = b̈ + (α₁ + α₂) ḃ + α₁α₂ b,

and the HOCBF condition is ``ψ₂ ≥ 0``. For the box, ``b̈_upper = k̄̈ - a_r,i``
and ``b̈_lower = k̄̈ + a_r,i``, so ``ψ₂ ≥ 0`` is affine in ``a_r``:

    a_r,i ≤ hi_i = k̈_i + (α₁ + α₂)(k̇_i - ξ̇_r,i) + α₁α₂ (k̄_i - ξ_r,i),
    a_r,i ≥ lo_i = -k̈_i - (α₁ + α₂)(k̇_i + ξ̇_r,i) - α₁α₂ (k̄_i + ξ_r,i).

If ``ψ₁(0) ≥ 0`` and ``b(0) ≥ 0`` for every constraint, ``ψ₂ ≥ 0`` keeps the
set ``{ψ₁ ≥ 0} ∩ {b ≥ 0}`` forward invariant (Xiao and Belta): ``ψ₁ ≥
ψ₁(0) e^(-α₂ t) ≥ 0``, then ``b ≥ b(0) e^(-α₁ t) ≥ 0``. From a state outside
that set the same condition drives ``ψ₁`` and ``b`` back up exponentially.

Closed form and QP
------------------
Every constraint involves one axis, so the QP separates: its exact
solution is the per-axis clip ``a_r,i = min(max(a_nom,i, lo_i), hi_i)``
(:func:`hocbf_filter`, the fast path). :func:`hocbf_qp` builds and solves the
same QP, ``G a_r ≤ w`` with one row per constraint, with Drake's
``MathematicalProgram`` and OSQP (Clarabel as the fall-back), the
formulation most readers would compare against.

Infeasibility
-------------
The two walls of an axis conflict when ``lo_i > hi_i``. Since ``b_upper +
b_lower = 2 k̄``, the width of the interval does not depend on the state:

    hi_i - lo_i = 2 (k̈_i + (α₁ + α₂) k̇_i + α₁α₂ k̄_i),

so the conditions are infeasible exactly when the tightened half-width
itself violates its HOCBF condition, ``k̈ + (α₁ + α₂) k̇ + α₁α₂ k̄ < 0``: a
margin larger than the half-width of a static box, or a box shrinking
faster than the gains allow (``k̇ < -α₁α₂ k̄ / (α₁ + α₂)`` when ``k̈ = 0``). A state outside
the box does not make them infeasible; it only moves the interval. Neither
function raises then: both return the least-violating acceleration, the
minimiser of the sum of squared violations of the conditions (with ``‖a_r -
a_nom‖²`` as the tie-break), with ``feasible = False``. On a conflicting axis
this is the midpoint ``(lo_i + hi_i)/2``, which violates both conditions by
``(lo_i - hi_i)/2``; the other axes keep their clip.

Default gains
-------------
``α₁ = α₂ = α = 10 1/s``: on an active wall ``b̈ + 2α ḃ + α² b = 0``, a
critically damped approach with the double pole ``-α`` (time constant
0.1 s), no overshoot through the wall. ``ψ₁ ≥ 0`` allows the speed ``v``
towards a static wall only at a distance of at least ``v/α₁``: 10 mm at
0.1 m/s. Coasting (``a_nom = 0``) towards a static wall, the filter starts
braking at the distance ``v (1/α₁ + 1/α₂) = 0.2 s · v`` (20 mm at 0.1 m/s,
8 % of the paper's 0.25 m half-width), with zero deceleration at the onset
and a peak of ``α v / e`` (0.37 m/s² at 0.1 m/s) after ``1/α = 0.1 s``; the
reference then creeps to the wall as ``b = v (2/α + t) e^(-α t)``. The
braking is gentle next to the admittance's own accelerations, and 20 mm at
the speeds of guided motion leaves most of the box to the compliant
behaviour. The paper's box (``k ≥ 0.24 m``, ``|k̇| ≤ 0.0075 m/s``, no margin)
keeps the half-width's own condition ``k̈ + 20 k̇ + 100 k̄ ≥ 23.8 m/s² > 0``,
far from infeasible. Larger gains let the reference nearer the wall at
speed (less conservative) at the price of harder, later braking and of
more sensitivity to sampling.
"""

import dataclasses

import numpy as np

from safeadmit_drake.laws.admittance import admittance_command


@dataclasses.dataclass(frozen=True)
class HocbfParameters:
    """Gains of the linear class-K functions and the box tightening.

    Attributes
    ----------
    alpha1, alpha2 : float
        ``α₁, α₂ > 0`` (1/s) of ``ψ₁ = ḃ + α₁ b`` and ``ψ₂ = ψ̇₁ + α₂ ψ₁``.
    margin : float
        ``margin ≥ 0`` (m): the filter keeps ``|ξ_r,i| ≤ k̄_i = k_i - margin``.
    """

    alpha1: float = 10.0
    alpha2: float = 10.0
    margin: float = 0.0

    def __post_init__(self):
        for name in ("alpha1", "alpha2"):
            value = getattr(self, name)
            if not (np.isfinite(value) and value > 0):
                raise ValueError(f"{name} must be a positive finite gain, got {value}")
        if not (np.isfinite(self.margin) and self.margin >= 0):
            raise ValueError(f"margin must be non-negative and finite, got {self.margin}")

    def filter(self, a_nom, xi, xi_dot, k, k_dot, k_ddot, method="closed_form"):
        """Filter ``a_nom``: :func:`hocbf_filter` (``"closed_form"``) or :func:`hocbf_qp` (``"qp"``)."""
        if method == "closed_form":
            return hocbf_filter(a_nom, xi, xi_dot, k, k_dot, k_ddot, self)
        if method == "qp":
            return hocbf_qp(a_nom, xi, xi_dot, k, k_dot, k_ddot, self)
        raise ValueError(f"method must be 'closed_form' or 'qp', got {method!r}")


DEFAULT_PARAMETERS = HocbfParameters()


@dataclasses.dataclass(frozen=True)
class HocbfResult:
    """The filtered reference acceleration and the state of the conditions.

    Attributes
    ----------
    acceleration : ndarray, shape (m,) (or (..., m) from a batch)
        ``a_r``: the QP's solution, or the least-violating acceleration when
        ``feasible`` is False.
    active : ndarray of bool, shape (2, m) (or (..., 2, m))
        Rows upper, lower: the condition ``ψ₂ ≥ 0`` holds with equality (to
        ``1e-9 (1 + |a_r,i|)``) or is violated at ``acceleration``.
    violation : ndarray, shape (2, m) (or (..., 2, m))
        ``-ψ₂`` of each violated condition at ``acceleration``, zero for the
        satisfied ones (all zero when feasible).
    feasible : bool
        Whether all conditions could be met (``lo_i ≤ hi_i`` on every axis).
    """

    acceleration: np.ndarray
    active: np.ndarray
    violation: np.ndarray
    feasible: bool


def nominal_acceleration(xi_r, xi_r_dot, xi_d, xi_d_dot, xi_d_ddot, f_ext, mass, damping, stiffness):
    """``a_nom = ξ̈_d - M_a⁻¹(D_a ė_r + K_a e_r - f_ext)`` with ``e_r = ξ_r - ξ_d`` (eq.erroradmittance).

    The acceleration of the plain admittance reference (eq.admittance with
    ``u_c = f_ext``) at the filtered reference's state.

    Parameters
    ----------
    xi_r, xi_r_dot : array_like, shape (m,)
        Reference state.
    xi_d, xi_d_dot, xi_d_ddot : array_like, shape (m,)
        Desired trajectory.
    f_ext : array_like, shape (m,)
    mass, damping, stiffness : array_like, shape (m,)
        Diagonals of ``M_a``, ``D_a``, ``K_a``.
    """
    e = np.asarray(xi_r, dtype=float) - xi_d
    e_dot = np.asarray(xi_r_dot, dtype=float) - xi_d_dot
    return admittance_command(e, e_dot, f_ext, mass, damping, stiffness, xi_d_ddot)


def barrier_values(xi, xi_dot, k, k_dot, params=DEFAULT_PARAMETERS):
    """``b = -h`` and ``ψ₁ = ḃ + α₁ b`` of the upper and lower constraints.

    Parameters
    ----------
    xi, xi_dot : array_like, shape (..., m)
        Reference position and velocity.
    k, k_dot : array_like, shape (m,)
        Box half-width and its rate (eq.xbound), before the tightening.
    params : HocbfParameters

    Returns
    -------
    b, psi1 : ndarray, shape (..., 2, m)
        Rows upper (``b = k̄ - ξ``), lower (``b = k̄ + ξ``).
    """
    xi = np.asarray(xi, dtype=float)
    xi_dot = np.asarray(xi_dot, dtype=float)
    k_bar = np.asarray(k, dtype=float) - params.margin
    k_dot = np.asarray(k_dot, dtype=float)
    b = np.stack(np.broadcast_arrays(k_bar - xi, k_bar + xi), axis=-2)
    b_dot = np.stack(np.broadcast_arrays(k_dot - xi_dot, k_dot + xi_dot), axis=-2)
    return b, b_dot + params.alpha1 * b


def hocbf_interval(xi, xi_dot, k, k_dot, k_ddot, params=DEFAULT_PARAMETERS):
    """The per-axis interval ``[lo, hi]`` of accelerations meeting both conditions.

    ``hi = k̈ + (α₁ + α₂)(k̇ - ξ̇) + α₁α₂(k̄ - ξ)`` (upper wall) and
    ``lo = -k̈ - (α₁ + α₂)(k̇ + ξ̇) - α₁α₂(k̄ + ξ)`` (lower wall), with
    ``k̄ = k - margin``: the interval centred on ``-(α₁ + α₂)ξ̇ - α₁α₂ξ`` with
    the state-independent half-width ``k̈ + (α₁ + α₂)k̇ + α₁α₂k̄``, empty
    (``lo > hi``) when that is negative and the walls conflict.

    Parameters
    ----------
    xi, xi_dot : array_like, shape (..., m)
    k, k_dot, k_ddot : array_like, shape (m,)
        Box half-width and its derivatives (eq.xbound), before the tightening.
    params : HocbfParameters

    Returns
    -------
    lo, hi : ndarray, shape (..., m)
    """
    c1 = params.alpha1 + params.alpha2
    c0 = params.alpha1 * params.alpha2
    k_bar = np.asarray(k, dtype=float) - params.margin
    half_width = np.asarray(k_ddot, dtype=float) + c1 * np.asarray(k_dot, dtype=float) + c0 * k_bar
    centre = -(c1 * np.asarray(xi_dot, dtype=float) + c0 * np.asarray(xi, dtype=float))
    return centre - half_width, centre + half_width


def hocbf_constraints(xi, xi_dot, k, k_dot, k_ddot, params=DEFAULT_PARAMETERS):
    """The HOCBF conditions as the linear inequality ``G a_r ≤ w``.

    Row ``j`` is ``ψ₂,j ≥ 0`` of constraint ``j``, ordered upper walls of axes
    ``0..m-1``, then lower walls: ``G = [I; -I]``, ``w = [hi; -lo]``
    (:func:`hocbf_interval`).

    Parameters
    ----------
    xi, xi_dot : array_like, shape (m,)
    k, k_dot, k_ddot : array_like, shape (m,)
    params : HocbfParameters

    Returns
    -------
    G : ndarray, shape (2m, m)
    w : ndarray, shape (2m,)
    """
    lo, hi = hocbf_interval(xi, xi_dot, k, k_dot, k_ddot, params)
    lo, hi = np.broadcast_arrays(np.atleast_1d(lo), np.atleast_1d(hi))
    if lo.ndim != 1:
        raise ValueError(f"the QP takes one state of shape (m,), got shape {lo.shape}")
    eye = np.eye(lo.size)
    return np.vstack([eye, -eye]), np.concatenate([hi, -lo])


def hocbf_filter(a_nom, xi, xi_dot, k, k_dot, k_ddot, params=DEFAULT_PARAMETERS):
    """Closed-form solution of the HOCBF QP: the per-axis clip of ``a_nom``.

    ``a_r,i = min(max(a_nom,i, lo_i), hi_i)`` where ``lo_i ≤ hi_i``
    (:func:`hocbf_interval`), the exact minimiser of ``‖a_r - a_nom‖²``
    subject to ``ψ₂ ≥ 0`` for both walls of every axis. On an axis with
    ``lo_i > hi_i`` the result is the least-violating ``(lo_i + hi_i)/2`` and
    ``feasible`` is False (module docstring). Broadcasts over leading
    dimensions (``feasible`` is then over all of them).

    Parameters
    ----------
    a_nom : array_like, shape (..., m)
        Nominal reference acceleration (:func:`nominal_acceleration`).
    xi, xi_dot : array_like, shape (..., m)
        Reference position and velocity ``ξ_r, ξ̇_r``.
    k, k_dot, k_ddot : array_like, shape (m,)
        Box half-width and its derivatives (eq.xbound), before the tightening.
    params : HocbfParameters

    Returns
    -------
    HocbfResult
    """
    lo, hi = hocbf_interval(xi, xi_dot, k, k_dot, k_ddot, params)
    a = np.atleast_1d(np.minimum(np.maximum(np.asarray(a_nom, dtype=float), lo), hi))
    conflict = lo > hi
    feasible = not conflict.any()
    if not feasible:
        a = np.where(conflict, 0.5 * (lo + hi), a)
    residual = np.empty(a.shape[:-1] + (2,) + a.shape[-1:])
    np.subtract(a, hi, out=residual[..., 0, :])
    np.subtract(lo, a, out=residual[..., 1, :])
    return _result(a, residual, feasible)


def hocbf_qp(a_nom, xi, xi_dot, k, k_dot, k_ddot, params=DEFAULT_PARAMETERS, solver=None):
    """Solve the HOCBF QP ``min ‖a_r - a_nom‖²`` subject to ``G a_r ≤ w`` with Drake.

    Builds a ``MathematicalProgram`` from :func:`hocbf_constraints` and solves
    it with OSQP (tolerances 1e-12, about 1e-10 on the solution; polishing
    is off, it is no more accurate here and prints to stdout); when OSQP is
    unavailable or fails, with Clarabel (about 1e-7). When the conditions are infeasible
    it does not raise: it solves ``min Σ s_j²`` s.t. ``G a_r - s ≤ w``,
    ``s ≥ 0`` for the least violations ``s*``, then ``min ‖a_r - a_nom‖²``
    s.t. ``G_j a_r = w_j + s*_j`` on the violated rows (every least-violating
    acceleration meets them with equality) and ``G_j a_r ≤ w_j`` on the
    others, and returns that acceleration with ``feasible = False``: the
    least-violating acceleration of the module docstring, equal to
    :func:`hocbf_filter`'s.

    Parameters
    ----------
    a_nom, xi, xi_dot : array_like, shape (m,)
    k, k_dot, k_ddot : array_like, shape (m,)
        As for :func:`hocbf_filter` (one state, no broadcasting).
    params : HocbfParameters
    solver : {None, "osqp", "clarabel"}
        ``None`` for OSQP with the Clarabel fall-back; otherwise only that solver.

    Returns
    -------
    HocbfResult

    Raises
    ------
    RuntimeError
        When no solver reports a solution or infeasibility (e.g. iteration limits).
    """
    from pydrake.solvers import MathematicalProgram

    G, w = hocbf_constraints(xi, xi_dot, k, k_dot, k_ddot, params)
    m = G.shape[1]
    a_nom = np.broadcast_to(np.asarray(a_nom, dtype=float), (m,))

    def distance_program(lower, upper):
        prog = MathematicalProgram()
        a = prog.NewContinuousVariables(m, "a")
        prog.AddQuadraticErrorCost(np.eye(m), a_nom, a)
        prog.AddLinearConstraint(G, lower, upper, a)
        return prog, a

    prog, a = distance_program(np.full(w.size, -np.inf), w)
    result = _solve(prog, solver)
    feasible = result.is_success()
    if not feasible:
        if not _reports_infeasible(result):
            raise RuntimeError(f"the HOCBF QP was not solved ({result.get_solution_result()})")
        # Least violations s*: unique, as the minimiser of a strictly convex function of s.
        relaxed = MathematicalProgram()
        a_relaxed = relaxed.NewContinuousVariables(m, "a")
        slack = relaxed.NewContinuousVariables(w.size, "s")
        relaxed.AddQuadraticErrorCost(np.eye(w.size), np.zeros(w.size), slack)
        relaxed.AddLinearConstraint(
            np.hstack([G, -np.eye(w.size)]), np.full(w.size, -np.inf), w, np.concatenate([a_relaxed, slack])
        )
        relaxed.AddBoundingBoxConstraint(0.0, np.inf, slack)
        relaxed_result = _solve(relaxed, solver)
        if not relaxed_result.is_success():
            raise RuntimeError(
                f"the least-violation QP was not solved ({relaxed_result.get_solution_result()})"
            )
        least = np.maximum(G @ relaxed_result.GetSolution(a_relaxed) - w, 0.0)
        # Every least-violating a_r meets a violated row with equality, G_j a_r = w_j + s*_j.
        violated = least > 1e-9 * (1.0 + np.abs(w))
        prog, a = distance_program(np.where(violated, w + least, -np.inf), np.where(violated, w + least, w))
        result = _solve(prog, solver)
        if not result.is_success():
            raise RuntimeError(f"the least-violating QP was not solved ({result.get_solution_result()})")
    acceleration = result.GetSolution(a)
    residual = (G @ acceleration - w).reshape(2, m)
    return _result(acceleration, residual, feasible)


def _result(acceleration, residual, feasible):
    """:class:`HocbfResult` from the residuals ``-ψ₂`` (``G a - w``), rows upper, lower."""
    tolerance = 1e-9 * (1.0 + np.abs(acceleration))[..., None, :]
    return HocbfResult(
        acceleration=acceleration,
        active=residual >= -tolerance,
        violation=np.where(residual > tolerance, residual, 0.0),
        feasible=feasible,
    )


def _reports_infeasible(result):
    from pydrake.solvers import SolutionResult

    return result.get_solution_result() in (
        SolutionResult.kInfeasibleConstraints,
        SolutionResult.kInfeasibleOrUnbounded,
    )


_SOLVER_OPTIONS = {
    "osqp": {"eps_abs": 1e-12, "eps_rel": 1e-12, "polishing": 0, "max_iter": 50000},
    "clarabel": {"tol_gap_abs": 1e-12, "tol_gap_rel": 1e-12, "tol_feas": 1e-12, "tol_ktratio": 1e-10},
}


def _solve(prog, solver):
    """Solve with OSQP, falling back to Clarabel, or with the one ``solver`` named."""
    from pydrake.solvers import ClarabelSolver, OsqpSolver, SolverOptions

    classes = {"osqp": OsqpSolver, "clarabel": ClarabelSolver}
    if solver is None:
        names = ["osqp", "clarabel"]
    elif solver in classes:
        names = [solver]
    else:
        raise ValueError(f"solver must be None, 'osqp' or 'clarabel', got {solver!r}")
    result = None
    for name in names:
        instance = classes[name]()
        if not instance.available():
            continue
        options = SolverOptions()
        for key, value in _SOLVER_OPTIONS[name].items():
            options.SetOption(instance.solver_id(), key, value)
        result = instance.Solve(prog, None, options)
        if result.is_success() or _reports_infeasible(result):
            return result
    if result is None:
        raise RuntimeError(f"none of the solvers {names} is available")
    return result
