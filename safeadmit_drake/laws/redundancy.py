"""Task-space inverse of a redundant arm with a null-space posture term.

The computed torque (eq.controlinput) ``τ = M v̇ + C q̇ + G - Jᵀ f_ext``
linearises the arm to ``q̈ = v̇``; choosing ``v̇`` with ``J v̇ = u - J̇ q̇``
gives ``ξ̈ = u``, the double integrator that the admittance law
(eq.erroradmittance) is designed for. With ``n`` joints and ``m < n`` task
axes that equation has an ``(n - m)``-dimensional family of solutions. This
module picks

``v̇ = J̄ (u - J̇ v) + N v̇₀``,  ``N = I - J̄ J``,

with the dynamically consistent generalised inverse

``J̄ = M⁻¹ Jᵀ (J M⁻¹ Jᵀ)⁻¹``

and the posture acceleration

``v̇₀ = -K_p (q - q_nom) - K_d v``.

Why ``J̄`` rather than the plain pseudo-inverse ``J⁺ = Jᵀ (J Jᵀ)⁻¹``: both
satisfy ``J J̄ = J J⁺ = I``, so either leaves ``ξ̈ = u`` exact, and both
make ``N`` a projector onto the null space of ``J``. They differ in which
solution they pick and along which direction ``N`` projects:

* ``J̄ r`` is the solution of ``J v̇ = r`` of least kinetic-energy metric
  ``v̇ᵀ M v̇`` (Gauss's least constraint), which does not depend on the
  units or the parametrisation of the joints; ``J⁺ r`` minimises
  ``‖v̇‖₂`` and does.
* The torque ``M J̄ r = Jᵀ Λ r``, ``Λ = (J M⁻¹ Jᵀ)⁻¹``, is the
  operational-space force ``Λ r`` mapped through ``Jᵀ``: the task part of
  ``τ`` is a force at the end-effector, and the null-space part
  ``M N v̇₀ = Nᵀ (M v̇₀)`` is filtered by ``Nᵀ = I - Jᵀ J̄ᵀ``, which is the
  projector for which *any* torque ``Nᵀ τ₀`` gives no task acceleration
  (``J M⁻¹ Nᵀ = 0``). That property holds for torques that do not go
  through ``M v̇`` (e.g. friction compensation added later), which the
  pseudo-inverse projector does not give.
* ``M`` is already needed for ``τ``; the cost is a Cholesky factorisation
  of ``M``, a thin QR of the ``n × m`` matrix ``L⁻¹ Jᵀ`` and an ``m × m``
  triangular inverse.

Singularities of the task are not damped: a damped least-squares inverse
would make ``J v̇ ≠ u - J̇ v`` and so silently change the task dynamics the
safety guarantees are proved for. Instead, when the smallest singular value of
``J`` is below :data:`SINGULAR_TOLERANCE`, or (for a wide ``J``, a redundant
arm) below :data:`RELATIVE_SINGULAR_TOLERANCE` of its largest, a
:class:`numpy.linalg.LinAlgError` is raised. Since ``M`` is positive definite,
``J M⁻¹ Jᵀ`` is singular exactly when ``J`` is. A secondary task in the null space of the task (the
end effector's orientation) is another matter: ``J N = 0`` keeps ``J v̇ = r``
whatever its inverse, so near a conflict of the two tasks (``σ_min(J_ω N)``
small, as when an arm with a wrist offset stretches its elbow) that inverse
is damped (:func:`secondary_inverse`) and the orientation yields, where an
undamped one would command torques without bound.
"""

import math

import numpy as np
from scipy.linalg import blas, lapack

# LAPACK and BLAS called directly: at these sizes numpy.linalg's checks cost more than the
# factorizations. Triangular solves go through BLAS trsm, not LAPACK trtrs, which OpenBLAS runs on
# several threads even for a 7 × 3 right-hand side: on a loaded machine its tail reached milliseconds.
_potrf, _trsm, _geqrf, _orgqr = lapack.dpotrf, blas.dtrsm, lapack.dgeqrf, lapack.dorgqr

#: Default bound on the smallest singular value of the task Jacobian ``J``
#: (metres per radian for a translational ``J``). Below it the arm is taken
#: to be at a kinematic singularity. ``(J M⁻¹ Jᵀ)⁻¹`` grows as ``σ_min⁻²``, so
#: at ``1e-3`` the task force would already be ``10⁶`` times its size at
#: ``σ_min ≈ 1``; the two-link arm reaches it within about 7 mrad of a
#: straight elbow, far from the poses its scenarios use (``σ_min ≥ 0.1``).
SINGULAR_TOLERANCE = 1e-3

#: Default bound on ``σ_min(J) / σ_max(J)`` of a redundant arm's task Jacobian, the inverse of
#: its condition number: a pure number, whatever the arm's size (``σ_max`` is about its reach).
#: Below it ``Λ = (J M⁻¹ Jᵀ)⁻¹`` is more than ``1 / 0.05² = 400`` times stiffer along the weakest
#: direction than along the strongest. The UR3 of example-robot-data, stretched in the box of
#: ``docs/examples/ur5.yaml``, is stopped at 0.05 with its torques within 0.12 of its effort
#: limits (at 0.01 they were 1.4 times them); the named scenarios' arms stay above 0.31 and the
#: catalogue's in ``arm-box`` above 0.19. A square ``J`` (the two-link arm) has no such bound.
RELATIVE_SINGULAR_TOLERANCE = 0.05

#: ``ε``: below this smallest singular value of a secondary task's ``J_ω N``
#: (rad/s per rad/s of the joints, so a pure number for revolute joints) its inverse is damped.
#: The named scenarios' arms keep ``σ_min(J_ω N) ≥ 0.98`` and the catalogue's in ``arm-box``
#: above 0.6, so their inverse is exact; the UR3 of example-robot-data, its elbow stretched in a
#: box 0.4 m ahead, goes through 0 within a few ms, and at ``ε = 0.1`` its torque had already
#: reached 1.9 times its effort limit on the way (0.11 of it at 0.3).
SECONDARY_THRESHOLD = 0.3

#: ``λ_max``: the damping of a secondary task's inverse at ``σ_min = 0``. Equal to ``ε``, it makes
#: the weakest direction's gain ``σ_min / ε²`` below ``ε``: at most ``1 / ε``, falling to 0 with ``σ_min``.
SECONDARY_DAMPING = 0.3

#: Default null-space posture stiffness ``K_p`` in 1/s².
POSTURE_STIFFNESS = 25.0

#: Default null-space posture damping ``K_d`` in 1/s (``2 √K_p``: critical
#: damping of ``ÿ + K_d ẏ + K_p y = 0``).
POSTURE_DAMPING = 10.0


def check_conditioning(jacobian, tol=SINGULAR_TOLERANCE, relative=0.0):
    """Smallest singular value of ``J``, or raise if it is below ``tol`` or ``relative`` of the largest.

    Parameters
    ----------
    jacobian : (m, n) array_like
        Task Jacobian ``J`` with ``m ≤ n``.
    tol : float
        Lower bound on ``σ_min(J)``.
    relative : float
        Lower bound on ``σ_min(J) / σ_max(J)`` (0: none).

    Returns
    -------
    float
        ``σ_min(J)``.

    Raises
    ------
    numpy.linalg.LinAlgError
        If ``σ_min(J) < tol`` or ``σ_min(J) < relative σ_max(J)`` (a kinematic singularity).
    """
    values = np.linalg.svd(np.asarray(jacobian, dtype=float), compute_uv=False)
    sigma_min, sigma_max = float(values[-1]), float(values[0])
    if not sigma_min >= tol:
        raise np.linalg.LinAlgError(
            f"singular configuration: smallest singular value of J is {sigma_min:.3g} < {tol:.3g}"
        )
    if not sigma_min >= relative * sigma_max:
        raise np.linalg.LinAlgError(
            f"singular configuration: smallest singular value of J is {sigma_min:.3g}, "
            f"below {relative:.3g} of its largest ({sigma_max:.3g})"
        )
    return sigma_min


def _check_conditioning_fast(J, tol, relative):
    """:func:`check_conditioning` without a singular value decomposition away from singularities.

    For the ``m × m`` Gram matrix ``G = J Jᵀ`` with eigenvalues ``λ₁ ≤ … ≤ λ_m``,
    ``λ₁ = det G / (λ₂ ⋯ λ_m) ≥ det G / tr(G)^(m-1)``, ``σ_min(J)² = λ₁`` and
    ``σ_max(J)² = λ_m ≤ tr G``. ``det G`` comes from its Cholesky factor (a few
    microseconds); only when this lower bound is below ``max(tol², relative² tr G)`` is
    ``σ_min`` computed.
    """
    gram = J @ J.T
    factor, info = _potrf(gram, lower=1)
    if info == 0:
        m = gram.shape[0]
        trace = float(np.trace(gram))
        det = float(np.prod(np.diag(factor))) ** 2
        if det >= max(tol * tol, relative * relative * trace) * trace ** (m - 1):
            return
    check_conditioning(J, tol, relative)  # raises with σ_min, or passes when the bound was loose


def _cholesky(matrix):
    """Lower Cholesky factor ``L`` of a symmetric positive definite matrix (LAPACK ``potrf``)."""
    factor, info = _potrf(matrix, lower=1, clean=1)
    if info != 0:
        raise np.linalg.LinAlgError("the mass matrix is not positive definite")
    return factor


def dynamically_consistent_inverse(
    jacobian, mass_matrix, tol=SINGULAR_TOLERANCE, relative=RELATIVE_SINGULAR_TOLERANCE
):
    """``J̄ = M⁻¹ Jᵀ (J M⁻¹ Jᵀ)⁻¹``, the inertia-weighted right inverse of ``J``.

    Parameters
    ----------
    jacobian : (m, n) array_like
        Task Jacobian ``J``, ``m ≤ n``.
    mass_matrix : (n, n) array_like
        Symmetric positive definite mass matrix ``M``.
    tol : float
        Lower bound on ``σ_min(J)``, see :func:`check_conditioning`.
    relative : float
        Lower bound on ``σ_min(J) / σ_max(J)``.

    Returns
    -------
    (n, m) ndarray
        ``J̄``, with ``J J̄ = I``.

    Raises
    ------
    numpy.linalg.LinAlgError
        At a kinematic singularity, or if ``M`` is not positive definite.
    """
    J = np.asarray(jacobian, dtype=float)
    _check_conditioning_fast(J, tol, relative)
    # With M = L Lᵀ and L⁻¹ Jᵀ = Q R (thin QR), J M⁻¹ Jᵀ = Rᵀ R and
    # J̄ = L⁻ᵀ Q R⁻ᵀ. This never forms J M⁻¹ Jᵀ, whose condition number is
    # about cond(J)² cond(M), so J J̄ = I holds to a few ulps more.
    chol = _cholesky(np.asarray(mass_matrix, dtype=float))
    Q, R = _thin_qr(_trsm(1.0, chol, J.T, lower=1))  # L⁻¹ Jᵀ = Q R
    Y = _trsm(1.0, R, Q.T)  # R⁻¹ Qᵀ
    return _trsm(1.0, chol, Y.T, lower=1, trans_a=1)


def _thin_qr(X):
    """``(Q, R)`` of the thin QR factorization of a tall ``X`` (``R`` upper triangle only meaningful)."""
    qr, tau, _, info = _geqrf(X)
    Q = _orgqr(qr, tau)[0]
    k = X.shape[1]
    return Q, qr[:k, :k]


def secondary_inverse(A, threshold=SECONDARY_THRESHOLD, damping=SECONDARY_DAMPING):
    """The inverse of a secondary task's wide ``k × n`` matrix ``A = J₂ N``, damped near a conflict.

    ``A⁺ = Q R⁻ᵀ`` from ``Aᵀ = Q R`` while ``σ_min(A)² ≥ det(A Aᵀ) / tr(A Aᵀ)^(k-1) ≥ ε²``
    (``det(A Aᵀ) = ∏ r_ii²``, ``tr(A Aᵀ) = ‖A‖_F²``); else, from ``A = U Σ Vᵀ``,
    ``V diag(σ_i / (σ_i² + λ²)) Uᵀ`` with the variable damping
    ``λ² = λ_max² (1 - (σ_min / ε)²)`` for ``σ_min < ε`` and 0 above (Chiaverini,
    "Singularity-robust task-priority redundancy resolution for real-time kinematic
    control of robot manipulators", IEEE Trans. Robot. Automat. 13(3), 1997), ``ε`` =
    ``threshold`` and ``λ_max`` = ``damping``: continuous in ``A``, exact away from the
    conflict, and bounded at it (with ``λ_max = ε``, the gain ``σ_min / ε²`` of the weakest
    direction is at most ``1 / ε``).
    """
    k = A.shape[0]
    Q, R = _thin_qr(A.T)
    frobenius2 = float(np.sum(A * A))
    det = float(np.prod(np.diag(R))) ** 2
    if det >= threshold * threshold * frobenius2 ** (k - 1):
        return _trsm(1.0, R, Q.T).T
    U, s, Vt = np.linalg.svd(A, full_matrices=False)
    lam2 = damping * damping * max(0.0, 1.0 - (s[-1] / threshold) ** 2)
    return (Vt.T * (s / (s * s + lam2))) @ U.T


def null_space_projector(jacobian, generalized_inverse):
    """``N = I - J̄ J``, the projector onto the null space of ``J`` along ``range(J̄)``.

    ``J N = 0``, ``N J̄ = 0`` and ``N² = N`` whenever ``J J̄ = I``.

    Parameters
    ----------
    jacobian : (m, n) array_like
        Task Jacobian ``J``.
    generalized_inverse : (n, m) array_like
        A right inverse of ``J`` (``J̄`` or ``J⁺``).

    Returns
    -------
    (n, n) ndarray
    """
    J = np.asarray(jacobian, dtype=float)
    return np.eye(J.shape[1]) - np.asarray(generalized_inverse, dtype=float) @ J


def posture_acceleration(q, v, nominal_posture, stiffness=POSTURE_STIFFNESS, damping=POSTURE_DAMPING):
    """``v̇₀ = -K_p (q - q_nom) - K_d v``, the acceleration that holds a posture.

    Projected by ``N`` it moves the arm only in the null space of ``J``, where
    ``y = N (q - q_nom)`` obeys ``ÿ + K_d ẏ + K_p y = 0`` for a constant
    ``J`` and ``M`` (see :func:`redundant_joint_acceleration`).

    Parameters
    ----------
    q, v : (n,) array_like
        Joint positions and velocities.
    nominal_posture : (n,) array_like
        ``q_nom``.
    stiffness : float or (n,) array_like
        ``K_p`` in 1/s².
    damping : float or (n,) array_like
        ``K_d`` in 1/s.

    Returns
    -------
    (n,) ndarray
    """
    q = np.asarray(q, dtype=float)
    return -np.asarray(stiffness) * (q - np.asarray(nominal_posture, dtype=float)) - np.asarray(
        damping
    ) * np.asarray(v, dtype=float)


def redundant_joint_acceleration(
    jacobian, mass_matrix, task_rhs, posture=None, tol=SINGULAR_TOLERANCE, inverse=None
):
    """``v̇ = J̄ (u - J̇ v) + N v̇₀`` (eq.controlinput with a null-space term).

    Evaluated as ``v̇ = v̇₀ + J̄ (r - J v̇₀)``, ``r = u - J̇ v``, which equals
    ``J̄ r + (I - J̄ J) v̇₀`` and costs no ``n × n`` projector. Then
    ``J v̇ = r``: the task acceleration ``ξ̈ = J v̇ + J̇ v`` is ``u`` for any
    ``v̇₀``, so the error dynamics that eq.erroradmittance assigns are not
    disturbed by the posture term.

    Parameters
    ----------
    jacobian : (m, n) array_like
        Task Jacobian ``J``, ``m ≤ n``.
    mass_matrix : (n, n) array_like
        Mass matrix ``M``.
    task_rhs : (m,) array_like
        ``r = u - J̇ v``, the commanded task acceleration less the bias
        acceleration.
    posture : (n,) array_like, optional
        ``v̇₀``, e.g. from :func:`posture_acceleration`; ``None`` for none.
    tol : float
        Lower bound on ``σ_min(J)``.
    inverse : (n, m) array_like, optional
        ``J̄`` when already computed (:func:`dynamically_consistent_inverse`
        of ``J``, ``M`` and ``tol``).

    Returns
    -------
    (n,) ndarray
        ``v̇``.

    Raises
    ------
    numpy.linalg.LinAlgError
        At a kinematic singularity (``σ_min(J) < tol``, or below
        :data:`RELATIVE_SINGULAR_TOLERANCE` of ``σ_max(J)``).
    """
    J = np.asarray(jacobian, dtype=float)
    r = np.asarray(task_rhs, dtype=float)
    J_bar = dynamically_consistent_inverse(J, mass_matrix, tol) if inverse is None else inverse
    if posture is None:
        return J_bar @ r
    vdot0 = np.asarray(posture, dtype=float)
    return vdot0 + J_bar @ (r - J @ vdot0)


def _axis_sine_and_angle(rotation, reference):
    """``(sin θ · a, θ, sin θ)`` of ``R R₀ᵀ``, ``θ`` by atan2 of sine and cosine: accurate at any angle.

    In Python floats after the one product: a controller evaluates it at every sample.
    """
    relative = (np.asarray(rotation, dtype=float) @ np.asarray(reference, dtype=float).T).tolist()
    (r00, r01, r02), (r10, r11, r12), (r20, r21, r22) = relative
    x, y, z = 0.5 * (r21 - r12), 0.5 * (r02 - r20), 0.5 * (r10 - r01)
    sine = math.sqrt(x * x + y * y + z * z)
    return np.array([x, y, z]), math.atan2(sine, 0.5 * (r00 + r11 + r22 - 1.0)), sine


def rotation_angle(rotation, reference):
    """The angle ``θ`` in ``[0, π]`` of ``R R₀ᵀ``.

    Parameters
    ----------
    rotation, reference : (3, 3) array_like
        ``R`` and ``R₀``.
    """
    return _axis_sine_and_angle(rotation, reference)[1]


def rotation_angles(rotations, reference):
    """:func:`rotation_angle` of each of ``rotations`` (N, 3, 3) against ``reference``, as an (N,) array."""
    relative = np.asarray(rotations, dtype=float) @ np.asarray(reference, dtype=float).T
    skew = 0.5 * np.stack([relative[:, 2, 1] - relative[:, 1, 2], relative[:, 0, 2] - relative[:, 2, 0],
                           relative[:, 1, 0] - relative[:, 0, 1]], axis=1)
    trace = relative[:, 0, 0] + relative[:, 1, 1] + relative[:, 2, 2]
    return np.arctan2(np.sqrt(np.sum(skew * skew, axis=1)), 0.5 * (trace - 1.0))


def rotation_error(rotation, reference):
    """The rotation vector ``θ a`` of ``R R₀ᵀ`` (world frame), with ``θ`` in ``[0, π]``.

    Parameters
    ----------
    rotation, reference : (3, 3) array_like
        ``R`` and ``R₀``.
    """
    skew, angle, sine = _axis_sine_and_angle(rotation, reference)
    return skew if sine < 1e-12 else skew * (angle / sine)


def orientation_target(angular_jacobian, angular_bias, rotation_error_vector, stiffness, damping, v):
    """``ω̇* - J̇_ω v`` with ``ω̇* = -K e_R - D ω``: what ``J_ω v̇`` must be to hold an orientation.

    Parameters
    ----------
    angular_jacobian : (3, n) array_like
        ``J_ω``, the end-effector frame's angular-velocity Jacobian.
    angular_bias : (3,) array_like
        ``J̇_ω v``.
    rotation_error_vector : (3,) array_like
        ``e_R`` (:func:`rotation_error`).
    stiffness, damping : float
        ``K`` (1/s²) and ``D`` (1/s).
    v : (n,) array_like
        Joint velocities.
    """
    J = np.asarray(angular_jacobian, dtype=float)
    omega = J @ np.asarray(v, dtype=float)
    target = -stiffness * np.asarray(rotation_error_vector, dtype=float) - damping * omega
    return target - np.asarray(angular_bias, dtype=float)


def prioritized_joint_acceleration(
    jacobian,
    mass_matrix,
    task_rhs,
    secondary_jacobian,
    secondary_rhs,
    posture,
    tol=SINGULAR_TOLERANCE,
    inverse=None,
):
    """Joint accelerations for a task, a secondary task in its null space, and a posture in what is left.

    ``v̇ = v̇₁ + N z`` with ``v̇₁ = J̄ r`` (the task exactly, eq.controlinput),
    ``N = I - J̄ J``, and ``z = (J₂N)⁺ (r₂ - J₂ v̇₁) + (I - (J₂N)⁺ J₂N) v̇₀``:
    ``J₂ v̇ = r₂`` wherever the task leaves room (the classical task-priority
    resolution), and the posture ``v̇₀`` acts only in the null space of both.
    ``(J₂N)⁺`` is :func:`secondary_inverse`, damped near a conflict of the two tasks.
    ``J v̇ = r`` always, since ``J N = 0``.

    Parameters
    ----------
    jacobian : (m, n) array_like
        The task Jacobian ``J``.
    mass_matrix : (n, n) array_like
        ``M``, for the dynamically consistent ``J̄`` (:func:`dynamically_consistent_inverse`).
    task_rhs : (m,) array_like
        ``r = u - J̇ v``.
    secondary_jacobian : (k, n) array_like
        ``J₂`` (the orientation's ``J_ω``).
    secondary_rhs : (k,) array_like
        ``r₂`` (:func:`orientation_target`).
    posture : (n,) array_like
        ``v̇₀`` (:func:`posture_acceleration`).
    tol : float
        Singularity tolerance of ``J``.
    inverse : (n, m) array_like, optional
        ``J̄`` when already computed.

    Returns
    -------
    (n,) ndarray
    """
    J = np.asarray(jacobian, dtype=float)
    J_bar = dynamically_consistent_inverse(J, mass_matrix, tol) if inverse is None else inverse
    N = null_space_projector(J, J_bar)
    first = J_bar @ np.asarray(task_rhs, dtype=float)
    J2 = np.asarray(secondary_jacobian, dtype=float)
    J2N = J2 @ N
    pinv = secondary_inverse(J2N)
    posture = np.asarray(posture, dtype=float)
    z = pinv @ (np.asarray(secondary_rhs, dtype=float) - J2 @ first) + posture - pinv @ (J2N @ posture)
    return first + N @ z
