import numpy as np
import pytest

from safeadmit_drake.laws.redundancy import (
    RELATIVE_SINGULAR_TOLERANCE,
    SECONDARY_DAMPING,
    SECONDARY_THRESHOLD,
    SINGULAR_TOLERANCE,
    check_conditioning,
    dynamically_consistent_inverse,
    null_space_projector,
    posture_acceleration,
    prioritized_joint_acceleration,
    redundant_joint_acceleration,
    rotation_angle,
    rotation_angles,
    rotation_error,
    secondary_inverse,
)


def _random_arm(rng, m, n):
    """A random Jacobian away from a singularity and a well-conditioned SPD mass matrix."""
    J = rng.normal(size=(m, n))
    while np.linalg.cond(J) > 1 / RELATIVE_SINGULAR_TOLERANCE:
        J = rng.normal(size=(m, n))
    A = rng.normal(size=(n, n))
    M = A @ A.T + n * np.eye(n)
    return J, M


@pytest.mark.parametrize(("m", "n"), [(2, 3), (2, 4), (3, 7), (6, 7)])
def test_task_acceleration_is_exact_whatever_the_posture_term(m, n):
    """J v̇ = u - J̇ v for any v̇₀: the null-space term does not disturb ξ̈ = u."""
    rng = np.random.default_rng(m * 10 + n)
    for _ in range(50):
        J, M = _random_arm(rng, m, n)
        u, Jdot_v = rng.normal(size=(2, m))
        vdot0 = 10.0 * rng.normal(size=n)
        vdot = redundant_joint_acceleration(J, M, u - Jdot_v, vdot0)
        np.testing.assert_allclose(J @ vdot, u - Jdot_v, rtol=0, atol=1e-12)
        # ... and the posture term does reach the joints.
        assert np.linalg.norm(vdot - redundant_joint_acceleration(J, M, u - Jdot_v)) > 1e-3


def test_equals_inverse_plus_projected_posture():
    """v̇₀ + J̄ (r - J v̇₀) is the stated J̄ r + N v̇₀."""
    rng = np.random.default_rng(1)
    J, M = _random_arm(rng, 3, 7)
    r, vdot0 = rng.normal(size=3), rng.normal(size=7)
    J_bar = dynamically_consistent_inverse(J, M)
    N = null_space_projector(J, J_bar)
    np.testing.assert_allclose(
        redundant_joint_acceleration(J, M, r, vdot0), J_bar @ r + N @ vdot0, atol=1e-12
    )


def test_projector_structure():
    rng = np.random.default_rng(2)
    for _ in range(20):
        J, M = _random_arm(rng, 3, 7)
        J_bar = dynamically_consistent_inverse(J, M)
        N = null_space_projector(J, J_bar)
        np.testing.assert_allclose(J @ J_bar, np.eye(3), atol=1e-12)
        np.testing.assert_allclose(J @ N, 0.0, atol=1e-12)
        np.testing.assert_allclose(N @ J_bar, 0.0, atol=1e-12)
        np.testing.assert_allclose(N @ N, N, atol=1e-12)
        assert np.linalg.matrix_rank(N, tol=1e-9) == 4
        # Dynamic consistency: M N is symmetric, so no torque Nᵀ τ₀ accelerates the task.
        np.testing.assert_allclose(M @ N, (M @ N).T, atol=1e-10)
        np.testing.assert_allclose(J @ np.linalg.solve(M, N.T), 0.0, atol=1e-12)
        # The plain pseudo-inverse projector is not dynamically consistent for M ≠ I.
        N_plain = null_space_projector(J, np.linalg.pinv(J))
        assert np.abs(J @ np.linalg.solve(M, N_plain.T)).max() > 1e-3


def test_inverse_is_the_least_kinetic_energy_solution():
    rng = np.random.default_rng(3)
    J, M = _random_arm(rng, 2, 4)
    r = rng.normal(size=2)
    J_bar = dynamically_consistent_inverse(J, M)
    best = J_bar @ r
    N = null_space_projector(J, J_bar)
    for _ in range(100):
        other = best + N @ rng.normal(size=4)
        assert other @ M @ other >= best @ M @ best - 1e-12
    # With M = I it is the Moore-Penrose pseudo-inverse.
    np.testing.assert_allclose(dynamically_consistent_inverse(J, np.eye(4)), np.linalg.pinv(J), atol=1e-12)


def test_posture_term_decays_the_null_space_error():
    """With constant J, M and u = 0, y = N (q - q_nom) obeys ÿ + K_d ẏ + K_p y = 0."""
    rng = np.random.default_rng(4)
    J, M = _random_arm(rng, 2, 4)
    q_nom = rng.normal(size=4)
    kp, kd = 25.0, 10.0
    N = null_space_projector(J, dynamically_consistent_inverse(J, M))
    q0 = q_nom + rng.normal(size=4)
    v0 = N @ rng.normal(size=4) + np.linalg.pinv(J) @ np.array([0.3, -0.2])

    def f(x):
        q, v = x[:4], x[4:]
        vdot0 = posture_acceleration(q, v, q_nom, kp, kd)
        return np.r_[v, redundant_joint_acceleration(J, M, np.zeros(2), vdot0)]

    x, h = np.r_[q0, v0], 1e-3
    for _ in range(2000):
        k1 = f(x)
        k2 = f(x + 0.5 * h * k1)
        k3 = f(x + 0.5 * h * k2)
        k4 = f(x + h * k3)
        x = x + h / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4)
    t = 2.0
    y0, ydot0 = N @ (q0 - q_nom), N @ v0
    # Critically damped (K_d = 2 √K_p, ω = 5): y = (y0 + (ẏ0 + ω y0) t) e^{-ω t}.
    y_exact = (y0 + (ydot0 + 5.0 * y0) * t) * np.exp(-5.0 * t)
    # RK4 at h = 1 ms: global error about (ωh)⁴ ωt |y0| / 120 ≈ 1e-10 (measured 3e-14).
    np.testing.assert_allclose(N @ (x[:4] - q_nom), y_exact, atol=1e-9)
    assert np.linalg.norm(N @ (x[:4] - q_nom)) < 2e-3 * np.linalg.norm(y0)
    # The task coordinate J q moves at the constant task velocity, untouched: linear invariants,
    # which RK4 keeps to rounding (measured 1e-14 after 2000 steps).
    np.testing.assert_allclose(J @ x[4:], J @ v0, atol=1e-12)
    np.testing.assert_allclose(J @ x[:4], J @ (q0 + t * v0), atol=1e-9)


def test_singular_jacobian_raises():
    rng = np.random.default_rng(5)
    _, M = _random_arm(rng, 2, 3)
    row = rng.normal(size=3)
    J = np.vstack([row, 2.0 * row])
    with pytest.raises(np.linalg.LinAlgError, match="singular configuration: smallest singular value of J"):
        redundant_joint_acceleration(J, M, np.ones(2), np.ones(3))


def test_tolerance_bounds_the_smallest_singular_value():
    U = np.linalg.qr(np.random.default_rng(6).normal(size=(3, 3)))[0]
    J = np.c_[np.diag([1.0, 0.5, 3e-4]), np.zeros((3, 2))]
    J = U @ J
    with pytest.raises(np.linalg.LinAlgError, match=r"0.0003 < 0.001"):
        check_conditioning(J)
    assert check_conditioning(J, tol=1e-4) == pytest.approx(3e-4)
    assert SINGULAR_TOLERANCE == 1e-3
    with pytest.raises(np.linalg.LinAlgError):
        dynamically_consistent_inverse(np.full((2, 3), np.nan), np.eye(3))


def _wide_with_singular_values(rng, values, n=6):
    """An ``m × n`` matrix with the given singular values, in random directions."""
    U = np.linalg.qr(rng.normal(size=(len(values), len(values))))[0]
    V = np.linalg.qr(rng.normal(size=(n, len(values))))[0]
    return U @ np.diag(values) @ V.T


@pytest.mark.parametrize("scale", [0.2, 1.0, 100.0])
@pytest.mark.parametrize("ratio, singular", [(0.0499, True), (0.01, True), (0.0501, False), (0.3, False)])
def test_a_redundant_arm_is_singular_by_its_own_size(scale, ratio, singular):
    # σ_min / σ_max against 0.05 whatever the arm's size (σ_max, about its reach, from 20 cm to 100 m),
    # each σ_min well above the absolute 1e-3; the Cholesky bound and the SVD decide alike.
    J = _wide_with_singular_values(np.random.default_rng(7), scale * np.array([1.0, 0.6, ratio]))
    M = np.diag(np.linspace(1.0, 3.0, 6))
    assert scale * ratio > SINGULAR_TOLERANCE
    if singular:
        message = r"singular configuration: .* below 0.05 of its largest"
        with pytest.raises(np.linalg.LinAlgError, match=message):
            dynamically_consistent_inverse(J, M)
        with pytest.raises(np.linalg.LinAlgError, match=message):
            check_conditioning(J, relative=0.05)
    else:
        np.testing.assert_allclose(J @ dynamically_consistent_inverse(J, M), np.eye(3), atol=1e-12 / ratio)
        assert check_conditioning(J, relative=0.05) == pytest.approx(scale * ratio, rel=1e-12)
    assert RELATIVE_SINGULAR_TOLERANCE == 0.05
    assert check_conditioning(J) == pytest.approx(scale * ratio, rel=1e-12)  # a square J's check: none


@pytest.mark.parametrize("seed", range(5))
def test_a_secondary_task_in_the_null_space_leaves_the_task_exact(seed):
    # Seven joints, a 3-D position task and a 3-D orientation task: both met, the task to 1e-12.
    rng = np.random.default_rng(seed)
    J, J2 = rng.normal(size=(3, 7)), rng.normal(size=(3, 7))
    A = rng.normal(size=(7, 7))
    M = A @ A.T + 7 * np.eye(7)
    r, r2, posture = rng.normal(size=3), rng.normal(size=3), rng.normal(size=7)
    vdot = prioritized_joint_acceleration(J, M, r, J2, r2, posture)
    np.testing.assert_allclose(J @ vdot, r, atol=1e-12)
    np.testing.assert_allclose(J2 @ vdot, r2, atol=1e-10)
    # The posture acts only where neither task reaches: adding to it changes neither.
    other = prioritized_joint_acceleration(J, M, r, J2, r2, posture + rng.normal(size=7))
    np.testing.assert_allclose(J @ other, r, atol=1e-12)
    np.testing.assert_allclose(J2 @ other, r2, atol=1e-10)


def _with_singular_values(rng, values, n=7):
    """A 3 × n matrix with the given singular values, in random directions."""
    U = np.linalg.qr(rng.normal(size=(3, 3)))[0]
    V = np.linalg.qr(rng.normal(size=(n, 3)))[0]
    return U @ np.diag(values) @ V.T


@pytest.mark.parametrize("smallest", [SECONDARY_THRESHOLD * 1.01, 0.5, 2.0])
def test_the_secondary_inverse_is_exact_away_from_a_conflict(smallest):
    A = _with_singular_values(np.random.default_rng(1), [3.0, 2.5, smallest])
    np.testing.assert_allclose(secondary_inverse(A), np.linalg.pinv(A), rtol=0, atol=1e-12 / smallest)


@pytest.mark.parametrize("smallest", [0.0, 1e-9, 0.01, 0.05, 0.099])
def test_the_secondary_inverse_is_damped_near_a_conflict(smallest):
    # λ² = λ_max² (1 - (σ/ε)²): each direction's gain σ/(σ² + λ²); with λ_max = ε, σ/ε² ≤ 1/ε.
    rng = np.random.default_rng(2)
    values = np.array([3.0, 2.5, smallest])
    A = _with_singular_values(rng, values)
    lam2 = SECONDARY_DAMPING**2 * (1.0 - (smallest / SECONDARY_THRESHOLD) ** 2)
    gains = np.linalg.svd(secondary_inverse(A), compute_uv=False)
    np.testing.assert_allclose(np.sort(gains), np.sort(values / (values**2 + lam2)), rtol=1e-9, atol=1e-12)
    assert SECONDARY_DAMPING == SECONDARY_THRESHOLD
    assert gains.max() <= max(1 / 2.5, 1 / SECONDARY_THRESHOLD)


def test_the_secondary_inverse_is_continuous_at_its_threshold():
    below, above = (
        secondary_inverse(_with_singular_values(np.random.default_rng(3), [3.0, 2.5, smallest]))
        for smallest in (SECONDARY_THRESHOLD * (1 - 1e-9), SECONDARY_THRESHOLD * (1 + 1e-9))
    )
    assert np.max(np.abs(below - above)) < 1e-6


def test_a_conflict_of_the_tasks_leaves_the_task_exact_and_the_joints_bounded():
    # The orientation's J₂ in the span of J on one row: J₂ N loses rank, yet J v̇ = r and v̇ stays finite.
    rng = np.random.default_rng(4)
    J, J2 = rng.normal(size=(3, 7)), rng.normal(size=(3, 7))
    J2[0] = J[0] - 2.0 * J[2]
    A = rng.normal(size=(7, 7))
    M = A @ A.T + 7 * np.eye(7)
    r, r2, posture = rng.normal(size=3), rng.normal(size=3), rng.normal(size=7)
    vdot = prioritized_joint_acceleration(J, M, r, J2, r2, posture)
    np.testing.assert_allclose(J @ vdot, r, atol=1e-12)
    near = J2.copy()
    near[0] += 1e-9 * rng.normal(size=7)  # a hair from the conflict: the same joint accelerations
    np.testing.assert_allclose(prioritized_joint_acceleration(J, M, r, near, r2, posture), vdot, atol=1e-6)


def test_the_rotation_error_is_the_rotation_vector():
    axis = np.array([1.0, 2.0, -2.0]) / 3.0
    for angle in (1e-9, 0.3, 3.0):
        K = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
        R = np.eye(3) + np.sin(angle) * K + (1 - np.cos(angle)) * K @ K  # Rodrigues
        np.testing.assert_allclose(rotation_error(R, np.eye(3)), angle * axis, atol=1e-12)


def _rotation(axis, angle):
    """Rodrigues' rotation by ``angle`` about the unit ``axis``."""
    K = np.array([[0.0, -axis[2], axis[1]], [axis[2], 0.0, -axis[0]], [-axis[1], axis[0], 0.0]])
    return np.eye(3) + np.sin(angle) * K + (1.0 - np.cos(angle)) * K @ K


def test_the_angles_of_many_rotations_are_each_ones_angle():
    rng = np.random.default_rng(11)
    reference = _rotation(np.array([0.0, 0.6, 0.8]), 0.7)
    angles = np.r_[0.0, 1e-9, 0.3, 1.5, np.pi - 1e-6, np.pi, rng.uniform(0.0, np.pi, 20)]
    axes = rng.normal(size=(angles.size, 3))
    axes /= np.linalg.norm(axes, axis=1, keepdims=True)
    rotations = np.array([_rotation(a, t) @ reference for a, t in zip(axes, angles, strict=True)])
    got = rotation_angles(rotations, reference)
    np.testing.assert_array_equal(got, [rotation_angle(R, reference) for R in rotations])
    np.testing.assert_allclose(got, angles, rtol=0.0, atol=1e-7)  # atan2 of sine and cosine near π
