import numpy as np
import pytest

from safeadmit_drake.arm import make_two_link_plant, model_path, two_link_inverse_kinematics, two_link_state
from safeadmit_drake.task_space import TaskSpaceModel

M1, M2, L1, L2 = 1.5, 1.0, 0.3, 0.3


def closed_form(q, v):
    """The simulation section's two-link model (Craig 1987), as M(q) and C(q, q̇)q̇."""
    c2, s2 = np.cos(q[1]), np.sin(q[1])
    a = M2 * L2**2
    b = M2 * L1 * L2
    M = np.array([[a + 2 * b * c2 + (M1 + M2) * L1**2, a + b * c2], [a + b * c2, a]])
    Cv = np.array([-b * s2 * (v[1] ** 2 + 2 * v[0] * v[1]), b * s2 * v[0] ** 2])
    return M, Cv


def test_plant_matches_the_papers_closed_form_dynamics():
    plant = make_two_link_plant()
    context = plant.CreateDefaultContext()
    rng = np.random.default_rng(4)
    for _ in range(200):
        q, v = rng.uniform(-np.pi, np.pi, 2), rng.uniform(-3, 3, 2)
        plant.SetPositions(context, q)
        plant.SetVelocities(context, v)
        M, Cv = closed_form(q, v)
        np.testing.assert_allclose(plant.CalcMassMatrix(context), M, atol=1e-14)
        np.testing.assert_allclose(plant.CalcBiasTerm(context), Cv, atol=1e-14)
        np.testing.assert_allclose(plant.CalcGravityGeneralizedForces(context), 0, atol=0)


@pytest.mark.parametrize("elbow", ["up", "down"])
def test_inverse_kinematics_reaches_the_point(elbow):
    model = TaskSpaceModel(make_two_link_plant())
    for xi in ([0.1, 0.2], [0.35, 0.35], [-0.2, 0.1]):
        q = two_link_inverse_kinematics(xi, elbow)
        assert (q[1] > 0) == (elbow == "up")
        np.testing.assert_allclose(model.evaluate(np.r_[q, 0, 0]).position, xi, atol=1e-14)


def test_out_of_reach_and_missing_model_are_reported():
    with pytest.raises(ValueError, match="out of the arm's reach"):
        two_link_inverse_kinematics([0.7, 0.0])
    with pytest.raises(FileNotFoundError, match="nope.urdf"):
        model_path("nope.urdf")


def test_two_link_state_moves_the_tip_at_the_given_velocity():
    x = two_link_state([0.12, 0.21], [0.3, -0.1])
    state = TaskSpaceModel(make_two_link_plant()).evaluate(x)
    np.testing.assert_allclose(state.position, [0.12, 0.21], atol=1e-14)
    np.testing.assert_allclose(state.velocity, [0.3, -0.1], atol=1e-14)
