import numpy as np

from safeadmit_drake.arm import make_two_link_plant
from safeadmit_drake.task_space import TaskSpaceModel


def test_computed_torque_linearises_to_xi_ddot_equals_u():
    """eq.controlinput: with τ applied and f_ext acting, the tip accelerates at u."""
    plant = make_two_link_plant()
    model = TaskSpaceModel(plant)
    rng = np.random.default_rng(5)
    for _ in range(50):
        q = np.array([rng.uniform(-1, 1), rng.uniform(0.5, 2.5)])
        v = rng.uniform(-1, 1, 2)
        u, f = rng.normal(size=(2, 2))
        state = model.evaluate(np.r_[q, v])
        tau = TaskSpaceModel.computed_torque(state, u, f)
        # Plant: M q̈ + C q̇ = τ + Jᵀ f.
        qdd = np.linalg.solve(state.mass_matrix, tau + state.jacobian.T @ f - state.bias_force)
        np.testing.assert_allclose(state.jacobian @ qdd + state.bias_acceleration, u, atol=1e-10)


def test_task_velocity_is_the_jacobian_times_joint_velocity():
    plant = make_two_link_plant()
    model = TaskSpaceModel(plant)
    q, v, h = np.array([0.3, 1.2]), np.array([0.4, -0.7]), 1e-7
    now = model.evaluate(np.r_[q, v])
    later = model.evaluate(np.r_[q + h * v, v])
    np.testing.assert_allclose(now.velocity, (later.position - now.position) / h, atol=1e-6)
