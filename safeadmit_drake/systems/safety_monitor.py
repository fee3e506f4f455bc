"""The monitor that ends a sampled arm's run on a fault: a bad torque, a joint at its limit, the box left."""

import numpy as np
from pydrake.systems.framework import EventStatus, LeafSystem

from safeadmit_drake.laws.compiled_safety import NO_FAULT, fault_kind
from safeadmit_drake.laws.safety_limits import box_fault, joint_limit_fault, torque_fault

_SUCCEEDED = EventStatus.Succeeded()


class SafetyMonitor(LeafSystem):
    """Checks the loop at every sample and fails the simulation on the first fault.

    At each ``t_k``, before the sample's updates (Drake publishes at the end of the step
    that reaches ``t_k``): the command held over the last period (:func:`torque_fault`:
    non-finite, or beyond ``fault_ratio × torque_limit``; the :class:`TorqueLimiter` has
    applied the last finite torque in its place), the measured joints
    (:func:`joint_limit_fault`, against the model's limits less ``joint_margin``) and the
    task position ``ξ = E[:m] + ξ_d`` (:func:`box_fault`, beyond ``k_c(t_k) + box_margin``).
    A fault returns ``EventStatus.Failed``, so the simulator stops at ``t_k`` and raises
    ``RuntimeError`` with the message, which begins with this system's name; what was
    logged until then is kept. The status names no system: pydrake 1.51 crashes on a
    ``Failed`` status that names a Python system.

    Input ports: ``commanded_torque`` τ (n); ``measured_positions`` q (n);
    ``task_state`` E (2m).

    Parameters
    ----------
    torque_limit : array_like, shape (n,)
        ``τ_max`` (N m).
    fault_ratio : float
        A command beyond ``fault_ratio × τ_max`` is a fault (below it, the limiter saturates it).
    joint_limits : tuple of array_like
        ``(lower, upper)`` of each joint (±inf where there is none).
    joint_margin : float
        The least distance a joint keeps from its limits.
    bound : BoxBound
        The box ``|ξ_i| ≤ k_c,i(t)``.
    desired_position : array_like, shape (m,)
        ``ξ_d``.
    box_margin : float
        How far (task unit) the position may leave the box before it is a fault.
    period : float
        The sample period ``T`` (s).
    """

    def __init__(self, torque_limit, fault_ratio, joint_limits, joint_margin, bound, desired_position,
                 box_margin, period):
        super().__init__()
        self._torque_limit = np.asarray(torque_limit, dtype=float)
        self._fault_ratio = float(fault_ratio)
        self._lower, self._upper = (np.asarray(limit, dtype=float) for limit in joint_limits)
        self._joint_margin = float(joint_margin)
        self._bound = bound
        self._xi_d = np.asarray(desired_position, dtype=float)
        self._box_margin = float(box_margin)
        n, m = self._torque_limit.size, self._xi_d.size
        self._command = self.DeclareVectorInputPort("commanded_torque", n)
        self._q = self.DeclareVectorInputPort("measured_positions", n)
        self._task_state = self.DeclareVectorInputPort("task_state", 2 * m)
        self.DeclarePeriodicPublishEvent(period, 0.0, self._check)

    def fault(self, context):
        """The first fault at ``context`` (torque, joints, box), or None."""
        command, positions = self._command.Eval(context), self._q.Eval(context)
        return self.fault_at(context.get_time(), command, positions, self._task_state.Eval(context))

    def fault_at(self, t, command, positions, task_state):
        """The first fault at ``t`` of the held ``command``, the joints' ``positions`` and the
        ``task_state`` E (torque, joints, box), or None.

        Tested by :func:`~safeadmit_drake.laws.compiled_safety.fault_kind` (compiled); the
        message is composed only on a fault.
        """
        position = task_state[: self._xi_d.size] + self._xi_d
        b = self._bound
        kind = fault_kind(
            command, self._torque_limit, self._fault_ratio, positions, self._lower, self._upper,
            self._joint_margin, position, b.offset, b.amplitude, b.frequency, b.phase, float(t),
            self._box_margin,
        )
        if kind == NO_FAULT:
            return None
        k, _, _ = b.evaluate(t)
        return (
            torque_fault(command, self._torque_limit, self._fault_ratio)
            or joint_limit_fault(positions, self._lower, self._upper, self._joint_margin)
            or box_fault(position, k, self._box_margin)
        )

    def _check(self, context):
        message = self.fault(context)
        if message is None:
            return _SUCCEEDED
        return EventStatus.Failed(None, f"{self.get_name()}: {message}")
