import numpy as np
import pytest
from pydrake.multibody.plant import MultibodyPlant
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import ConstantVectorSource, Demultiplexer, LogVectorOutput

from safeadmit_drake.arms import UrdfArm, UrdfArmModel
from safeadmit_drake.arms.urdf_arm import TASK_FRAME
from safeadmit_drake.systems.end_effector_force import EndEffectorForce
from safeadmit_drake.systems.momentum_observer import MomentumObserver

T = 1e-3
TWO_LINK = UrdfArmModel(UrdfArm(initial_guess=[0.0, 1.0]), 2)
"""The two-link arm of the simulation study: as many joints as task axes."""
SPATIAL = UrdfArmModel(
    UrdfArm(
        model="package://safeadmit_drake/spatial_3dof_arm.urdf",
        end_effector_frame="tool",
        task_axes=["x", "z"],
        gravity=[0.0, 0.0, -9.81],
        initial_guess=[0.0, 0.5, 1.0],
    ),
    2,
)
"""A spatial arm with gravity: three joints for two task axes (redundant)."""


def _observed_arm(arm, xi, torque, force, gain, duration):
    """The arm from rest at ξ under a constant joint torque and task force, observed; the logs."""
    builder = DiagramBuilder()
    plant = builder.AddSystem(MultibodyPlant(0.0))
    arm.add_to(plant)
    plant.Finalize()
    n = plant.num_velocities()
    q0 = arm.initial_positions(xi)
    plant.SetDefaultPositions(q0)
    motor = builder.AddSystem(ConstantVectorSource(torque))
    push = builder.AddSystem(ConstantVectorSource(force))
    applied = builder.AddSystem(EndEffectorForce(plant, TASK_FRAME, arm.axes))
    joints = builder.AddSystem(Demultiplexer([n, n]))
    observer = builder.AddSystem(MomentumObserver(arm.task_model(q0), gain, T))
    builder.Connect(motor.get_output_port(), plant.get_actuation_input_port())
    builder.Connect(push.get_output_port(), applied.GetInputPort("force"))
    builder.Connect(applied.GetOutputPort("spatial_force"), plant.get_applied_spatial_force_input_port())
    builder.Connect(plant.get_state_output_port(), joints.get_input_port())
    builder.Connect(joints.get_output_port(0), observer.GetInputPort("measured_positions"))
    builder.Connect(joints.get_output_port(1), observer.GetInputPort("measured_velocities"))
    builder.Connect(motor.get_output_port(), observer.GetInputPort("actuation"))
    live = LogVectorOutput(observer.GetOutputPort("force_estimate"), builder)
    committed = LogVectorOutput(observer.GetOutputPort("sampled_force_estimate"), builder)
    torque_log = LogVectorOutput(observer.GetOutputPort("torque_estimate"), builder)
    diagram = builder.Build()
    simulator = Simulator(diagram)
    simulator.get_mutable_integrator().set_target_accuracy(1e-9)
    simulator.AdvanceTo(duration)
    context = simulator.get_context()
    return [log.FindLog(context) for log in (live, committed, torque_log)], plant, q0


def _holding_torque(arm, xi, force):
    """The joint torque that holds the arm at rest at ξ against gravity and ``force``."""
    q0 = arm.initial_positions(xi)
    state = arm.task_model(q0).evaluate(np.r_[q0, np.zeros_like(q0)])
    return state.bias_force - state.jacobian.T @ np.asarray(force)


@pytest.mark.parametrize("arm, xi, force", [
    (TWO_LINK, [0.1, 0.2], [1.5, -0.7]),
    (SPATIAL, [0.35, 0.2], [-0.8, 1.2]),
])
def test_a_task_force_on_a_held_arm_is_found_with_the_first_order_lag(arm, xi, force):
    gain = 100.0
    # Held at rest, so that τ_ext = Jᵀ f stays constant and f̂ is the filter's step response
    # (the law's own dynamic terms are tested on moving arms in tests/laws).
    torque = _holding_torque(arm, xi, force)
    (live, committed, _), _, _ = _observed_arm(arm, xi, torque, force, gain, 10.0 / gain)
    t, f_hat = live.sample_times(), live.data().T
    samples = np.isclose(t / T, np.round(t / T), atol=1e-6)
    k = np.round(t[samples] / T)
    # The sampled first-order lag f (1 - (1 - K_O T)^k), up to the law's O(T²) terms and the
    # integrator's 1e-9 accuracy: within 1e-3 of the force.
    expected = np.outer(1.0 - (1.0 - gain * T) ** k, force)
    np.testing.assert_allclose(f_hat[samples], expected, atol=1e-3 * np.max(np.abs(force)))
    assert f_hat[-1] == pytest.approx(force, rel=1e-4)
    # The committed estimate is the live one of its sample, held over the interval after it
    # (logged at the step ends of that interval; a step end at t_k precedes the commit at t_k).
    c_t, c_f = committed.sample_times(), committed.data().T
    after = np.searchsorted(c_t, t[samples][:-1], side="right")
    np.testing.assert_allclose(c_f[after], f_hat[samples][:-1], atol=1e-12)


def test_gravity_and_the_held_torque_alone_give_no_estimate():
    (live, _, torque), _, _ = _observed_arm(SPATIAL, [0.35, 0.2], [0.0, 0.3, -0.1], [0.0, 0.0], 100.0, 0.2)
    # The arm falls and swings under gravity and the torque: the residual stays at the law's
    # O(T²) error of the swing's terms and the integrator's 1e-9 accuracy.
    assert np.max(np.abs(live.data())) < 1e-4
    assert np.max(np.abs(torque.data())) < 1e-4


def test_the_gain_must_fit_the_period():
    model = TWO_LINK.task_model(TWO_LINK.initial_positions([0.1, 0.2]))
    with pytest.raises(ValueError, match="K_O"):
        MomentumObserver(model, 1.0 / T, T)
    with pytest.raises(ValueError, match="K_O"):
        MomentumObserver(model, 0.0, T)
