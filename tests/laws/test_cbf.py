import numpy as np
import pytest

from safeadmit_drake.laws.admittance import admittance_reference_acceleration
from safeadmit_drake.laws.box_bound import BoxBound
from safeadmit_drake.laws.cbf import (
    HocbfParameters,
    barrier_values,
    hocbf_filter,
    hocbf_interval,
    hocbf_qp,
    nominal_acceleration,
)

PARAMS = HocbfParameters(alpha1=10.0, alpha2=10.0, margin=0.01)


def _random_case(rng, m):
    """A state in or near the box, with a nominal acceleration that often hits a wall."""
    k = rng.uniform(0.2, 0.4, m)
    k_dot = rng.uniform(-0.2, 0.2, m)
    k_ddot = rng.uniform(-1.0, 1.0, m)
    xi = rng.uniform(-1.0, 1.0, m) * (k - PARAMS.margin)
    xi_dot = rng.uniform(-1.0, 1.0, m)
    a_nom = rng.normal(0.0, 20.0, m)
    return a_nom, xi, xi_dot, k, k_dot, k_ddot


@pytest.mark.parametrize("m", [1, 2, 3])
@pytest.mark.parametrize("seed", range(3))
def test_closed_form_matches_drake_qp(m, seed):
    rng = np.random.default_rng(100 * m + seed)
    active_seen = inactive_seen = 0
    for _ in range(15):
        case = _random_case(rng, m)
        closed = hocbf_filter(*case, PARAMS)
        qp = hocbf_qp(*case, PARAMS)
        assert closed.feasible and qp.feasible
        # OSQP at eps 1e-12 is within about 1e-10 of the exact clip (hocbf_qp; measured 4.3e-11): 1e-8
        # with a margin of 100. The active flags (residual ≥ -1e-9 (1 + |a|)) then agree unless an
        # inactive wall lies within 1e-9 of its limit, which these continuous random cases do not produce.
        np.testing.assert_allclose(qp.acceleration, closed.acceleration, rtol=0, atol=1e-8)
        np.testing.assert_array_equal(qp.active, closed.active)
        assert not closed.violation.any() and not qp.violation.any()
        active_seen += closed.active.sum()
        inactive_seen += (~closed.active).sum()
    assert active_seen > 0 and inactive_seen > 0


@pytest.mark.parametrize("seed", range(2))
def test_clarabel_solves_the_same_qp(seed):
    rng = np.random.default_rng(seed)
    for _ in range(10):
        case = _random_case(rng, 3)
        closed = hocbf_filter(*case, PARAMS)
        qp = hocbf_qp(*case, PARAMS, solver="clarabel")
        # Clarabel is good to about 1e-7 (hocbf_qp; measured 6e-11): 1e-6 with a margin of 10.
        np.testing.assert_allclose(qp.acceleration, closed.acceleration, rtol=0, atol=1e-6)


@pytest.mark.parametrize("seed", range(4))
def test_solution_meets_hocbf_condition_by_finite_differences(seed):
    # ψ₂ = ψ̇₁ + α₂ψ₁ from a central difference of ψ₁ along ξ(t+τ) = ξ + ξ̇τ + ½aτ²
    # and the true bound k(t+τ): ≥ 0 for every constraint, = 0 for the active ones.
    rng = np.random.default_rng(seed)
    bound = BoxBound.from_lists([0.3, 0.25, 0.35], [0.05, 0.04, 0.0], [3.0, -2.0, 0.0], [0.3, 1.0, 0.0])
    for _ in range(10):
        t = rng.uniform(0.0, 5.0)
        k, k_dot, k_ddot = bound.evaluate(t)
        xi = rng.uniform(-0.9, 0.9, 3) * (k - PARAMS.margin)
        xi_dot = rng.uniform(-1.0, 1.0, 3)
        a_nom = rng.normal(0.0, 20.0, 3)
        a = hocbf_filter(a_nom, xi, xi_dot, k, k_dot, k_ddot, PARAMS)
        tau = 1e-4

        def psi1(step, a=a.acceleration, xi=xi, xi_dot=xi_dot, t=t):
            k_s, k_dot_s, _ = bound.evaluate(t + step)
            return barrier_values(
                xi + xi_dot * step + 0.5 * a * step**2, xi_dot + a * step, k_s, k_dot_s, PARAMS
            )[1]

        # ξ is quadratic along the step, so only k(t) truncates: τ²/6 |ψ₁'''| ≈ 3e-8; rounding ≈ 1e-11.
        psi2 = (psi1(tau) - psi1(-tau)) / (2 * tau) + PARAMS.alpha2 * psi1(0.0)
        assert np.all(psi2 >= -1e-5)
        np.testing.assert_allclose(psi2[a.active], 0.0, atol=1e-5)


def test_far_from_the_walls_the_nominal_passes_unchanged():
    k = np.array([0.3, 0.35])
    a_nom = np.array([3.0, -2.5])
    result = hocbf_filter(a_nom, [0.02, -0.05], [0.1, -0.05], k, [0.0075, 0.0], [0.0, 0.0], PARAMS)
    np.testing.assert_array_equal(result.acceleration, a_nom)
    assert not result.active.any() and result.feasible


@pytest.mark.parametrize("side", [1.0, -1.0])
def test_at_the_wall_moving_outward_it_brakes(side):
    k, k_dot, k_ddot = np.array([0.3]), np.array([0.0]), np.array([0.0])
    xi = side * (k - PARAMS.margin - 1e-3)
    xi_dot = np.array([side * 0.2])
    result = hocbf_filter([0.0], xi, xi_dot, k, k_dot, k_ddot, PARAMS)
    assert side * result.acceleration[0] < -1.0
    row = 0 if side > 0 else 1
    assert result.active[row, 0] and not result.active[1 - row, 0]
    # exactly the wall's limit: b̈ + (α₁ + α₂)ḃ + α₁α₂b = 0
    b = k - PARAMS.margin - side * xi
    b_dot = -side * xi_dot
    b_ddot = -side * result.acceleration
    np.testing.assert_allclose(b_ddot + 20.0 * b_dot + 100.0 * b, 0.0, atol=1e-12)


def test_interval_width_is_the_half_widths_own_condition():
    rng = np.random.default_rng(5)
    k, k_dot, k_ddot = np.array([0.3, 0.2]), np.array([0.1, -0.05]), np.array([-0.4, 0.7])
    expected = 2 * (k_ddot + 20.0 * k_dot + 100.0 * (k - PARAMS.margin))
    for _ in range(5):
        lo, hi = hocbf_interval(rng.normal(size=2), rng.normal(size=2), k, k_dot, k_ddot, PARAMS)
        np.testing.assert_allclose(hi - lo, expected, rtol=1e-12)


def _rk4_trajectories(bound, a_nom, xi0, xi_dot0, duration, dt):
    """RK4 of ``ξ̈ = hocbf_filter(a_nom, ...)`` for a batch of initial states ``(N, m)``."""
    steps = int(round(duration / dt))
    k, k_dot, k_ddot = bound.evaluate(np.arange(2 * steps + 1) * (dt / 2))  # at the half steps

    def rate(j, xi, xi_dot):
        return xi_dot, hocbf_filter(a_nom, xi, xi_dot, k[j], k_dot[j], k_ddot[j], PARAMS).acceleration

    xi, xi_dot = xi0.copy(), xi_dot0.copy()
    history = np.empty((steps + 1, 2) + xi.shape)
    history[0] = xi, xi_dot
    for n in range(steps):
        k1x, k1v = rate(2 * n, xi, xi_dot)
        k2x, k2v = rate(2 * n + 1, xi + dt / 2 * k1x, xi_dot + dt / 2 * k1v)
        k3x, k3v = rate(2 * n + 1, xi + dt / 2 * k2x, xi_dot + dt / 2 * k2v)
        k4x, k4v = rate(2 * n + 2, xi + dt * k3x, xi_dot + dt * k3v)
        xi = xi + dt / 6 * (k1x + 2 * k2x + 2 * k3x + k4x)
        xi_dot = xi_dot + dt / 6 * (k1v + 2 * k2v + 2 * k3v + k4v)
        history[n + 1] = xi, xi_dot
    return np.arange(steps + 1) * dt, history[:, 0], history[:, 1]


def test_forward_invariance_under_a_strong_outward_nominal():
    # Four point masses at once (batch rows), pushed at 20 m/s² against a box that
    # breathes in and out (k̈ ≠ 0), starting inside with outward velocity.
    bound = BoxBound.from_lists([0.3, 0.25], [0.05, 0.04], [3.0, -2.0], [0.0, 1.0])
    a_nom = np.array([[20.0, 0.0], [0.0, -20.0], [20.0, 20.0], [-20.0, 20.0]])
    xi0 = np.array([[0.0, 0.0], [0.1, -0.1], [0.05, 0.0], [0.0, -0.05]])
    xi_dot0 = np.array([[0.5, 0.0], [0.0, -0.8], [0.3, 0.6], [-1.0, 0.2]])
    t, xi, xi_dot = _rk4_trajectories(bound, a_nom, xi0, xi_dot0, duration=1.5, dt=1e-4)
    k, k_dot, _ = bound.evaluate(t)
    b, psi1 = barrier_values(xi, xi_dot, k[:, None, :], k_dot[:, None, :], PARAMS)
    assert np.all(psi1[0] >= 0) and np.all(b[0] >= 0)
    assert b.min() >= -1e-6  # h = -b ≤ 1e-6
    assert psi1.min() >= -1e-6
    # every pushed wall was reached, so the filter, not the slack, kept the set
    pushed = np.stack([a_nom > 0, a_nom < 0], axis=-2)
    assert np.all(b.min(axis=0)[pushed] < 1e-3)
    # and without the filter the same pushes leave the box
    unfiltered = xi0[None] + xi_dot0[None] * t[:, None, None] + 0.5 * a_nom[None] * t[:, None, None] ** 2
    assert np.all(
        barrier_values(unfiltered, xi_dot0, k[:, None, :], k_dot[:, None, :], PARAMS)[0].min(axis=0)[pushed]
        < -0.1
    )


@pytest.mark.parametrize(
    "k, k_dot, margin",
    [
        ([0.3, 0.3], [-5.0, 0.0], 0.0),  # the first axis shrinks faster than the gains allow
        ([0.3, 0.3], [0.0, 0.0], 0.35),  # the margin swallows both half-widths
    ],
)
def test_infeasible_conditions_return_the_flag_and_the_least_violating_acceleration(k, k_dot, margin):
    params = HocbfParameters(margin=margin)
    k, k_dot, k_ddot = np.array(k), np.array(k_dot), np.zeros(2)
    case = (np.array([5.0, -3.0]), np.array([0.1, 0.0]), np.array([0.2, -0.1]), k, k_dot, k_ddot)
    closed = hocbf_filter(*case, params)
    qp = hocbf_qp(*case, params)
    lo, hi = hocbf_interval(*case[1:], params)
    conflict = lo > hi
    assert conflict.any()
    for result in (closed, qp):
        assert result.feasible is False
        assert np.all(np.isfinite(result.acceleration))
        np.testing.assert_allclose(result.acceleration[conflict], 0.5 * (lo + hi)[conflict], atol=1e-8)
        # both walls of a conflicting axis are violated by the same, least amount
        least = np.broadcast_to(0.5 * (lo - hi)[conflict], (2, conflict.sum()))
        np.testing.assert_allclose(result.violation[:, conflict], least, rtol=1e-8)
        assert result.active[:, conflict].all()
    np.testing.assert_allclose(qp.acceleration, closed.acceleration, atol=1e-8)


def test_infeasible_axis_leaves_the_other_axes_clipped():
    params = HocbfParameters()
    case = (
        np.array([30.0, -3.0]),
        np.array([0.0, 0.2]),
        np.array([0.0, 0.5]),
        np.array([0.3, 0.25]),
        np.array([-5.0, 0.0]),
        np.zeros(2),
    )
    closed = hocbf_filter(*case, params)
    lo, hi = hocbf_interval(*case[1:], params)
    assert lo[0] > hi[0] and lo[1] <= hi[1]
    assert closed.acceleration[1] == np.clip(-3.0, lo[1], hi[1])
    assert not closed.violation[:, 1].any()
    np.testing.assert_allclose(hocbf_qp(*case, params).acceleration, closed.acceleration, atol=1e-8)


def test_outside_the_box_the_filter_pulls_back():
    # An infeasible start (outside the tightened box) keeps the conditions feasible
    # and commands a return.
    result = hocbf_filter([5.0], [0.32], [0.0], [0.3], [0.0], [0.0], PARAMS)
    assert result.feasible and result.acceleration[0] < 0 and result.active[0, 0]


def test_nominal_acceleration_is_the_admittance_reference():
    rng = np.random.default_rng(2)
    xi_r, xi_r_dot, xi_d, f = rng.normal(size=(4, 3))
    mass, damping, stiffness = np.array([1.0, 2.0, 0.5]), np.array([15.0, 10.0, 8.0]), np.array([10.0, 5, 3])
    np.testing.assert_allclose(
        nominal_acceleration(xi_r, xi_r_dot, xi_d, 0.0, 0.0, f, mass, damping, stiffness),
        admittance_reference_acceleration(xi_r - xi_d, xi_r_dot, f, mass, damping, stiffness),
        rtol=1e-12,
    )


@pytest.mark.parametrize(
    "kwargs", [{"alpha1": 0.0}, {"alpha2": -1.0}, {"margin": -0.01}, {"alpha1": float("nan")}]
)
def test_parameters_reject_invalid_values(kwargs):
    with pytest.raises(ValueError):
        HocbfParameters(**kwargs)


@pytest.mark.parametrize("method", ["closed_form", "qp"])
def test_parameters_method_dispatches(method):
    case = _random_case(np.random.default_rng(9), 2)
    np.testing.assert_allclose(
        PARAMS.filter(*case, method=method).acceleration, hocbf_filter(*case, PARAMS).acceleration, atol=1e-8
    )
    with pytest.raises(ValueError):
        PARAMS.filter(*case, method="newton")
