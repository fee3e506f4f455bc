import numpy as np
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import ZeroOrderHold

from safeadmit_drake.systems.torque_limiter import TorqueLimiter
from tests.systems.test_safety_monitor import Source

T = 1e-3


def _applied(command, initial, limit=(87.0, 12.0), rate=(1000.0, 1000.0), samples=30):
    """The limiter's output in the middle of each period ``[kT, (k+1)T)``, ``command(kT)`` held over it."""
    builder = DiagramBuilder()
    source = builder.AddSystem(Source(command, 2))
    hold = builder.AddSystem(ZeroOrderHold(T, 2))  # the controller's held torque
    limiter = builder.AddSystem(TorqueLimiter(limit, rate, T, initial))
    builder.Connect(source.get_output_port(), hold.get_input_port())
    builder.Connect(hold.get_output_port(), limiter.GetInputPort("commanded_torque"))
    diagram = builder.Build()
    simulator = Simulator(diagram)
    context = limiter.GetMyContextFromRoot(simulator.get_mutable_context())
    times, applied = (np.arange(samples) + 0.5) * T, []
    for t in times:
        simulator.AdvanceTo(t)
        applied.append(limiter.GetOutputPort("actuation").Eval(context))
    return times, np.array(applied)


def test_a_step_ramps_at_the_rate_limit_from_the_initial_torque_and_saturates():
    times, applied = _applied(lambda t: [100.0, -100.0], initial=[30.0, 0.0])
    np.testing.assert_allclose(applied[0], [31.0, -1.0])
    np.testing.assert_allclose(applied[10], [41.0, -11.0])
    np.testing.assert_allclose(applied[-1], [60.0, -12.0])  # 30 steps of 1 N m; the wrist at its limit
    assert np.all(np.abs(np.diff(applied, axis=0)) <= 1000.0 * T + 1e-9)


def test_a_command_within_the_limits_is_applied_unchanged_and_in_time():
    times, applied = _applied(lambda t: [np.sin(20 * t), 0.5 * t], initial=[0.0, 0.0])
    held = np.array([[np.sin(20 * t), 0.5 * t] for t in times - T / 2])
    np.testing.assert_allclose(applied, held, atol=1e-12)


def test_a_non_finite_command_holds_the_last_torque():
    times, applied = _applied(lambda t: [np.nan if t > 0.0095 else 3.0, 2.0], initial=[3.0, 2.0], samples=15)
    np.testing.assert_array_equal(applied, np.tile([3.0, 2.0], (15, 1)))
