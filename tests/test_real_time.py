"""The driver's real-time settings for a motion, each undone at its end."""

import gc
import logging
import os
import resource

import pytest

from safeadmit_drake.drivers.real_time import collector_held, memory_locked, scheduling_kept, thread_pinned


def _locked_kib():
    with open("/proc/self/status") as status:
        return next(int(line.split()[1]) for line in status if line.startswith("VmLck:"))


def test_the_collector_is_off_during_the_motion_and_on_again_after():
    assert gc.isenabled()
    with collector_held():
        assert not gc.isenabled() and gc.get_freeze_count() > 0
    assert gc.isenabled() and gc.get_freeze_count() == 0


def test_the_memory_is_locked_during_the_motion_or_a_warning_says_why(caplog):
    before = _locked_kib()
    with caplog.at_level(logging.WARNING, logger="safeadmit_drake"), memory_locked() as locked:
        during = _locked_kib()
    if locked:
        assert during > before + 10_000  # the interpreter, numpy and Drake: tens of MB at least
    else:
        assert resource.getrlimit(resource.RLIMIT_MEMLOCK)[0] != resource.RLIM_INFINITY
        assert "the driver's memory is not locked (mlockall:" in caplog.text
    assert _locked_kib() == before


def test_the_thread_is_pinned_to_one_cpu_during_the_motion():
    allowed = os.sched_getaffinity(0)
    with thread_pinned() as cpu:
        if cpu is not None:
            assert os.sched_getaffinity(0) == {cpu} and cpu in allowed
    assert os.sched_getaffinity(0) == allowed


@pytest.mark.skipif(os.geteuid() != 0, reason="raising a thread to SCHED_FIFO needs the privilege")
def test_the_threads_scheduling_is_restored_after_the_motion():
    policy, parameters = os.sched_getscheduler(0), os.sched_getparam(0)
    with scheduling_kept():
        os.sched_setscheduler(0, os.SCHED_FIFO, os.sched_param(10))  # what libfranka does
    assert (os.sched_getscheduler(0), os.sched_getparam(0)) == (policy, parameters)
