"""The safety layer's laws at every sample, compiled (numba): the limiter's torque and the monitor's test.

:func:`limited_torque` is :func:`~safeadmit_drake.laws.safety_limits.limit_torque` for arrays
of one joint each, with the same arithmetic in the same order (so the same numbers);
:func:`fault_kind` says which of the monitor's three checks
(:func:`~safeadmit_drake.laws.safety_limits.torque_fault`,
:func:`~safeadmit_drake.laws.safety_limits.joint_limit_fault`,
:func:`~safeadmit_drake.laws.safety_limits.box_fault`) a sample breaks first, so that the
checks' messages are composed (by those functions) only on a fault.
"""

import math

import numpy as np

from safeadmit_drake.laws.compiled_cache import compiled

NO_FAULT, TORQUE_FAULT, JOINT_FAULT, BOX_FAULT = 0, 1, 2, 3
"""The codes of :func:`fault_kind`."""


@compiled
def limited_torque(command, previous, torque_limit, rate_limit, period):
    """``previous + clip(command − previous, ±rate_limit · period)``, clipped to ``±torque_limit``.

    :func:`~safeadmit_drake.laws.safety_limits.limit_torque`: a joint whose command is not
    finite keeps ``previous``.
    """
    out = np.empty(command.size)
    for i in range(command.size):
        p = previous[i]
        c = command[i] if math.isfinite(command[i]) else p
        largest = rate_limit[i] * period
        step = min(max(c - p, -largest), largest)
        out[i] = min(max(p + step, -torque_limit[i]), torque_limit[i])
    return out


@compiled
def fault_kind(command, torque_limit, fault_ratio, positions, lower, upper, joint_margin, position,
               offset, amplitude, frequency, phase, t, box_margin):
    """The first of the monitor's checks that a sample breaks (:data:`TORQUE_FAULT`, …) or :data:`NO_FAULT`.

    The command non-finite or beyond ``fault_ratio × torque_limit``; a joint nearer than
    ``joint_margin`` to a limit; the task position non-finite or beyond
    ``k_c(t) = offset + amplitude sin(frequency t + phase)`` by more than ``box_margin``.
    """
    for i in range(command.size):
        if not math.isfinite(command[i]) or abs(command[i]) - fault_ratio * torque_limit[i] > 0.0:
            return TORQUE_FAULT
    for i in range(positions.size):
        if min(positions[i] - lower[i], upper[i] - positions[i]) < joint_margin:
            return JOINT_FAULT
    for i in range(position.size):
        h = abs(position[i]) - (offset[i] + amplitude[i] * math.sin(frequency[i] * t + phase[i]))
        if not math.isfinite(h) or h > box_margin:
            return BOX_FAULT
    return NO_FAULT
