"""The compiled task-space terms of a redundant arm against the laws of safeadmit_drake.laws.redundancy."""

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from safeadmit_drake.laws.compiled_redundancy import (
    NOT_POSITIVE_DEFINITE,
    OK,
    SECONDARY_RANK,
    SINGULAR_BOUND,
    redundant_arm_terms,
)
from safeadmit_drake.laws.redundancy import (
    RELATIVE_SINGULAR_TOLERANCE,
    SECONDARY_THRESHOLD,
    SINGULAR_TOLERANCE,
    dynamically_consistent_inverse,
    orientation_target,
    posture_acceleration,
    prioritized_joint_acceleration,
    redundant_joint_acceleration,
    rotation_error,
)

EPS = np.finfo(float).eps
AXES = np.array([0, 1, 2])
STIFFNESS, DAMPING = 25.0, 10.0


def _random_state(seed, n=7):
    """Plant terms of a random arm state: J of full rank, M well conditioned, R far from R₀."""
    rng = np.random.default_rng(seed)
    A = rng.normal(size=(n, n))
    return {
        "q": rng.normal(size=n),
        "v": rng.normal(size=n),
        "rotation": Rotation.random(random_state=seed).as_matrix(),
        "translation": rng.normal(size=3),
        "spatial_jacobian": rng.normal(size=(6, n)),
        "spatial_bias": rng.normal(size=6),
        "mass_matrix": A @ A.T + n * np.eye(n),
        "bias_term": rng.normal(size=n),
        "gravity": rng.normal(size=n),
        "nominal_posture": rng.normal(size=n),
        "reference_rotation": Rotation.random(random_state=seed + 1000).as_matrix(),
    }


def _terms(state, hold_orientation, tol=SINGULAR_TOLERANCE):
    n = state["v"].size
    return redundant_arm_terms(
        state["q"],
        state["v"],
        AXES,
        np.block([[state["rotation"], state["translation"][:, None]], [np.zeros((1, 3)), np.ones((1, 1))]]),
        state["spatial_jacobian"],
        state["spatial_bias"],
        state["mass_matrix"],
        state["bias_term"],
        state["gravity"],
        state["nominal_posture"],
        np.full(n, STIFFNESS),
        np.full(n, DAMPING),
        state["reference_rotation"],
        hold_orientation,
        STIFFNESS,
        DAMPING,
        tol,
        RELATIVE_SINGULAR_TOLERANCE,
        SECONDARY_THRESHOLD,
    )


def _tolerance(J, M, scale):
    """Both sides are backward stable; their difference is bounded by ``eps`` times the problem's condition.

    ``J̄`` involves ``(J M⁻¹ Jᵀ)⁻¹``, whose condition is at most ``cond(J)² cond(M)``; a thousand
    ulps of that, relative to the size of the result, covers the two operation orders.
    """
    return 1e3 * EPS * np.linalg.cond(J) ** 2 * np.linalg.cond(M) * scale


@pytest.mark.parametrize("seed", range(8))
@pytest.mark.parametrize("hold_orientation", [True, False])
def test_the_terms_and_the_torque_are_the_laws(seed, hold_orientation):
    """ξ, J, J̄, v̇₀, r_ω and τ(u, f) = T_u u + τ₀ - Jᵀ f equal the laws' own, to rounding."""
    state = _random_state(seed)
    status, p, xi_dot, J, Jdot_v, h, posture, J_w, r_w, J_bar, T_u, tau0 = _terms(state, hold_orientation)
    assert status == OK
    Js, M, v = state["spatial_jacobian"], state["mass_matrix"], state["v"]
    np.testing.assert_array_equal(J, Js[3:])
    np.testing.assert_array_equal(p, state["translation"])
    np.testing.assert_array_equal(Jdot_v, state["spatial_bias"][3:])
    np.testing.assert_allclose(xi_dot, Js[3:] @ v, rtol=1e-14, atol=1e-14)
    np.testing.assert_allclose(h, state["bias_term"] - state["gravity"], rtol=0, atol=0)
    vdot0 = posture_acceleration(state["q"], v, state["nominal_posture"], STIFFNESS, DAMPING)
    np.testing.assert_allclose(posture, vdot0, rtol=1e-15, atol=1e-13)
    J_bar_law = dynamically_consistent_inverse(J, M)
    np.testing.assert_allclose(J_bar, J_bar_law, rtol=0, atol=_tolerance(J, M, np.abs(J_bar_law).max()))

    rng = np.random.default_rng(seed + 50)
    u, f = rng.normal(size=3), rng.normal(size=3)
    if hold_orientation:
        error = rotation_error(state["rotation"], state["reference_rotation"])
        r_w_law = orientation_target(Js[:3], state["spatial_bias"][:3], error, STIFFNESS, DAMPING, v)
        np.testing.assert_allclose(r_w, r_w_law, rtol=1e-13, atol=1e-12)
        vdot = prioritized_joint_acceleration(J, M, u - Jdot_v, J_w, r_w_law, vdot0)
    else:
        np.testing.assert_array_equal(r_w, 0.0)
        vdot = redundant_joint_acceleration(J, M, u - Jdot_v, vdot0)
    tau_law = M @ vdot + h - J.T @ f
    tau = T_u @ u + tau0 - J.T @ f
    # The prioritized form also goes through (J_ω N)⁺, whose condition multiplies the bound.
    scale = np.abs(tau_law).max() * (
        np.linalg.cond(J_w @ (np.eye(7) - J_bar_law @ J)) if hold_orientation else 1
    )
    np.testing.assert_allclose(tau, tau_law, rtol=0, atol=_tolerance(J, M, scale))


def test_the_torque_gives_the_commanded_task_acceleration():
    """J M⁻¹ (τ - h + Jᵀ f) + J̇ v = u: the computed torque linearises the task to ξ̈ = u (eq.controlinput)."""
    state = _random_state(3)
    _, _, _, J, Jdot_v, h, *_, T_u, tau0 = _terms(state, True)
    M = state["mass_matrix"]
    for u in np.eye(3):
        f = np.array([0.5, -1.0, 2.0])
        tau = T_u @ u + tau0 - J.T @ f
        xi_ddot = J @ np.linalg.solve(M, tau - h + J.T @ f) + Jdot_v
        np.testing.assert_allclose(xi_ddot, u, atol=_tolerance(J, M, 1.0))


def test_a_singular_jacobian_is_left_to_the_laws():
    """Two equal task rows: the conditioning bound fails, and the laws raise with σ_min."""
    state = _random_state(4)
    state["spatial_jacobian"][4] = state["spatial_jacobian"][3]
    assert _terms(state, True)[0] == SINGULAR_BOUND
    with pytest.raises(np.linalg.LinAlgError, match="smallest singular value of J is"):
        dynamically_consistent_inverse(state["spatial_jacobian"][3:], state["mass_matrix"])


def test_a_mass_matrix_that_is_not_positive_definite_is_left_to_the_laws():
    state = _random_state(5)
    state["mass_matrix"][0, 0] = -1.0
    assert _terms(state, True)[0] == NOT_POSITIVE_DEFINITE
    with pytest.raises(np.linalg.LinAlgError, match="not positive definite"):
        dynamically_consistent_inverse(state["spatial_jacobian"][3:], state["mass_matrix"])


def test_an_orientation_task_in_conflict_with_the_position_is_left_to_the_pseudo_inverse():
    """One row of J_ω in the span of J: J_ω N has rank 2, and the laws' pinv decides the rank."""
    state = _random_state(6)
    Js = state["spatial_jacobian"]
    Js[0] = Js[3] - 2.0 * Js[5]
    assert _terms(state, True)[0] == SECONDARY_RANK
    assert _terms(state, False)[0] == OK


@pytest.mark.parametrize("ratio, status", [(0.03, SINGULAR_BOUND), (0.2, OK)])
def test_a_jacobian_ill_conditioned_for_the_arms_size_is_left_to_the_laws(ratio, status):
    """σ_min(J) = 0.03 m/rad of a 1 m arm, 30 times the absolute bound, below 0.05 σ_max: the laws raise."""
    state = _random_state(7)
    rng = np.random.default_rng(8)
    U = np.linalg.qr(rng.normal(size=(3, 3)))[0]
    V = np.linalg.qr(rng.normal(size=(7, 3)))[0]
    J = U @ np.diag([1.0, 0.7, ratio]) @ V.T
    state["spatial_jacobian"][3:] = J
    assert _terms(state, True)[0] == status
    if status == SINGULAR_BOUND:
        with pytest.raises(np.linalg.LinAlgError, match="0.03, below 0.05 of its largest"):
            dynamically_consistent_inverse(J, state["mass_matrix"])


def test_the_orientation_is_left_to_the_damped_inverse_exactly_below_its_threshold():
    """A row of J_ω moved toward the span of J: status SECONDARY_RANK where σ_min(J_ω N) < ε, else OK.

    ε = 0.3 lies above the Cholesky bound of many an exact inverse: there σ_min is computed.
    """
    state = _random_state(9)
    Js = state["spatial_jacobian"]
    conflict, away = Js[3] - 2.0 * Js[5], np.random.default_rng(10).normal(size=7)
    M = state["mass_matrix"]
    N = np.eye(7) - dynamically_consistent_inverse(Js[3:], M) @ Js[3:]
    seen = set()
    for t in np.linspace(0.0, 1.5, 76):
        Js[0] = conflict + t * away
        A = Js[:3] @ N
        smallest = np.linalg.svd(A, compute_uv=False)[-1]
        bound = np.sqrt(np.linalg.det(A @ A.T)) / np.sum(A * A)
        if abs(smallest - SECONDARY_THRESHOLD) < 1e-9:
            continue
        expected = SECONDARY_RANK if smallest < SECONDARY_THRESHOLD else OK
        assert _terms(state, True)[0] == expected
        seen.add((expected, bound >= SECONDARY_THRESHOLD))
    assert seen >= {(SECONDARY_RANK, False), (OK, False), (OK, True)}
