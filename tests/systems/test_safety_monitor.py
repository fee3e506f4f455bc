import numpy as np
import pytest
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import BasicVector, DiagramBuilder, LeafSystem

from safeadmit_drake.laws.box_bound import BoxBound
from safeadmit_drake.systems.safety_monitor import SafetyMonitor

T = 1e-3
BOX = BoxBound.from_lists([0.2, 0.3], [0.0, 0.0], [0.0, 0.0], [0.0, 0.0])
XI_D = [0.1, 0.0]


class Source(LeafSystem):
    """``value(t)`` as an output of ``size``."""

    def __init__(self, value, size):
        super().__init__()
        self.DeclareVectorOutputPort(
            "y", BasicVector(size), lambda context, out: out.SetFromVector(value(context.get_time()))
        )


def _monitor_run(torque, positions, task_state, duration=0.05):
    """The monitor on a two-joint arm with the given signals of time; the time reached, the error."""
    builder = DiagramBuilder()
    monitor = builder.AddNamedSystem(
        "safety_monitor",
        SafetyMonitor([87.0, 12.0], 1.5, ([-1.0, -2.0], [1.0, 2.0]), 0.05, BOX, XI_D, 0.005, T),
    )
    for name, value, size in (("commanded_torque", torque, 2), ("measured_positions", positions, 2),
                              ("task_state", task_state, 4)):
        source = builder.AddSystem(Source(value, size))
        builder.Connect(source.get_output_port(), monitor.GetInputPort(name))
    simulator = Simulator(builder.Build())
    try:
        simulator.AdvanceTo(duration)
    except RuntimeError as error:
        return simulator.get_context().get_time(), str(error)
    return simulator.get_context().get_time(), None


def _after(t0, bad, good):
    return lambda t: bad if t >= t0 - 1e-12 else good


def test_a_quiet_loop_runs_to_its_end():
    # Below 1.5 × the torque limits, 0.1 rad inside the joint limits, 1 mm inside the box.
    reached, error = _monitor_run(
        lambda t: [80.0, -17.0], lambda t: [0.9, -1.9], lambda t: [0.099, 0.299, 1.0, 1.0]
    )
    assert error is None and reached == pytest.approx(0.05)


@pytest.mark.parametrize(
    ("torque", "positions", "task_state", "message"),
    [
        (_after(0.02, [np.nan, 0.0], [0.0, 0.0]), None, None, "the commanded torque of joint 0 is nan"),
        (_after(0.02, [0.0, 18.5], [0.0, 0.0]), None, None,
         "the commanded torque of joint 1 is 18.5 N m, beyond 1.5 × its limit 12 N m"),
        (None, _after(0.02, [0.0, -1.96], [0.0, 0.0]), None, "joint 1 is at -1.96, 0.04 from its limits"),
        (None, None, _after(0.02, [0.0, -0.31, 0, 0], [0.0] * 4),
         "the task position of axis 1 is 0.01 beyond its box"),
    ],
)
def test_each_fault_stops_the_run_at_its_sample_with_its_message(torque, positions, task_state, message):
    quiet = {"torque": lambda t: [0.0, 0.0], "positions": lambda t: [0.0, 0.0], "task": lambda t: [0.0] * 4}
    reached, error = _monitor_run(torque or quiet["torque"], positions or quiet["positions"],
                                  task_state or quiet["task"])
    assert reached == pytest.approx(0.02)
    assert f"safety_monitor: {message}" in error


def test_the_box_fault_reads_the_position_about_the_task_origin():
    # ξ = E + ξ_d = 0.1 + 0.104 is 0.004 beyond k = 0.2 on axis 0: inside the margin.
    reached, error = _monitor_run(lambda t: [0.0, 0.0], lambda t: [0.0, 0.0], lambda t: [0.104, 0.0, 0, 0])
    assert error is None
    reached, error = _monitor_run(lambda t: [0.0, 0.0], lambda t: [0.0, 0.0], lambda t: [0.106, 0.0, 0, 0])
    assert reached == 0.0 and "axis 0 is 0.006 beyond its box" in error
