"""Switched reference model with invariance-control mode switching.

Implements eq.refmodels, ``Ė_r = A_p E_r + B_a f_ext``, with one mode
``p_i ∈ {1, 2}`` per task axis: mode 1 compliant (``A_1``), mode 2 stiff
(``A_2``). The reference is kept in the shrunken box ``|ξ_ri| ≤ η̄_i(t) =
k_ci(t) - D̄`` by switching on the invariance function Φ of eq.Phidef
(the paper's Φ_1 and set G_1 of eq.invariancefunc), under one of the laws
of :class:`~safeadmit_drake.laws.switching.SwitchingLaw` (``hysteresis``,
``literal`` or ``off``; eq.indicatorfn).

Every transition is a Drake witness function on the law's guard with an
unrestricted-update event, so the Simulator locates it in time; each is
recorded as a :class:`SwitchEvent` in an abstract state. The rate and the
guards are compiled laws (:mod:`safeadmit_drake.laws.compiled_reference`),
the guards of every axis computed once per state (a cache entry the witnesses share).
"""

import dataclasses

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.systems.framework import (
    LeafSystem,
    UnrestrictedUpdateEvent,
    ValueProducer,
    WitnessFunctionDirection,
)

from safeadmit_drake.laws.compiled_proposed import LAW_CODES
from safeadmit_drake.laws.compiled_reference import guard_table, reference_guards, reference_rate
from safeadmit_drake.laws.switching import SwitchingLaw

__all__ = ["SwitchEvent", "SwitchLog", "SwitchedReferenceModel"]

_GUARD_CAP = 1e3
"""Finite stand-in for Φ = +∞ (no braking possible) inside a witness guard."""


@dataclasses.dataclass(frozen=True)
class SwitchEvent:
    """One mode transition of one axis, at the time the Simulator located."""

    time: float
    axis: int
    from_mode: int
    to_mode: int
    phi: float
    guard: float

    def to_dict(self):
        return dataclasses.asdict(self)


class SwitchLog:
    """Immutable cons cell of switch events, newest first (``None`` is empty).

    Drake copies abstract state with ``copy.deepcopy``; an immutable node is
    safe to share, so copying returns it unchanged and appending is O(1).
    """

    __slots__ = ("event", "previous")

    def __init__(self, event, previous):
        self.event = event
        self.previous = previous

    def __deepcopy__(self, memo):
        return self

    @staticmethod
    def events(log):
        """The events of ``log``, oldest first."""
        events = []
        while log is not None:
            events.append(log.event)
            log = log.previous
        return events[::-1]


class SwitchedReferenceModel(LeafSystem):
    """Reference model ``E_r`` with discrete mode vector ``p``.

    Input ports: ``interaction_force`` (m).
    Output ports: ``reference_state`` ``E_r = [e_r; ė_r]`` (2m), ``mode`` p (m),
    ``invariance_value`` ``Φ_max`` per axis (m).
    State: continuous ``E_r``; discrete ``p`` (1.0 or 2.0 per axis); abstract
    switch log.

    Parameters
    ----------
    compliant, stiff : tuple of array_like
        ``(stiffness, damping)`` magnitudes of mode 1 and mode 2, per axis:
        ``A_p = [[0, I], [-diag(stiffness), -diag(damping)]]``.
    virtual_mass : array_like
        Diagonal of ``M_a``; ``B_a = [0; M_a⁻¹]``.
    desired_position : array_like
        ``ξ_d`` (constant).
    bound : BoxBound
        ``k_c(t)`` per axis.
    envelope : float
        ``D̄`` of eq.errorset; the reference is held in ``k_c - D̄``.
    switching_law : {"hysteresis", "literal", "off"}
    hysteresis : float
        ``ε > 0`` of the hysteresis law.
    """

    def __init__(
        self,
        compliant,
        stiff,
        virtual_mass,
        desired_position,
        bound,
        envelope,
        switching_law="hysteresis",
        hysteresis=1e-3,
    ):
        super().__init__()
        self._law = SwitchingLaw(switching_law, hysteresis)
        xi_d = np.asarray(desired_position, dtype=float)
        m = xi_d.size
        self._m = m
        mass = np.broadcast_to(np.asarray(virtual_mass, dtype=float), (m,))
        self._inverse_mass = 1.0 / mass
        self._compliant = _gain_rows(compliant, m)
        self._stiff = _gain_rows(stiff, m)
        self._axes = guard_table(bound, xi_d, mass, self._stiff[0])
        self._guard_law = (float(envelope), LAW_CODES[switching_law], self._law.hysteresis, _GUARD_CAP)
        # Mode 1 on every axis, read-only as the state's own modes are: the same compiled guards.
        self._all_compliant = np.ones(m)
        self._all_compliant.flags.writeable = False

        self._force = self.DeclareVectorInputPort("interaction_force", m)
        state_index = self.DeclareContinuousState(m, m, 0)
        mode_index = self.DeclareDiscreteState(np.ones(m))
        self._log_index = self.DeclareAbstractState(AbstractValue.Make(None))
        self.DeclareStateOutputPort("reference_state", state_index)
        self.DeclareStateOutputPort("mode", mode_index)
        self._guards = self.DeclareCacheEntry(
            description="guards_and_invariance_values",
            value_producer=ValueProducer(allocate=AbstractValue.Make(None).Clone, calc=self._calc_guards),
            prerequisites_of_calc={
                self.time_ticket(),
                self.xc_ticket(),
                self.xd_ticket(),
                self._force.ticket(),
            },
        )
        self.DeclareVectorOutputPort(
            "invariance_value",
            m,
            self._calc_invariance_value,
            prerequisites_of_calc={self._guards.ticket()},
        )

        self._witnesses = {}
        if not self._law.switches:
            return
        self.DeclareInitializationUnrestrictedUpdateEvent(self._initialize_mode)
        for i in range(m):
            self._witnesses[(i, 1)] = self.MakeWitnessFunction(
                f"axis{i}_enters_stiff_mode",
                WitnessFunctionDirection.kNegativeThenNonNegative,
                lambda c, i=i: self._guards.Eval(c)[0, i],
                UnrestrictedUpdateEvent(lambda c, e, s, i=i: self._switch(c, s, i, 1, 2)),
            )
            self._witnesses[(i, 2)] = self.MakeWitnessFunction(
                f"axis{i}_returns_to_compliant_mode",
                WitnessFunctionDirection.kPositiveThenNonPositive,
                lambda c, i=i: self._guards.Eval(c)[0, i],
                UnrestrictedUpdateEvent(lambda c, e, s, i=i: self._switch(c, s, i, 2, 1)),
            )

    def DoGetWitnessFunctions(self, context):
        if not self._witnesses:
            return []
        p = context.get_discrete_state(0).get_value()
        return [self._witnesses[(i, int(p[i]))] for i in range(self._m)]

    def DoCalcTimeDerivatives(self, context, derivatives):
        derivatives.get_mutable_vector().SetFromVector(
            reference_rate(
                context.get_continuous_state_vector().CopyToVector(),
                context.get_discrete_state(0).get_value(),
                self._compliant,
                self._stiff,
                self._inverse_mass,
                self._force.Eval(context),
            )
        )

    def guards(self, context, modes=None):
        """Each axis's guard ``min(g_i, cap)`` under ``modes`` (the context's by default) and its ``Φ_max``.

        A (2, m) array: :func:`~safeadmit_drake.laws.compiled_reference.reference_guards`
        on the reference state, ``f_ext`` and time of ``context``.
        """
        return reference_guards(
            context.get_time(),
            context.get_continuous_state_vector().CopyToVector(),
            self._force.Eval(context),
            context.get_discrete_state(0).get_value() if modes is None else modes,
            self._axes,
            *self._guard_law,
        )

    def invariance_value(self, context, i):
        """``Φ_max`` of axis ``i`` (may be ``+inf``)."""
        return float(self._guards.Eval(context)[1, i])

    def witness_distances(self, context):
        """Each active witness's distance from triggering, keyed by ``(axis, mode)``.

        ``-g`` in mode 1 (its witness triggers as the guard rises through
        zero), ``g`` in mode 2 (as it falls to zero); positive before the
        crossing. Empty when the law never switches.
        """
        if not self._witnesses:
            return {}
        modes = context.get_discrete_state(0).get_value().tolist()
        guards = self._guards.Eval(context)[0].tolist()
        pairs = enumerate(zip(modes, guards, strict=True))
        return {(i, int(p)): (-guard if p == 1.0 else guard) for i, (p, guard) in pairs}

    def _calc_guards(self, context, value):
        value.set_value(self.guards(context))

    def _initialize_mode(self, context, state):
        """Start each axis in the mode its switching law asks for at t = 0."""
        guards = self.guards(context, self._all_compliant)[0]
        mode = state.get_mutable_discrete_state().get_mutable_vector(0)
        for i in range(self._m):
            mode[i] = float(self._law.next_mode(1, guards[i]))

    def _switch(self, context, state, i, from_mode, to_mode):
        guard, phi = self._guards.Eval(context)[:, i].tolist()
        event = SwitchEvent(
            time=context.get_time(), axis=i, from_mode=from_mode, to_mode=to_mode, phi=phi, guard=guard
        )
        state.get_mutable_discrete_state().get_mutable_vector(0)[i] = float(to_mode)
        log = state.get_mutable_abstract_state(int(self._log_index))
        log.set_value(SwitchLog(event, log.get_value()))

    def _calc_invariance_value(self, context, output):
        output.SetFromVector(self._guards.Eval(context)[1])

    def switch_events(self, context):
        """All switch events so far, oldest first."""
        return SwitchLog.events(context.get_abstract_state(int(self._log_index)).get_value())


def _gain_rows(stiffness_and_damping, m):
    """``(stiffness, damping)`` magnitudes of a mode as a (2, m) array."""
    stiffness, damping = stiffness_and_damping
    return np.array([np.broadcast_to(np.asarray(v, dtype=float), (m,)) for v in (stiffness, damping)])
