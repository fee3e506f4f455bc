"""Switched reference model with invariance-control mode switching.

Implements eq.refmodels, ``Ė_r = A_p E_r + B_a f_ext``, with one mode
``p_i ∈ {1, 2}`` per task axis: mode 1 compliant (``A_1``), mode 2 stiff
(``A_2``). The reference is kept in the shrunken box ``|ξ_ri| ≤ η̄_i(t) =
k_ci(t) - D̄`` by switching on the invariance function Φ of eq.Phidef
(the paper's Φ_1 and set G_1 of eq.invariancefunc). Switching laws:

``hysteresis`` (default)
    Enter mode 2 when ``Φ_max,i`` crosses 0 upward; return to mode 1 when it
    falls below ``-ε``. The invariance-control reading of eq.indicatorfn,
    free of Zeno chattering.
``literal``
    eq.indicatorfn as printed: mode 1 exactly while ``Φ ≤ 0`` and ``ḣ ≤ 0``
    for the nearer constraint. It chatters wherever ``ḣ`` changes sign.
``off``
    Mode 1 always (the plain admittance reference, no safety layer).

Every transition is a Drake witness function with an unrestricted-update
event, so the Simulator locates it in time; each is recorded as a
:class:`SwitchEvent` in an abstract state.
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

from safeadmit_drake.laws.admittance import second_order_matrix
from safeadmit_drake.laws.invariance import (
    axis_invariance_value,
    box_axis_terms,
    literal_indicator_value,
)

SWITCHING_LAWS = ("hysteresis", "literal", "off")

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
        if switching_law not in SWITCHING_LAWS:
            raise ValueError(f"unknown switching law {switching_law!r}")
        self._xi_d = np.asarray(desired_position, dtype=float)
        m = self._xi_d.size
        self._m = m
        self._stiffness = np.array([compliant[0], stiff[0]], dtype=float)
        self._damping = np.array([compliant[1], stiff[1]], dtype=float)
        self._inv_mass = 1.0 / np.asarray(virtual_mass, dtype=float)
        self._B_a = np.vstack([np.zeros((m, m)), np.diag(self._inv_mass)])
        # A_p of eq.refmodels for every mode vector p (2^m of them).
        self._mode_matrices = {
            mode: second_order_matrix(
                np.where(np.array(mode) > 1.5, self._stiffness[1], self._stiffness[0]),
                np.where(np.array(mode) > 1.5, self._damping[1], self._damping[0]),
            )
            for mode in itertools.product((1.0, 2.0), repeat=m)
        }
        self._bound = bound
        self._envelope = float(envelope)
        self._epsilon = float(hysteresis)
        self._axis_constants = list(
            zip(self._inv_mass.tolist(), self._stiffness[1].tolist(), self._xi_d.tolist(), strict=True)
        )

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
        if switching_law == "off":
            return
        guard = self._hysteresis_guard if switching_law == "hysteresis" else self._literal_guard
        self._guard = guard
        self.DeclareInitializationUnrestrictedUpdateEvent(self._initialize_mode)
        for i in range(m):
            self._witnesses[(i, 1)] = self.MakeWitnessFunction(
                f"axis{i}_enters_stiff_mode",
                WitnessFunctionDirection.kNegativeThenNonNegative,
                lambda c, i=i: guard(c, i, 1),
                UnrestrictedUpdateEvent(lambda c, e, s, i=i: self._switch(c, s, i, 1, 2)),
            )
            self._witnesses[(i, 2)] = self.MakeWitnessFunction(
                f"axis{i}_returns_to_compliant_mode",
                WitnessFunctionDirection.kPositiveThenNonPositive,
                lambda c, i=i: guard(c, i, 2),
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
        f = self._force.Eval(context)
        derivatives.get_mutable_vector().SetFromVector(A @ x + self._B_a @ f)

    def axis_terms(self, context, i):
        """Upper and lower ``(h, ḣ, γ)`` of axis ``i`` (see ``box_axis_terms``)."""
        x = context.get_continuous_state_vector()
        e_r, e_r_dot = x[i], x[self._m + i]
        inv_mass, stiffness, xi_d = self._axis_constants[i]
        force_accel = inv_mass * self._force.Eval(context)[i]
        k, k_dot, k_ddot = self._bound.evaluate_axis(context.get_time(), i)
        return box_axis_terms(e_r, e_r_dot, force_accel, stiffness, xi_d, k - self._envelope, k_dot, k_ddot)

    def invariance_value(self, context, i):
        """``Φ_max`` of axis ``i`` (may be ``+inf``)."""
        return axis_invariance_value(*self.axis_terms(context, i))

    def _hysteresis_guard(self, context, i, mode):
        phi = min(self.invariance_value(context, i), _GUARD_CAP)
        return phi if mode == 1 else phi + self._epsilon

    def _literal_guard(self, context, i, mode):
        return min(literal_indicator_value(*self.axis_terms(context, i)), _GUARD_CAP)

    def _initialize_mode(self, context, state):
        """Start each axis in the mode its switching law asks for at t = 0."""
        mode = state.get_mutable_discrete_state().get_mutable_vector(0)
        for i in range(self._m):
            mode[i] = 2.0 if self._guard(context, i, 1) > 0 else 1.0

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
