"""Why a cycle of the driver took long: the controller's work, or the machine's.

A cycle's wall time is the time its thread ran, plus the time it waited, runnable, for a CPU
that other processes held (the kernel's run queue), plus the time it was neither: blocked on
its memory being paged back in (a major page fault), or its virtual CPU taken by the
hypervisor. Linux counts the first exactly in the thread's CPU clock (``time.thread_time``;
``schedstat``'s run time is brought up to date only at a tick or a switch), the second per
thread in ``/proc/thread-self/schedstat`` (nanoseconds, brought up to date when the thread is
given a CPU again; a read costs under a microsecond), and the page faults and involuntary
context switches in ``getrusage(RUSAGE_THREAD)``; a :class:`UsageReader` reads both at the start of
every cycle, and :func:`stall_cause` tells a stalled cycle's cause from two readings.
"""

import os
import resource
import time
from typing import NamedTuple

_SCHEDSTAT = "/proc/thread-self/schedstat"


class ThreadUsage(NamedTuple):
    """The calling thread's counters at one instant (times in s)."""

    ran: float
    waited: float
    major_faults: int
    preempted: int


class UsageReader:
    """``read()``: the :class:`ThreadUsage` of the thread that made the reader (``waited`` 0 where the
    kernel keeps no schedstat); ``close()`` when done."""

    def __init__(self):
        try:
            self._fd = os.open(_SCHEDSTAT, os.O_RDONLY)
        except OSError:
            self._fd = None

    def read(self):
        usage = resource.getrusage(resource.RUSAGE_THREAD)
        waited = 0.0 if self._fd is None else int(os.pread(self._fd, 64, 0).split()[1]) * 1e-9
        return ThreadUsage(time.thread_time(), waited, usage.ru_majflt, usage.ru_nivcsw)

    def close(self):
        if self._fd is not None:
            os.close(self._fd)
            self._fd = None


def stall_cause(spent, before, after):
    """What a cycle of ``spent`` s of wall time says of its cause, from readings ``before`` and ``after`` it.

    The controller's work when its thread ran for at least half of it; the machine's when it
    waited for a CPU that other processes held for at least half of it; otherwise its thread
    was blocked: its memory paged back in, a callback that waited (a push, a view), or the
    hypervisor holding the machine's CPU.
    """
    ran, waited = after.ran - before.ran, after.waited - before.waited
    blocked = max(spent - ran - waited, 0.0)
    faults, preempted = after.major_faults - before.major_faults, after.preempted - before.preempted
    seen = (f"the thread ran {1e3 * ran:.3g} ms, waited {1e3 * waited:.3g} ms for a CPU "
            f"({preempted} preemption(s)) and was blocked {1e3 * blocked:.3g} ms "
            f"({faults} major page fault(s))")
    if ran >= 0.5 * spent:
        return f"the controller's work: {seen}"
    if waited >= 0.5 * spent:
        cause = "the machine's, not the controller's: other processes held the CPUs"
    else:
        cause = "not the controller's work: the thread was blocked"
    return f"{cause}; {seen} (docs/robot.md, 'Stalls')"
