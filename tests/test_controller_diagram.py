"""The controller diagram without a plant, driven through its ports as a driver does, against a Drake run."""

import importlib.metadata

import numpy as np
import pytest

from safeadmit_drake.diagrams.controller_only import ControllerLoop, build_controller_diagram
from safeadmit_drake.errors import ScenarioError
from safeadmit_drake.scenario.load import load_scenario
from safeadmit_drake.simulation.simulate import simulate

try:
    importlib.metadata.distribution("franky-sim")
except importlib.metadata.PackageNotFoundError:
    pytest.skip("needs the fr3 extra (franky-sim)", allow_module_level=True)

PUSH = [[0.15, 0.1, 0.1, 4.0, 3.0, 0.0]]
"""A push of 4 N along x and 3 N along y, from 0.05 s to 0.25 s."""


def test_fed_a_drake_runs_joints_at_its_samples_the_loop_commands_the_runs_torques():
    pushed = ["force.profile=bumps", f"force.bumps={PUSH}"]
    scenario = load_scenario("fr3-box", overrides=pushed, duration=0.3)
    run = simulate(scenario)
    assert run.failure is None
    period = scenario.control.period
    # The run's records at its samples t_k = k T: a step ends at each; the last record there.
    t = run.step_time
    sample_times = np.arange(301) * period
    samples = np.searchsorted(t, sample_times + 1e-9, side="right") - 1
    np.testing.assert_allclose(t[samples], sample_times, rtol=0, atol=1e-9)
    loop = ControllerLoop(build_controller_diagram(scenario))
    n = 7
    for index in samples:
        x = run.step_signals["plant_state"][index]
        loop.step(t[index], x[:n], x[n:])
    # The same systems on the same q_k, v_k: equal up to the order of floating-point sums.
    logged = loop.signals()
    for name in ("actuation", "commanded_torque", "force_estimate", "reference_state", "task_state"):
        np.testing.assert_allclose(logged[name], run.step_signals[name][samples], rtol=0, atol=1e-9,
                                   err_msg=name)
    assert [event.time for event in loop.switch_events()] == [event.time for event in run.switch_events]


def test_the_diagram_exports_q_and_v_in_and_the_limited_torque_out():
    built = build_controller_diagram(load_scenario("fr3-box"))
    diagram = built.diagram
    assert [diagram.get_input_port(i).get_name() for i in range(diagram.num_input_ports())] == [
        "measured_positions", "measured_velocities"
    ]
    assert diagram.GetOutputPort("actuation").size() == 7
    assert "plant" not in [system.get_name() for system in diagram.GetSystems()]
    loop = ControllerLoop(built)
    q0 = built.initial_positions
    torque = loop.step(0.0, q0, np.zeros(7))
    # At rest with no force the first command holds the arm: the model's gravity torque at q0.
    plant = built.task_model.plant
    context = plant.CreateDefaultContext()
    plant.SetPositions(context, q0)
    np.testing.assert_allclose(torque, -plant.CalcGravityGeneralizedForces(context), atol=1e-6)


@pytest.mark.parametrize(
    "override, field",
    [("control.sampled=false", "safety.enabled"), ("control.force_input=sensor", "control.force_input"),
     ("safety.enabled=false", "safety.enabled")],
)
def test_a_driver_runs_only_the_sampled_controller_on_the_observer_with_its_safety_layer(override, field):
    with pytest.raises(ScenarioError) as error:
        build_controller_diagram(load_scenario("fr3-box", overrides=[override]))
    assert error.value.field == field
