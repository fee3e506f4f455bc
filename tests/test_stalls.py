"""The cause of a stalled cycle, from the thread's counters: the controller's work, or the machine's."""

import time

import pytest

from safeadmit_drake.drivers.stalls import ThreadUsage, UsageReader, stall_cause


def _timed(work):
    reader = UsageReader()
    try:
        before, start = reader.read(), time.perf_counter()
        work()
        spent = time.perf_counter() - start
        return spent, before, reader.read()
    finally:
        reader.close()


def _spin(seconds):
    end = time.perf_counter() + seconds
    while time.perf_counter() < end:
        pass


def test_a_cycle_that_computed_all_along_is_the_controllers_work():
    spent, before, after = _timed(lambda: _spin(0.05))
    cause = stall_cause(spent, before, after)
    assert cause.startswith("the controller's work: the thread ran")
    assert after.ran - before.ran == pytest.approx(spent, rel=0.5)


def test_the_time_a_short_cycle_ran_is_counted_to_the_microsecond_not_by_the_tick():
    spent, before, after = _timed(lambda: _spin(0.0005))  # well within one scheduler tick
    assert after.ran - before.ran == pytest.approx(spent, rel=0.5)


def test_a_cycle_whose_thread_slept_was_blocked():
    spent, before, after = _timed(lambda: time.sleep(0.05))
    cause = stall_cause(spent, before, after)
    assert cause.startswith("not the controller's work: the thread was blocked; the thread ran")
    assert "docs/robot.md" in cause and after.ran - before.ran < 0.01


def test_the_cause_names_the_wait_for_a_cpu_and_the_page_faults():
    before = ThreadUsage(ran=1.0, waited=2.0, major_faults=5, preempted=10)
    after = ThreadUsage(ran=1.0002, waited=2.09, major_faults=7, preempted=13)
    cause = stall_cause(0.1024, before, after)
    assert cause == (
        "the machine's, not the controller's: other processes held the CPUs; the thread ran 0.2 ms, "
        "waited 90 ms for a CPU (3 preemption(s)) and was blocked 12.2 ms (2 major page fault(s)) "
        "(docs/robot.md, 'Stalls')"
    )
