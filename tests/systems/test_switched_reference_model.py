import numpy as np
import pytest
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import ConstantVectorSource

from safeadmit_drake.laws.box_bound import BoxBound
from safeadmit_drake.laws.invariance import axis_invariance_value, box_axis_terms
from safeadmit_drake.systems import switched_reference_model
from safeadmit_drake.systems.switched_reference_model import SwitchedReferenceModel

XI_D = np.array([0.1, 0.2])
BOUND = BoxBound.from_lists([0.25, 0.35], [0.01, 0.0], [-0.75, 0.0], [0.0, 0.0])
ENVELOPE = 0.015


def _model(law="hysteresis", epsilon=1e-3):
    return SwitchedReferenceModel(
        compliant=([10.0, 10.0], [15.0, 15.0]),
        stiff=([40.0, 40.0], [50.0, 50.0]),
        virtual_mass=[1.0, 1.0],
        desired_position=XI_D,
        bound=BOUND,
        envelope=ENVELOPE,
        switching_law=law,
        hysteresis=epsilon,
    )


@pytest.mark.parametrize("mode, k, d", [([1.0, 1.0], 10.0, 15.0), ([2.0, 2.0], 40.0, 50.0)])
def test_derivatives_follow_the_active_mode(mode, k, d):
    model = _model()
    context = model.CreateDefaultContext()
    E_r = np.array([0.05, -0.02, 0.3, 0.1])
    f = np.array([2.0, 0.5])
    context.SetContinuousState(E_r)
    context.SetDiscreteState(0, mode)
    model.GetInputPort("interaction_force").FixValue(context, f)
    derivative = model.EvalTimeDerivatives(context).CopyToVector()
    np.testing.assert_allclose(derivative[:2], E_r[2:])
    np.testing.assert_allclose(derivative[2:], -k * E_r[:2] - d * E_r[2:] + f)


def test_mixed_modes_per_axis():
    model = _model()
    context = model.CreateDefaultContext()
    context.SetContinuousState([0.1, 0.1, 0.0, 0.0])
    context.SetDiscreteState(0, [2.0, 1.0])
    model.GetInputPort("interaction_force").FixValue(context, [0.0, 0.0])
    np.testing.assert_allclose(model.EvalTimeDerivatives(context).CopyToVector()[2:], [-4.0, -1.0])


def test_invariance_value_port_is_the_law_on_the_shrunken_bound():
    model = _model()
    context = model.CreateDefaultContext()
    context.SetTime(3.0)
    E_r = np.array([0.12, 0.05, 0.2, -0.1])
    f = np.array([2.0, 0.0])
    context.SetContinuousState(E_r)
    model.GetInputPort("interaction_force").FixValue(context, f)
    k, k_dot, k_ddot = BOUND.evaluate(3.0)
    expected = [
        axis_invariance_value(
            *box_axis_terms(E_r[i], E_r[2 + i], f[i], 40.0, XI_D[i], k[i] - ENVELOPE, k_dot[i], k_ddot[i])
        )
        for i in range(2)
    ]
    np.testing.assert_allclose(model.GetOutputPort("invariance_value").Eval(context), expected)


@pytest.mark.parametrize("law, count", [("hysteresis", 2), ("literal", 2), ("off", 0)])
def test_one_witness_per_axis_for_the_active_mode(law, count):
    model = _model(law)
    assert len(model.GetWitnessFunctions(model.CreateDefaultContext())) == count


@pytest.mark.parametrize("mode", [[1.0, 1.0], [2.0, 1.0]])
def test_witness_distances_are_positive_before_each_active_guard_triggers(mode):
    model = _model()
    context = model.CreateDefaultContext()
    context.SetTime(3.0)
    context.SetContinuousState([0.12, 0.05, 0.2, -0.1])
    context.SetDiscreteState(0, mode)
    model.GetInputPort("interaction_force").FixValue(context, [2.0, 0.0])
    phi = model.GetOutputPort("invariance_value").Eval(context)
    distances = model.witness_distances(context)
    assert sorted(distances) == [(0, int(mode[0])), (1, int(mode[1]))]
    for i, p in enumerate(mode):
        # Mode 1 leaves as Φ rises through 0; mode 2 returns as Φ + ε falls through 0.
        expected = -phi[i] if p == 1.0 else phi[i] + 1e-3
        assert distances[(i, int(p))] == pytest.approx(expected)


def test_a_states_guards_are_computed_once_for_every_reader(monkeypatch):
    """Φ_max's port, Φ_max per axis and the step control's distances (as the witnesses, which Drake
    alone calls) share one evaluation of the guards per state; a new state (a new time) computes
    them again."""
    model = _model()
    context = model.CreateDefaultContext()
    context.SetContinuousState([0.12, 0.05, 0.2, -0.1])
    model.GetInputPort("interaction_force").FixValue(context, [2.0, 0.0])
    calls = []
    law = switched_reference_model.reference_guards
    monkeypatch.setattr(switched_reference_model, "reference_guards", lambda *a: calls.append(a) or law(*a))
    phi = model.GetOutputPort("invariance_value").Eval(context)
    distances = model.witness_distances(context)
    assert [model.invariance_value(context, i) for i in range(2)] == phi.tolist()
    assert len(calls) == 1
    assert [distances[(i, 1)] for i in range(2)] == (-phi).tolist()  # mode 1: the guard is Φ_max
    context.SetTime(1.0)
    model.witness_distances(context)
    assert len(calls) == 2


def test_no_witness_distances_without_switching():
    model = _model("off")
    context = model.CreateDefaultContext()
    model.GetInputPort("interaction_force").FixValue(context, [2.0, 0.0])
    assert model.witness_distances(context) == {}


def _simulate(law, force=(2.0, 0.0), duration=6.0, epsilon=1e-3):
    builder = DiagramBuilder()
    model = builder.AddSystem(_model(law, epsilon))
    push = builder.AddSystem(ConstantVectorSource(np.asarray(force)))
    builder.Connect(push.get_output_port(), model.GetInputPort("interaction_force"))
    diagram = builder.Build()
    simulator = Simulator(diagram)
    simulator.get_mutable_integrator().set_target_accuracy(1e-4)
    simulator.get_mutable_context().SetAccuracy(1e-4)
    times, positions, modes = [], [], []

    def monitor(root):
        context = model.GetMyContextFromRoot(root)
        times.append(root.get_time())
        positions.append(context.get_continuous_state_vector().CopyToVector()[:2] + XI_D)
        modes.append(context.get_discrete_state(0).CopyToVector())

    simulator.set_monitor(monitor)
    simulator.AdvanceTo(duration)
    context = model.GetMyContextFromRoot(simulator.get_context())
    return model.switch_events(context), np.array(times), np.array(positions), np.array(modes)


def test_hysteresis_switching_keeps_the_reference_in_the_shrunken_box():
    events, t, xi_r, _ = _simulate("hysteresis")
    assert len(events) >= 2
    k, _, _ = BOUND.evaluate(t)
    assert np.max(xi_r[:, 0] - (k[:, 0] - ENVELOPE)) <= 0
    # Events alternate 1 -> 2 -> 1 on axis 0, in time order, located on the switching surface.
    assert [(e.from_mode, e.to_mode) for e in events[:2]] == [(1, 2), (2, 1)]
    assert all(e.axis == 0 for e in events)
    assert np.all(np.diff([e.time for e in events]) > 0)
    # Witness isolation to 0.01 × the context accuracy = 1e-6 s: 1e-5 admits a guard rate of 10 m/s
    # (measured: 3.9e-8).
    assert max(abs(e.guard) for e in events) <= 1e-5
    entries = [e for e in events if e.to_mode == 2]
    exits = [e for e in events if e.to_mode == 1]
    assert max(abs(e.phi) for e in entries) <= 1e-5
    assert max(abs(e.phi + 1e-3) for e in exits) <= 1e-5


def test_without_switching_the_reference_leaves_the_box():
    events, t, xi_r, modes = _simulate("off")
    assert events == []
    np.testing.assert_array_equal(modes, 1.0)
    k, _, _ = BOUND.evaluate(t)
    # Compliant equilibrium ξ_d + f/10 = 0.3 is outside k_c1 ≤ 0.26.
    assert np.max(xi_r[:, 0] - k[:, 0]) > 0.03


def test_literal_law_chatters_far_more_than_hysteresis():
    # Read literally, eq.indicatorfn slides on ḣ = 0 once the stiff reference comes to
    # rest (t ≈ 2.856 s here): thousands of switches per second (Zeno chattering).
    hysteresis, *_ = _simulate("hysteresis", duration=2.87)
    literal, *_ = _simulate("literal", duration=2.87)
    assert len(literal) > 10 * len(hysteresis)
    chatter = [e.time for e in literal]
    assert len(chatter) / (chatter[-1] - chatter[0]) > 1000


def test_wider_hysteresis_switches_less():
    narrow, *_ = _simulate("hysteresis", epsilon=1e-3)
    wide, *_ = _simulate("hysteresis", epsilon=1e-2)
    assert len(wide) < len(narrow)


def test_unknown_law_is_rejected():
    with pytest.raises(ValueError, match="unknown switching law"):
        _model("sometimes")


def test_initial_mode_follows_the_law_at_time_zero():
    # At t = 0 the bound shrinks (k̇_c1 = -0.0075), so ḣ > 0 for a reference at rest:
    # the literal indicator asks for the stiff mode, the hysteresis law (Φ < 0) does not.
    for law, expected in (("literal", [2.0, 1.0]), ("hysteresis", [1.0, 1.0])):
        builder = DiagramBuilder()
        model = builder.AddSystem(_model(law))
        push = builder.AddSystem(ConstantVectorSource(np.zeros(2)))
        builder.Connect(push.get_output_port(), model.GetInputPort("interaction_force"))
        simulator = Simulator(builder.Build())
        simulator.Initialize()
        mode = model.GetMyContextFromRoot(simulator.get_context()).get_discrete_state(0)
        np.testing.assert_array_equal(mode.CopyToVector(), expected)
