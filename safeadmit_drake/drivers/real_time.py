"""What a driver's process does for the motion's real time: no garbage collection, memory locked, one CPU.

- :func:`collector_held`: the cyclic garbage collector frozen and off during the motion (a
  collection of the objects a run makes takes milliseconds);
- :func:`memory_locked`: the process's pages locked in memory (``mlockall``), so that no cycle
  waits for its code or data to be paged back in (a machine that drops its page cache, or
  swaps);
- :func:`thread_pinned`: the calling thread on one CPU, the last it may run on, so that it is
  not migrated between CPUs mid-motion;
- :func:`scheduling_kept`: the calling thread's scheduling policy and priority restored at the
  end (libfranka raises them for the motion).

Each undoes itself on exit, so that the process (a test suite, a notebook) goes on as it was;
locking and pinning say in one warning (the ``safeadmit_drake`` logger) when the system does
not allow them (``memlock`` limits, a container's CPU set) and the motion goes on.
"""

import contextlib
import ctypes
import ctypes.util
import gc
import logging
import os

_LOG = logging.getLogger("safeadmit_drake")
_MCL_CURRENT, _MCL_FUTURE = 1, 2


@contextlib.contextmanager
def collector_held():
    """The cyclic garbage collector kept out of the motion: the objects so far frozen, collection off."""
    enabled = gc.isenabled()
    gc.freeze()
    gc.disable()
    try:
        yield
    finally:
        gc.unfreeze()
        if enabled:
            gc.enable()


@contextlib.contextmanager
def memory_locked():
    """The process's current and future pages locked in memory; yields whether they are."""
    libc = ctypes.CDLL(ctypes.util.find_library("c"), use_errno=True)
    locked = libc.mlockall(_MCL_CURRENT | _MCL_FUTURE) == 0
    if not locked:
        _LOG.warning("the driver's memory is not locked (mlockall: %s): raise the memlock limit "
                     "(docs/robot.md, 'Stalls')", os.strerror(ctypes.get_errno()))
    try:
        yield locked
    finally:
        if locked:
            libc.munlockall()


@contextlib.contextmanager
def thread_pinned():
    """The calling thread on the last CPU it may run on; yields that CPU (None where it may not be pinned)."""
    allowed = os.sched_getaffinity(0)
    cpu = max(allowed)
    try:
        os.sched_setaffinity(0, {cpu})
    except OSError as error:
        _LOG.warning("the driver's thread is not pinned to a CPU (%s)", error.strerror)
        cpu = None
    try:
        yield cpu
    finally:
        if cpu is not None:
            os.sched_setaffinity(0, allowed)


@contextlib.contextmanager
def scheduling_kept():
    """Restore the calling thread's scheduling policy and priority on exit."""
    policy, parameters = os.sched_getscheduler(0), os.sched_getparam(0)
    try:
        yield
    finally:
        if (os.sched_getscheduler(0), os.sched_getparam(0)) != (policy, parameters):
            os.sched_setscheduler(0, policy, parameters)
