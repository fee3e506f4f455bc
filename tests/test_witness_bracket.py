"""The witness bracket: the same crossings, located as tightly, in fewer integrator steps."""

import math

import pytest
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import (
    EventStatus,
    LeafSystem,
    UnrestrictedUpdateEvent,
    WitnessFunctionDirection,
)

from safeadmit_drake.witness_bracket import WitnessBracket

CROSSINGS = [0.3137, 1.0071, 1.9, 2.51234]
"""The times at which the test system's witnesses cross zero."""


def _guard(x, t_k):
    return math.sin(x / 2) - math.sin(t_k / 2)


class _Clock(LeafSystem):
    """``ẋ = 1``; a witness on ``sin(x/2) - sin(t_k/2)`` for the next crossing ``t_k``, counted in p."""

    def __init__(self):
        super().__init__()
        self.DeclareContinuousState(1)
        self.DeclareDiscreteState(1)
        self.crossings = []
        self._witnesses = [
            self.MakeWitnessFunction(
                f"crossing_{k}",
                WitnessFunctionDirection.kNegativeThenNonNegative,
                lambda context, t_k=t_k: _guard(context.get_continuous_state_vector()[0], t_k),
                UnrestrictedUpdateEvent(lambda context, event, state: self._record(context, state)),
            )
            for k, t_k in enumerate(CROSSINGS)
        ]

    def DoCalcTimeDerivatives(self, context, derivatives):
        derivatives.get_mutable_vector().SetAtIndex(0, 1.0)

    def DoGetWitnessFunctions(self, context):
        k = int(context.get_discrete_state(0).GetAtIndex(0))
        return self._witnesses[k : k + 1]

    def _record(self, context, state):
        self.crossings.append(context.get_time())
        state.get_mutable_discrete_state(0).SetAtIndex(0, len(self.crossings))
        return EventStatus.Succeeded()


def _simulate(bracketed):
    clock = _Clock()
    simulator = Simulator(clock)
    simulator.get_mutable_integrator().set_maximum_step_size(0.25)
    context = simulator.get_mutable_context()
    context.SetAccuracy(1e-2)  # isolation window 1e-4 s
    bracket = WitnessBracket(simulator.get_integrator())

    def monitor(root_context):
        if bracketed:
            bracket(root_context.get_time())
        return EventStatus.Succeeded()

    simulator.set_monitor(monitor)
    simulator.Initialize()
    simulator.AdvanceTo(3.0)
    return clock.crossings, simulator.get_integrator().get_num_steps_taken()


def test_the_crossings_are_located_within_the_window_in_fewer_steps():
    plain, plain_steps = _simulate(bracketed=False)
    bracketed, bracketed_steps = _simulate(bracketed=True)
    assert len(plain) == len(bracketed) == len(CROSSINGS)
    for located in (plain, bracketed):
        for t, t_k in zip(located, CROSSINGS, strict=True):
            assert t_k <= t <= t_k + 1e-4 + 1e-12  # Drake ends at or just after the crossing
    assert bracketed_steps < 0.5 * plain_steps  # 94 against 272


class _FakeIntegrator:
    def __init__(self, fixed=False):
        self.max_step = 0.1
        self.steps = 0
        self.fixed = fixed

    def get_fixed_step_mode(self):
        return self.fixed

    def get_maximum_step_size(self):
        return self.max_step

    def set_maximum_step_size(self, h):
        self.max_step = h

    def get_num_steps_taken(self):
        return self.steps


def test_one_step_is_capped_at_the_bracket_after_an_isolation_then_released():
    integrator = _FakeIntegrator()
    bracket = WitnessBracket(integrator)
    bracket(0.0)
    integrator.steps = 1
    bracket(0.05)  # an ordinary step
    assert not bracket.capped and integrator.max_step == 0.1
    integrator.steps = 4
    bracket(0.06)  # an isolation ended the step at its midpoint: the crossing is in (0.06, 0.07]
    assert bracket.capped and integrator.max_step == pytest.approx(0.01)
    integrator.steps = 5
    bracket(0.07)
    assert not bracket.capped and integrator.max_step == 0.1


def test_a_fixed_step_integrator_is_left_alone():
    integrator = _FakeIntegrator(fixed=True)
    bracket = WitnessBracket(integrator)
    bracket(0.0)
    integrator.steps = 5
    bracket(0.05)
    assert not bracket.capped and integrator.max_step == 0.1
