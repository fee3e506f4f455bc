"""The torque and torque-rate limits of a sampled arm, between its controller and its motors."""

import numpy as np
from pydrake.systems.framework import BasicVector, EventStatus, LeafSystem

from safeadmit_drake.laws.compiled_safety import limited_torque

_SUCCEEDED = EventStatus.Succeeded()


class TorqueLimiter(LeafSystem):
    """The commanded torque limited in rate and magnitude, sample by sample.

    The controller's torque ``τ_k`` is held over ``[t_k, t_k+1)``; the limiter applies
    ``τ̄_k = limit_torque(τ_k, τ̄_k-1, τ_max, τ̇_max, T)``
    (:func:`~safeadmit_drake.laws.safety_limits.limit_torque`), held with it. Its state is
    ``τ̄_k-1``, the torque applied over the last period, committed at each ``t_k`` (k ≥ 1; the
    controller's sample times) from the output before the sample's updates (an unrestricted
    update, computed with the controller's from the same state); before the first sample it is
    ``initial_torque``, the torque the arm is held with when the loop starts (for a
    robot, the gravity torque its brakes or its own gravity compensation hold).

    Input port: ``commanded_torque`` τ (n). Output port: ``actuation`` τ̄ (n), direct
    feedthrough of the held command, so constant between samples.

    Parameters
    ----------
    torque_limit, rate_limit : array_like, shape (n,)
        ``τ_max`` (N m) and ``τ̇_max`` (N m/s) per joint.
    period : float
        The controller's sample period ``T`` (s).
    initial_torque : array_like, shape (n,)
        ``τ̄_-1``, within ``±torque_limit``.
    """

    def __init__(self, torque_limit, rate_limit, period, initial_torque):
        super().__init__()
        self._torque_limit = np.asarray(torque_limit, dtype=float)
        self._rate_limit = np.asarray(rate_limit, dtype=float)
        self._period = float(period)
        n = self._torque_limit.size
        self._command = self.DeclareVectorInputPort("commanded_torque", n)
        previous = self.DeclareDiscreteState(BasicVector(np.asarray(initial_torque, dtype=float)))
        self._previous = int(previous)
        self._sampled = int(self.DeclareDiscreteState(BasicVector([0.0])))  # 1 once the first sample passed
        # Unrestricted, as the controller's update: Drake computes every unrestricted update of a
        # time from the state before any, then the discrete ones from the state after them. At the
        # controller's times (offset 0), not from T on: Drake's times ``T + j T`` and ``k T`` of the two
        # offsets differ by a rounding at some samples (0.001 + 9 × 0.001 ≠ 10 × 0.001).
        self.DeclarePeriodicUnrestrictedUpdateEvent(period, 0.0, self._commit)
        self.DeclareVectorOutputPort(
            "actuation",
            n,
            self._calc_actuation,
            prerequisites_of_calc={self._command.ticket(), self.discrete_state_ticket(previous)},
        )

    def limited(self, command, previous):
        """``τ̄_k = limit_torque(τ_k, τ̄_k-1, τ_max, τ̇_max, T)``, compiled (:func:`limited_torque`)."""
        return limited_torque(command, previous, self._torque_limit, self._rate_limit, self._period)

    def previous(self, context):
        """``τ̄_k-1``, the torque applied over the last period, in ``context``."""
        return context.get_discrete_state(self._previous).value()

    def _limited(self, context):
        return self.limited(self._command.Eval(context), self.previous(context))

    def _commit(self, context, state):
        discrete = state.get_mutable_discrete_state()
        if context.get_discrete_state(self._sampled).GetAtIndex(0):
            discrete.set_value(self._previous, self._limited(context))
        else:  # the first sample: τ̄_-1 stays the initial torque
            discrete.set_value(self._sampled, [1.0])
        return _SUCCEEDED

    def _calc_actuation(self, context, output):
        output.SetFromVector(self._limited(context))
