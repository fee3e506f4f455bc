"""The real-time stand-in keeps the robot's clock: late and missing commands counted, 20 in a row a reflex."""

import contextlib
import gc
import importlib.util
import json
import os
import re
import time

import numpy as np
import pytest

from safeadmit_drake.cli import main
from safeadmit_drake.scenario.load import dump_scenario, load_scenario

if importlib.util.find_spec("pylibfranka") is None or importlib.util.find_spec("franky_sim") is None:
    pytest.skip("needs the franka extra (pylibfranka, franky-sim)", allow_module_level=True)

import pylibfranka  # noqa: E402

from safeadmit_drake.diagrams.controller_cycle import ControllerCycle  # noqa: E402
from safeadmit_drake.drivers.franka import REFLEX, FrankaDriver  # noqa: E402
from safeadmit_drake.drivers.packet_clock import IN_A_ROW  # noqa: E402
from safeadmit_drake.drivers.stand_in import StandIn  # noqa: E402

PERIOD = 1e-3
PACKETS = 1000
DELAY = 3e-3
"""A slow client's sleep in some cycles: three periods, so that the answer is late and the packets
sent meanwhile are skipped, on any machine."""
SLOW = range(100, PACKETS, 200)
STALL_AT = 0.2
STALL = 0.06
"""The driver's stall (s of wall time) in its cycle at ``STALL_AT``: 60 packets unanswered, three
times the 20 that stop the motion."""


@pytest.fixture(scope="module")
def stand_in(tmp_path_factory):
    """One real-time stand-in of fr3-box, serving one motion after another."""
    scenario = load_scenario("fr3-box", overrides=["driver=!FrankaArm {}"])
    path = tmp_path_factory.mktemp("stand-in") / "scenario.yaml"
    path.write_text(dump_scenario(scenario))
    with StandIn(path, FrankaDriver(scenario).built.initial_positions, realtime=True) as stand:
        yield stand


@contextlib.contextmanager
def _real_time():
    """The client's thread as a real-time one's: no garbage collection (a pause of milliseconds in a
    test process full of objects); libfranka raises it to SCHED_FIFO where it may, restored after."""
    policy, parameters = os.sched_getscheduler(0), os.sched_getparam(0)
    gc.disable()
    try:
        yield
    finally:
        gc.enable()
        os.sched_setscheduler(0, policy, parameters)


def _answer(hostname, slow=(), delay=0.0):
    """A libfranka client's motion of :data:`PACKETS` commands of no torque, sleeping ``delay`` in the
    cycles ``slow`` before it answers; the message ids of the packets it read after its first command."""
    read = np.zeros(PACKETS - 1, dtype=int)
    torques = pylibfranka.Torques([0.0] * 7)
    with _real_time():
        robot = pylibfranka.Robot(hostname, pylibfranka.RealtimeConfig.kIgnore)
        control = robot.start_torque_control()
        control.readOnce()
        for k in range(PACKETS - 1):
            if k in slow:
                time.sleep(delay)
            control.writeOnce(torques)
            read[k] = round(control.readOnce()[0].time.to_sec() / PERIOD)
        torques.motion_finished = True
        control.writeOnce(torques)
        del control, robot
    return read


def _skipped(read):
    return int(np.sum(np.diff(read) - 1))


def _within(read, counts):
    """The packets of the motion the client did not read up to its last read, and those after it.

    The client's first command races with the next packet, so that its first read may be of a
    packet sent before the motion; libfranka answers the packets after its last read itself, in
    its loop that ends the motion.
    """
    first, last = counts["first_packet"], counts["last_packet"]
    assert counts["cycles"] == last - first + 1  # every packet sent during the motion counted
    within = read[read >= first]
    assert within.size >= read.size - 1 and within[-1] <= last
    return int(within[-1] - first + 1 - within.size), int(last - within[-1])


LATE_SHARE = 0.05
"""The share of late commands a client answering at once may have: the kernel may hold off a
Python client for a millisecond on a machine running other work (measured here: 0 to 21 in
1,000, 21 with the test suite running beside); the robot stops the motion only after 20 in a
row, which the test asserts does not happen. The clock's accounting of late commands is tested
exactly, on a clock of its own, in test_packet_clock.py."""


def test_a_client_that_answers_at_once_has_no_missing_command_and_few_late(stand_in):
    read = _answer(stand_in.hostname)
    counts = stand_in.motion_counts()
    unread, _ = _within(read, counts)
    assert _skipped(read) == 0 and unread == 0
    # Every packet answered: those the client read, and those after its last that libfranka's
    # loop ending the motion answered.
    assert counts["missing_commands"] == 0 and counts["reflexes"] == 0
    assert counts["late_commands"] <= LATE_SHARE * counts["cycles"]


def test_a_client_sleeping_three_periods_in_some_cycles_is_late_there_and_skips_the_packets_sent_meanwhile(
    stand_in,
):
    read = _answer(stand_in.hostname, SLOW, DELAY)
    counts = stand_in.motion_counts()
    unread, after_last_read = _within(read, counts)
    # Each slow cycle's answer comes 3 ms after its packet: late. libfranka then reads the newest
    # packet; those it skipped are never answered: missing, as may be those sent after its last read.
    assert counts["late_commands"] >= len(SLOW)
    assert unread <= counts["missing_commands"] <= unread + after_last_read
    # About DELAY / PERIOD packets go during each sleep, fewer only where the stand-in itself ran late.
    assert unread >= len(SLOW) - counts["overruns"]
    assert counts["reflexes"] == 0  # 3 or 4 packets in a row without a command in time, not 20


def _stall_at(monkeypatch, at, stall):
    step = ControllerCycle.step  # the driver's cycle

    def stalled(self, t, q, dq):
        if abs(t - at) < 0.5 * PERIOD:
            time.sleep(stall)
        return step(self, t, q, dq)

    monkeypatch.setattr(ControllerCycle, "step", stalled)


def test_a_driver_that_stalls_for_more_than_twenty_packets_is_stopped_by_the_reflex(tmp_path, monkeypatch,
                                                                                    capsys):
    _stall_at(monkeypatch, STALL_AT, STALL)
    out = tmp_path / "out"
    # The stall is not the driver's watchdog's to stop, nor a slow cycle of a loaded machine
    # (a packet skipped): it lets up to 19 go by, as the robot does.
    argv = ["drive", "fr3-box", "--stand-in", "--realtime", "--duration", "0.5", "--out", str(out),
            "--set", "driver.max_cycle_time=1.0", "--set", f"driver.max_missed_packets={IN_A_ROW - 1}"]
    status = main(argv)
    captured = capsys.readouterr()
    assert status == 1
    assert "on the robot's clock" in captured.out
    run = json.loads((out / "summary.json").read_text())["runs"]["proposed"]
    assert run["status"] == "failed" and run["verdict"] == "inconclusive"
    # libfranka's readOnce after the stall raises the reflex; the driver names it, and its time of
    # robot time, which the stand-in gives: 20 to 21 packets after the last command in time (give
    # or take the packet by which the two count robot time apart), before the driver's next cycle.
    libfranka = re.escape('libfranka: Move command aborted: motion aborted by reflex! '
                          '["communication_constraints_violation"]')
    pattern = (rf"{REFLEX}: communication_constraints_violation: the robot stopped the motion at t = (\S+) s "
               rf"\(ControlException: {libfranka}\)")
    found = re.fullmatch(pattern, run["failure"].removesuffix(f" (at t = {run['failure_time']:.6g} s)"))
    assert found, run["failure"]
    assert f"the motion was ended: {run['failure']}" in captured.err
    reflex = float(found.group(1))
    assert run["failure_time"] <= STALL_AT + 1e-9  # the driver's last cycle
    assert run["failure_time"] + (IN_A_ROW - 1) * PERIOD <= reflex <= run["failure_time"] + STALL
    # The stand-in's counts on the run's line: 20 packets in a row unanswered, none before the reflex.
    counted = r"stand-in: (\d+) packets, commands late (\d+), missing (\d+), reflexes 1 "
    found = re.search(counted, captured.out)
    assert found, captured.out
    cycles, late, missing = (int(n) for n in found.groups())
    assert missing >= IN_A_ROW and cycles >= round(run["failure_time"] / PERIOD) + IN_A_ROW
    pid = int(re.search(r"\(process (\d+)\)", captured.out).group(1))
    with pytest.raises(ProcessLookupError):
        os.kill(pid, 0)  # the stand-in was stopped


def test_realtime_is_the_stand_ins_clock_and_is_refused_for_a_robot(capsys):
    assert main(["drive", "fr3-box", "--robot", "10.11.12.13", "--realtime"]) == 2
    assert "safeadmit: error: --realtime: is the stand-in's clock: pass --stand-in" in capsys.readouterr().err
