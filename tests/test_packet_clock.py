"""The FR3's account of the commands answering its packets: in time, late, missing, and 20 in a row."""

import pytest

from safeadmit_drake.drivers.packet_clock import IN_A_ROW, PacketClock

PERIOD = 1e-3


def _sent(k):
    """When packet k went (s): 0.1 ms into the k-th millisecond."""
    return k * PERIOD + 0.1e-3


def _clock_of(answers, packets=10):
    """A clock whose packet k went at ``_sent(k)``, answered at ``answers[k]`` (s; absent: never).

    Each millisecond the commands arrived since the last are received and the packets settled,
    then the next packet goes (as the stand-in steps); the steps at which the reflex was due.
    """
    clock = PacketClock(PERIOD)
    reflexes = []
    for k in range(packets + 3):
        for j, at in answers.items():
            if (k - 1) * PERIOD < at <= k * PERIOD:
                clock.answered(j, at)
        if clock.settle(k * PERIOD):
            reflexes.append(k)
        if k < packets:
            clock.sent(k, _sent(k))
    return clock, reflexes


@pytest.mark.parametrize(
    "answers, late, missing",
    [
        ({k: _sent(k) + 0.2e-3 for k in range(10)}, 0, 0),
        ({k: _sent(k) + PERIOD for k in range(10)}, 0, 0),  # at the deadline: in time
        ({**{k: _sent(k) + 0.2e-3 for k in range(10)}, 3: _sent(3) + 3.5e-3}, 1, 0),  # 2.5 ms late
        ({k: _sent(k) + 0.2e-3 for k in range(10) if k not in (4, 5)}, 0, 2),  # two never answered
    ],
)
def test_each_packet_is_answered_in_time_late_or_never(answers, late, missing):
    clock, reflexes = _clock_of(answers)
    counts = clock.end()
    assert counts == {"cycles": 10, "late_commands": late, "missing_commands": missing,
                      "first_packet": 0, "last_packet": 9}
    assert reflexes == []


def test_twenty_packets_in_a_row_without_a_command_in_time_make_the_reflex_due_once_they_are_overdue():
    # Answered in time up to packet 4, then never: packets 5 to 24 are the 20; the 20th is overdue
    # (its deadline 25.1 ms) at the settling of 26 ms, and not before.
    clock, reflexes = _clock_of({k: _sent(k) + 0.2e-3 for k in range(5)}, packets=40)
    assert reflexes[0] == 5 + IN_A_ROW + 1
    assert clock.end()["missing_commands"] == 40 - 5


def test_a_command_in_time_breaks_the_row():
    # 19 packets without a command in time, one in time, 19 more: no reflex.
    _, reflexes = _clock_of({k: _sent(k) + 0.2e-3 for k in (0, 20)}, packets=40)
    assert reflexes == []
    # Late commands count in the row as missing ones do: packet 19, the 20th, overdue at 21 ms.
    clock, reflexes = _clock_of({k: _sent(k) + 2.5e-3 for k in range(30)}, packets=30)
    assert reflexes[0] == IN_A_ROW + 1
    assert clock.end() == {"cycles": 30, "late_commands": 30, "missing_commands": 0,
                           "first_packet": 0, "last_packet": 29}


def test_commands_of_no_packet_of_the_motion_are_ignored_and_a_late_one_counts_once():
    clock = PacketClock(PERIOD)
    clock.answered(41, 0.0)  # the hold's, answering a packet sent before the motion
    clock.sent(42, 0.0)
    assert not clock.settle(2e-3)  # overdue
    clock.answered(42, 2.5e-3)
    clock.answered(42, 2.6e-3)
    assert clock.end() == {"cycles": 1, "late_commands": 1, "missing_commands": 0,
                           "first_packet": 42, "last_packet": 42}


def test_a_motion_without_packets_has_no_first_or_last():
    counts = PacketClock(PERIOD).end()
    assert counts["cycles"] == 0 and counts["first_packet"] is None and counts["last_packet"] is None
