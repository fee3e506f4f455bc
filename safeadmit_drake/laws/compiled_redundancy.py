"""The task-space terms and computed torque of a redundant arm at one state, compiled (numba).

The laws of :mod:`safeadmit_drake.laws.redundancy` for one state, evaluated in
one call of compiled code from what ``MultibodyPlant`` gives (a sampled
controller of a 7-joint arm would otherwise spend most of its period in the
Python interpreter): the posture term, the rotation error and orientation
target, the dynamically consistent inverse ``J̄`` and the computed torque
(eq.controlinput) as an affine map of the task command,

``τ(u, f) = T_u u + τ₀ - Jᵀ f``,  ``T_u = M G``,  ``τ₀ = M (c - G J̇ v) + h``,

where ``v̇ = G (u - J̇ v) + c`` is the joint acceleration of
:func:`~safeadmit_drake.laws.redundancy.redundant_joint_acceleration`
(``G = J̄``, ``c = N v̇₀``) or, when the orientation is held too, of
:func:`~safeadmit_drake.laws.redundancy.prioritized_joint_acceleration`
(``P = (J_ω N)⁺``, ``G = (I - N P J_ω) J̄``, ``c = N (P r_ω + (I - P J_ω N) v̇₀)``):
the same equations regrouped, so both agree to rounding. ``J̄`` is computed
as there, ``L⁻ᵀ Q R⁻ᵀ`` from ``M = L Lᵀ`` and ``L⁻¹ Jᵀ = Q R``, with the same
conditioning bounds on ``J`` (absolute and relative to ``σ_max(J)``); ``σ_min(J_ω N)`` is
computed where its bound falls below ``ε``. Where a bound fails, or ``σ_min(J_ω N) < ε``, the
status says so, and the caller takes the laws' own path (which raises with ``σ_min``, or damps
``(J_ω N)⁺``, :func:`~safeadmit_drake.laws.redundancy.secondary_inverse`).
"""

import math

import numpy as np

from safeadmit_drake.laws.compiled_cache import compiled

#: :func:`redundant_arm_terms` succeeded.
OK = 0
#: The bound ``det(J Jᵀ) / tr(J Jᵀ)^(m-1)`` on ``σ_min(J)²`` is below ``tol²`` or ``relative²`` of the
#: bound ``tr(J Jᵀ)`` on ``σ_max(J)²``: the singular values must be computed.
SINGULAR_BOUND = 1
#: ``M`` is not positive definite.
NOT_POSITIVE_DEFINITE = 2
#: ``σ_min(J_ω N)`` is below ``ε``: its inverse is damped (the laws' path).
SECONDARY_RANK = 3


@compiled
def _mm(A, B):
    """``A B`` by loops: at these sizes a BLAS call costs more than the products."""
    n, k = A.shape
    C = np.zeros((n, B.shape[1]))
    for i in range(n):
        for j in range(k):
            a = A[i, j]
            for c in range(B.shape[1]):
                C[i, c] += a * B[j, c]
    return C


@compiled
def _mv(A, x):
    """``A x`` by loops."""
    y = np.zeros(A.shape[0])
    for i in range(A.shape[0]):
        s = 0.0
        for j in range(A.shape[1]):
            s += A[i, j] * x[j]
        y[i] = s
    return y


@compiled
def _cholesky(A):
    """``(L, ok)``: the lower Cholesky factor of a symmetric ``A``; ``ok``: it is positive definite."""
    n = A.shape[0]
    L = np.zeros((n, n))
    for j in range(n):
        s = A[j, j]
        for k in range(j):
            s -= L[j, k] * L[j, k]
        if not s > 0.0:
            return L, False
        d = math.sqrt(s)
        L[j, j] = d
        for i in range(j + 1, n):
            s = A[i, j]
            for k in range(j):
                s -= L[i, k] * L[j, k]
            L[i, j] = s / d
    return L, True


@compiled
def _solve_lower(L, B):
    """``L⁻¹ B`` for a lower triangular ``L``."""
    n, k = B.shape
    X = B.copy()
    for c in range(k):
        for i in range(n):
            s = X[i, c]
            for j in range(i):
                s -= L[i, j] * X[j, c]
            X[i, c] = s / L[i, i]
    return X


@compiled
def _solve_upper(U, B):
    """``U⁻¹ B`` for an upper triangular ``U`` (back substitution)."""
    n, k = B.shape
    X = np.empty((n, k))
    for c in range(k):
        for i in range(n - 1, -1, -1):
            s = B[i, c]
            for j in range(i + 1, n):
                s -= U[i, j] * X[j, c]
            X[i, c] = s / U[i, i]
    return X


@compiled
def _reflect(V, beta, j, X, c):
    """Column ``c`` of ``X`` through ``I - β v vᵀ``, ``v`` the column ``j`` of ``V`` from row ``j``."""
    n = X.shape[0]
    s = 0.0
    for i in range(j, n):
        s += V[i, j] * X[i, c]
    s *= beta
    for i in range(j, n):
        X[i, c] -= s * V[i, j]


@compiled
def _thin_qr(X):
    """``(Q, R)`` of a tall ``X`` (n × k) by Householder reflections, as LAPACK ``geqrf``/``orgqr``."""
    n, k = X.shape
    A = X.copy()
    V = np.zeros((n, k))
    beta = np.zeros(k)
    for j in range(k):
        norm = 0.0
        for i in range(j, n):
            norm += A[i, j] * A[i, j]
        norm = math.sqrt(norm)
        alpha = -norm if A[j, j] >= 0.0 else norm
        for i in range(j, n):
            V[i, j] = A[i, j]
        V[j, j] -= alpha
        vv = 0.0
        for i in range(j, n):
            vv += V[i, j] * V[i, j]
        beta[j] = 0.0 if vv == 0.0 else 2.0 / vv
        for c in range(j, k):
            _reflect(V, beta[j], j, A, c)
    R = np.zeros((k, k))
    for i in range(k):
        for c in range(i, k):
            R[i, c] = A[i, c]
    Q = np.zeros((n, k))
    for i in range(k):
        Q[i, i] = 1.0
    for j in range(k - 1, -1, -1):
        for c in range(k):
            _reflect(V, beta[j], j, Q, c)
    return Q, R


@compiled
def _diagonal_product_squared(R):
    """``∏ r_ii²``, the determinant of ``Rᵀ R``."""
    d = 1.0
    for i in range(R.shape[0]):
        d *= R[i, i] * R[i, i]
    return d


@compiled
def _conditioning_bound_holds(J, tol, relative):
    """Whether ``det G / tr(G)^(m-1) ≥ max(tol², relative² tr G)`` for ``G = J Jᵀ``.

    The left side is a lower bound on ``σ_min(J)²`` and ``tr G`` an upper bound on ``σ_max(J)²``.
    """
    G = _mm(J, J.T)
    L, ok = _cholesky(G)
    if not ok:
        return False
    m = G.shape[0]
    trace = 0.0
    for i in range(m):
        trace += G[i, i]
    return _diagonal_product_squared(L) >= max(tol * tol, relative * relative * trace) * trace ** (m - 1)


@compiled
def _smallest_singular_value(R):
    """``σ_min`` of a square ``R``: the square root of the smallest eigenvalue of ``Rᵀ R``."""
    return math.sqrt(max(0.0, np.linalg.eigvalsh(_mm(R.T, R))[0]))


@compiled
def _rotation_error(R, R_ref):
    """``θ a`` of ``R R₀ᵀ`` (:func:`~safeadmit_drake.laws.redundancy.rotation_error`)."""
    A = _mm(R, R_ref.T)
    x, y, z = 0.5 * (A[2, 1] - A[1, 2]), 0.5 * (A[0, 2] - A[2, 0]), 0.5 * (A[1, 0] - A[0, 1])
    sine = math.sqrt(x * x + y * y + z * z)
    error = np.array([x, y, z])
    if sine < 1e-12:
        return error
    angle = math.atan2(sine, 0.5 * (A[0, 0] + A[1, 1] + A[2, 2] - 1.0))
    return error * (angle / sine)


@compiled
def redundant_arm_terms(
    q,
    v,
    axes,
    pose,
    spatial_jacobian,
    spatial_bias,
    mass_matrix,
    bias_term,
    gravity,
    nominal_posture,
    posture_stiffness,
    posture_damping,
    reference_rotation,
    hold_orientation,
    orientation_stiffness,
    orientation_damping,
    tol,
    relative,
    secondary_threshold,
):
    """The task-space terms of a redundant arm at ``x = [q; v]`` and its computed torque's affine map.

    Parameters
    ----------
    q, v : (n,) ndarray
    axes : (m,) int ndarray
        The task's world axes.
    pose : (4, 4) ndarray
        ``X_WF`` of the end-effector frame, ``[[R, p], [0, 1]]``.
    spatial_jacobian : (6, n) ndarray
        ``[J_ω; J_v]`` of the frame's origin in world.
    spatial_bias : (6,) ndarray
        ``[J̇_ω v; J̇_v v]``.
    mass_matrix, bias_term, gravity : ndarray
        ``M`` (n × n), ``C(q, v) v + D v`` (with the joints' damping) and ``τ_g(q)`` (n).
    nominal_posture, posture_stiffness, posture_damping : (n,) ndarray
        ``q_nom``, ``K_p`` and ``K_d`` of ``v̇₀ = -K_p (q - q_nom) - K_d v``.
    reference_rotation : (3, 3) ndarray
        ``R₀``, held when ``hold_orientation``.
    hold_orientation : bool
    orientation_stiffness, orientation_damping : float
        ``K`` and ``D`` of ``ω̇* = -K e_R - D ω``.
    tol, relative : float
        The bounds on ``σ_min(J)`` and on ``σ_min(J) / σ_max(J)``.
    secondary_threshold : float
        ``ε`` of :func:`~safeadmit_drake.laws.redundancy.secondary_inverse`: where
        ``σ_min(J_ω N) < ε`` (computed where the bound ``det(J_ω N (J_ω N)ᵀ) / ‖J_ω N‖_F⁴``
        on ``σ_min(J_ω N)²`` is below ``ε²``) the status is :data:`SECONDARY_RANK`.

    Returns
    -------
    status : int
        :data:`OK`, or why the laws' own path must be taken (then the last
        three entries are not to be used).
    position, velocity : (m,) ndarray
        ``ξ`` and ``ξ̇ = J v``.
    jacobian, bias_acceleration : (m, n), (m,) ndarray
        ``J`` and ``J̇ v`` on the task axes.
    bias_force, posture : (n,) ndarray
        ``h = C v + D v - τ_g`` and ``v̇₀``.
    orientation_jacobian, orientation_rhs : (3, n), (3,) ndarray
        ``J_ω`` and ``r_ω`` (:func:`~safeadmit_drake.laws.redundancy.orientation_target`).
    inverse, torque_gain, torque_offset : (n, m), (n, m), (n,) ndarray
        ``J̄``, ``T_u`` and ``τ₀``.
    """
    n = v.size
    m = axes.size
    J = np.empty((m, n))
    Jdot_v = np.empty(m)
    position = np.empty(m)
    for a in range(m):
        axis = axes[a]
        J[a] = spatial_jacobian[3 + axis]
        Jdot_v[a] = spatial_bias[3 + axis]
        position[a] = pose[axis, 3]
    velocity = _mv(J, v)
    bias = bias_term - gravity
    posture = -posture_stiffness * (q - nominal_posture) - posture_damping * v
    J_w = np.ascontiguousarray(spatial_jacobian[:3])
    r_w = np.zeros(3)
    if hold_orientation:
        error = _rotation_error(pose[:3, :3], reference_rotation)
        r_w = -orientation_stiffness * error - orientation_damping * _mv(J_w, v) - spatial_bias[:3]
    J_bar = np.zeros((n, m))
    T_u = np.zeros((n, m))
    tau0 = np.zeros(n)
    terms = (position, velocity, J, Jdot_v, bias, posture, J_w, r_w)
    if not _conditioning_bound_holds(J, tol, relative):
        return (SINGULAR_BOUND,) + terms + (J_bar, T_u, tau0)
    L, ok = _cholesky(mass_matrix)
    if not ok:
        return (NOT_POSITIVE_DEFINITE,) + terms + (J_bar, T_u, tau0)
    Q, R = _thin_qr(_solve_lower(L, np.ascontiguousarray(J.T)))  # L⁻¹ Jᵀ = Q R
    J_bar = _solve_upper(L.T, _solve_upper(R, Q.T).T)  # L⁻ᵀ Q R⁻ᵀ
    N = np.eye(n) - _mm(J_bar, J)
    if hold_orientation:
        J2N = _mm(J_w, N)
        Q2, R2 = _thin_qr(np.ascontiguousarray(J2N.T))
        frobenius2 = 0.0
        for i in range(3):
            for j in range(n):
                frobenius2 += J2N[i, j] * J2N[i, j]
        if not _diagonal_product_squared(R2) >= secondary_threshold * secondary_threshold * frobenius2**2:
            if not _smallest_singular_value(R2) >= secondary_threshold:  # σ(J_ω N) = σ(R₂)
                return (SECONDARY_RANK,) + terms + (J_bar, T_u, tau0)
        P = _solve_upper(R2, Q2.T).T  # (J_ω N)⁺ = Q R⁻ᵀ
        G = J_bar - _mm(N, _mm(P, _mm(J_w, J_bar)))
        c = _mv(N, _mv(P, r_w) + posture - _mv(P, _mv(J2N, posture)))
    else:
        G = J_bar
        c = _mv(N, posture)
    T_u = _mm(mass_matrix, G)
    tau0 = _mv(mass_matrix, c - _mv(G, Jdot_v)) + bias
    return (OK,) + terms + (J_bar, T_u, tau0)
