"""The fast cycle of the controller diagram against the diagram itself, packet by packet."""

import dataclasses
import importlib.metadata

import numpy as np
import pytest

from safeadmit_drake.diagrams.controller_cycle import ControllerCycle, supports
from safeadmit_drake.diagrams.controller_only import ControllerLoop, build_controller_diagram
from safeadmit_drake.scenario.load import load_scenario
from safeadmit_drake.simulation.simulate import simulate

try:
    importlib.metadata.distribution("franky-sim")
except importlib.metadata.PackageNotFoundError:
    pytest.skip("needs the fr3 extra (franky-sim)", allow_module_level=True)

N = 7


def _packets(force, duration):
    """``(t_k, x_k)`` of a Drake run of fr3-box pushed by ``force`` N on each axis from 0.1 s to 0.6 s."""
    pushed = ["force.profile=bumps", f"force.bumps=[[0.1, 0.6, 0.1, {force}, {-force}, {force}]]"]
    scenario = load_scenario("fr3-box", overrides=pushed, duration=duration)
    run = simulate(scenario)
    period = scenario.control.period
    k = np.rint(run.step_time / period)
    on = np.abs(run.step_time - k * period) < 1e-9
    _, first = np.unique(k[on], return_index=True)  # the first record at each t_k
    return scenario, run, k[on][first] * period, run.step_signals["plant_state"][on][first]


def _step_both(scenario, times, states, controller="proposed"):
    loop = ControllerLoop(build_controller_diagram(scenario, controller))
    cycle = ControllerCycle(build_controller_diagram(scenario, controller), times.size)
    torques, faults = [], []
    for t, x in zip(times, states, strict=True):
        outcome = []
        for each in (loop, cycle):
            try:
                outcome.append(each.step(t, x[:N], x[N:]))
            except RuntimeError as error:
                outcome.append(str(error))
        if isinstance(outcome[0], str) or isinstance(outcome[1], str):
            faults.append((t, *outcome))
            break
        torques.append(outcome)
    return loop, cycle, np.array(torques), faults


@pytest.mark.parametrize("controller", ["proposed", "invariance", "cbf"])
def test_the_fast_cycle_commands_the_diagrams_torques_every_cycle_of_a_pushed_run(controller):
    scenario, run, times, states = _packets(10.0, 1.0)
    assert len(run.switch_events) >= 4 and run.failure is None  # the modes switch in this run
    loop, cycle, torques, faults = _step_both(scenario, times, states, controller)
    assert faults == [] and len(torques) == times.size
    # The same laws on the same arrays: equal to rounding, cycle by cycle.
    np.testing.assert_allclose(torques[:, 1], torques[:, 0], rtol=0, atol=1e-9)
    np.testing.assert_allclose(cycle.gravity_torque, loop.gravity_torque, rtol=0, atol=1e-9)
    assert cycle.switch_events() == loop.switch_events()
    assert (len(cycle.switch_events()) > 0) == (controller == "proposed")
    logged, fast = loop.signals(), cycle.signals()
    assert set(fast) == set(logged)
    for name, values in logged.items():
        np.testing.assert_allclose(fast[name], values, rtol=0, atol=1e-9, err_msg=name)


def test_the_fast_cycle_faults_at_the_diagrams_cycle_with_its_message():
    scenario, run, times, states = _packets(20.0, 1.0)
    assert "beyond its box" in str(run.failure)
    _, _, torques, faults = _step_both(scenario, times, states)
    [(t, diagram, fast)] = faults
    assert fast.startswith("safety_monitor: the task position of axis") and f'message: "{fast}"' in diagram
    assert t == pytest.approx(run.failure.time) and len(torques) == round(t / scenario.control.period)


def test_a_controller_it_does_not_know_is_left_to_the_diagram_and_the_log_holds_its_capacity():
    scenario = load_scenario("fr3-box")
    built = build_controller_diagram(scenario)
    assert supports(built) and supports(build_controller_diagram(scenario, "invariance"))
    unknown = dataclasses.replace(built, parts=dataclasses.replace(built.parts, controller=object()))
    assert not supports(unknown)
    with pytest.raises(ValueError, match="drive this one with ControllerLoop"):
        ControllerCycle(unknown, 10)
    cycle = ControllerCycle(built, 2)
    q0, period = built.initial_positions, scenario.control.period
    for k in range(2):
        cycle.step(k * period, q0, np.zeros(N))
    with pytest.raises(IndexError):
        cycle.step(2 * period, q0, np.zeros(N))
