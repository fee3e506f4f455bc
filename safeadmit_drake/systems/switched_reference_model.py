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
recorded as a :class:`SwitchEvent` in an abstract state.
"""

import dataclasses
import itertools

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.systems.framework import (
    LeafSystem,
    UnrestrictedUpdateEvent,
    WitnessFunctionDirection,
)

from safeadmit_drake.laws.admittance import (
    input_matrix,
    mode_matrix,
    reference_model_rate,
    second_order_matrix,
)
from safeadmit_drake.laws.invariance import axis_invariance_value
from safeadmit_drake.laws.switching import ReferenceBox, SwitchingLaw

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
        self._B_a = input_matrix(virtual_mass)
        # A_p of eq.refmodels for every mode vector p (2^m of them).
        A_1, A_2 = second_order_matrix(*compliant), second_order_matrix(*stiff)
        self._mode_matrices = {
            mode: mode_matrix(mode, A_1, A_2) for mode in itertools.product((1.0, 2.0), repeat=m)
        }
        self._box = ReferenceBox.from_arrays(bound, envelope, stiff[0], virtual_mass, xi_d)

        self._force = self.DeclareVectorInputPort("interaction_force", m)
        state_index = self.DeclareContinuousState(m, m, 0)
        mode_index = self.DeclareDiscreteState(np.ones(m))
        self._log_index = self.DeclareAbstractState(AbstractValue.Make(None))
        self.DeclareStateOutputPort("reference_state", state_index)
        self.DeclareStateOutputPort("mode", mode_index)
        self.DeclareVectorOutputPort(
            "invariance_value",
            m,
            self._calc_invariance_value,
            prerequisites_of_calc={self.time_ticket(), self.xc_ticket(), self._force.ticket()},
        )

        self._witnesses = {}
        if not self._law.switches:
            return
        self.DeclareInitializationUnrestrictedUpdateEvent(self._initialize_mode)
        for i in range(m):
            self._witnesses[(i, 1)] = self.MakeWitnessFunction(
                f"axis{i}_enters_stiff_mode",
                WitnessFunctionDirection.kNegativeThenNonNegative,
                lambda c, i=i: self._guard(c, i, 1),
                UnrestrictedUpdateEvent(lambda c, e, s, i=i: self._switch(c, s, i, 1, 2)),
            )
            self._witnesses[(i, 2)] = self.MakeWitnessFunction(
                f"axis{i}_returns_to_compliant_mode",
                WitnessFunctionDirection.kPositiveThenNonPositive,
                lambda c, i=i: self._guard(c, i, 2),
                UnrestrictedUpdateEvent(lambda c, e, s, i=i: self._switch(c, s, i, 2, 1)),
            )

    def DoGetWitnessFunctions(self, context):
        if not self._witnesses:
            return []
        p = context.get_discrete_state(0).get_value()
        return [self._witnesses[(i, int(p[i]))] for i in range(self._m)]

    def DoCalcTimeDerivatives(self, context, derivatives):
        x = context.get_continuous_state_vector().CopyToVector()
        A = self._mode_matrices[tuple(context.get_discrete_state(0).get_value())]
        derivatives.get_mutable_vector().SetFromVector(
            reference_model_rate(A, self._B_a, x, self._force.Eval(context))
        )

    def axis_terms(self, context, i):
        """Upper and lower ``(h, ḣ, γ)`` of axis ``i`` (see ``box_axis_terms``)."""
        x = context.get_continuous_state_vector()
        f = self._force.Eval(context)[i]
        return self._box.axis_terms(context.get_time(), i, x[i], x[self._m + i], f)

    def invariance_value(self, context, i):
        """``Φ_max`` of axis ``i`` (may be ``+inf``)."""
        return axis_invariance_value(*self.axis_terms(context, i))

    def witness_distances(self, context):
        """Each active witness's distance from triggering, keyed by ``(axis, mode)``.

        ``-g`` in mode 1 (its witness triggers as the guard rises through
        zero), ``g`` in mode 2 (as it falls to zero); positive before the
        crossing. Empty when the law never switches.
        """
        if not self._witnesses:
            return {}
        modes = context.get_discrete_state(0).get_value().tolist()
        x = context.get_continuous_state_vector().CopyToVector().tolist()
        force = self._force.Eval(context).tolist()
        t, m = context.get_time(), self._m
        distances = {}
        for i, p in enumerate(modes):
            mode = int(p)
            guard = self._axis_guard(mode, t, i, x[i], x[m + i], force[i])
            distances[(i, mode)] = -guard if mode == 1 else guard
        return distances

    def _guard(self, context, i, mode):
        """The switching law's guard of axis ``i`` in ``mode``, capped for the witness."""
        x = context.get_continuous_state_vector()
        force = self._force.Eval(context)[i]
        return self._axis_guard(mode, context.get_time(), i, x[i], x[self._m + i], force)

    def _axis_guard(self, mode, t, i, e_r, e_r_dot, force):
        """:meth:`_guard` from axis ``i``'s reference error, its rate and ``f_ext,i`` at ``t``."""
        return min(self._law.guard(mode, *self._box.axis_terms(t, i, e_r, e_r_dot, force)), _GUARD_CAP)

    def _initialize_mode(self, context, state):
        """Start each axis in the mode its switching law asks for at t = 0."""
        mode = state.get_mutable_discrete_state().get_mutable_vector(0)
        for i in range(self._m):
            mode[i] = float(self._law.next_mode(1, self._guard(context, i, 1)))

    def _switch(self, context, state, i, from_mode, to_mode):
        guard = self._guard(context, i, from_mode)
        event = SwitchEvent(
            time=context.get_time(),
            axis=i,
            from_mode=from_mode,
            to_mode=to_mode,
            phi=self.invariance_value(context, i),
            guard=guard,
        )
        state.get_mutable_discrete_state().get_mutable_vector(0)[i] = float(to_mode)
        log = state.get_mutable_abstract_state(int(self._log_index))
        log.set_value(SwitchLog(event, log.get_value()))

    def _calc_invariance_value(self, context, output):
        output.SetFromVector([self.invariance_value(context, i) for i in range(self._m)])

    def switch_events(self, context):
        """All switch events so far, oldest first."""
        return SwitchLog.events(context.get_abstract_state(int(self._log_index)).get_value())
