import numpy as np
import pytest
from pydrake.systems.analysis import Simulator

from safeadmit_drake.laws.admittance import admittance_matrices
from safeadmit_drake.laws.zero_order_hold import zero_order_hold
from safeadmit_drake.systems.single_link_baseline_controller import SingleLinkBaselineController

T = 1e-3
LINK = (0.0023, 0.0844, 0.129, 0.1525)
ADMITTANCE = ([1.0], [8.0], [5.0])


class RecordingLaw:
    """A law ``u = gain · (ξ_r - ξ)`` that records its arguments."""

    def __init__(self, gain=2.0):
        self.gain = gain
        self.calls = []

    def __call__(self, t, xi, xi_dot, reference, force):
        self.calls.append((t, xi.copy(), xi_dot.copy(), tuple(np.copy(r) for r in reference), force.copy()))
        return self.gain * (reference[0] - xi)


def _run(controller, steps, theta=0.0, omega=0.0, force=0.0):
    context = controller.CreateDefaultContext()
    controller.GetInputPort("measured_angle").FixValue(context, [theta])
    controller.GetInputPort("measured_velocity").FixValue(context, [omega])
    controller.GetInputPort("force_estimate").FixValue(context, [force])
    Simulator(controller, context).AdvanceTo((steps - 0.5) * T)
    return context


def _out(controller, context, name):
    return controller.GetOutputPort(name).Eval(context).copy()


def test_voltage_is_the_computed_torque_of_the_laws_command():
    law = RecordingLaw()
    controller = SingleLinkBaselineController(law, ADMITTANCE, [0.0], LINK, T)
    context = _run(controller, 1, theta=0.1, omega=-0.3, force=0.8)
    u = 2.0 * (0.0 - 0.1)
    J, B, A_m, length = LINK
    assert _out(controller, context, "task_command")[0] == pytest.approx(u)
    assert _out(controller, context, "voltage")[0] == pytest.approx((J * u + B * -0.3 - length * 0.8) / A_m)
    t, xi, xi_dot, reference, force = law.calls[0]
    assert (t, xi[0], xi_dot[0], force[0]) == (0.0, 0.1, -0.3, 0.8)
    # The reference at rest accelerates at f/M_a.
    np.testing.assert_allclose([r[0] for r in reference], [0.0, 0.0, 0.8])


def test_admittance_reference_is_exact_for_a_held_force():
    law = RecordingLaw()
    controller = SingleLinkBaselineController(law, ADMITTANCE, [0.05], LINK, T)
    steps = 300
    context = _run(controller, steps, force=1.2)
    A, B = admittance_matrices(*ADMITTANCE)
    _, B_d = zero_order_hold(A, B, steps * T)
    np.testing.assert_allclose(_out(controller, context, "admittance_state"), B_d[:, 0] * 1.2, atol=1e-12)
    _, B_prev = zero_order_hold(A, B, (steps - 1) * T)
    # reference_state is the tracked reference used at the last sample.
    np.testing.assert_allclose(_out(controller, context, "reference_state"), B_prev[:, 0] * 1.2, atol=1e-12)
    assert law.calls[-1][3][0][0] == pytest.approx(0.05 + B_prev[0, 0] * 1.2)


def test_clipped_reference_stays_inside_the_clip_bound():
    law = RecordingLaw()
    c = 0.2
    controller = SingleLinkBaselineController(
        law, ADMITTANCE, [0.0], LINK, T, clip_bound=lambda t: (np.array([c]), 0.0, 0.0), clip_band=0.05
    )
    context = _run(controller, 3000, force=2.0)  # unclipped steady state 0.4
    assert _out(controller, context, "admittance_state")[0] > 0.3
    references = np.array([call[3][0][0] for call in law.calls])
    assert np.max(references) < c
    assert np.max(references) > c - 0.05


def test_the_forced_update_is_the_periodic_one():
    """A harness times the update from outside by forcing it; it must compute what the sample does."""
    controller = SingleLinkBaselineController(RecordingLaw(), ADMITTANCE, [0.0], LINK, T)
    context = _run(controller, 40, force=2.0)
    sampled = context.Clone()
    context.SetTime(40 * T)  # the sample time
    forced = controller.AllocateDiscreteVariables()
    controller.CalcForcedDiscreteVariableUpdate(context, forced)
    Simulator(controller, sampled).AdvanceTo(context.get_time() + 0.5 * T)  # runs the sample at 40 T
    for index in range(forced.num_groups()):
        expected = sampled.get_discrete_state(index).get_value()
        np.testing.assert_array_equal(forced.get_vector(index).value(), expected)
