"""The FR3's account of the commands answering its state packets: in time, late, missing, and the reflex.

The robot sends a state packet every millisecond and expects the command answering it (the
command carries the packet's message id) before its next cycle; 20 packets in a row without a
command in time stop the motion with the reflex ``communication_constraints_violation``
(Franka's and Polymetis' troubleshooting pages). :class:`PacketClock` keeps that account for
one motion of the real-time stand-in (:mod:`safeadmit_drake.drivers.stand_in`). A packet's
command is

- *in time* when it arrives within one period of the packet's sending;
- *late* when it arrives after that, before the motion ended (by the client or the reflex);
- *missing* when it never arrives: libfranka's ``readOnce`` takes the newest packet waiting,
  so a client whose cycle outlasts a period never answers the packets sent meanwhile.
"""

import collections
import math

REFLEX = "communication_constraints_violation"
"""The reflex of too many packets in a row without a command in time (libfranka's error name)."""

REFLEX_ERROR_INDEX = 25
"""``Error::kCommunicationConstraintsViolation``'s place among the 41 error flags of a state packet."""

IN_A_ROW = 20
"""The packets in a row without a command in time that stop the motion."""


class PacketClock:
    """The commands answering one motion's state packets, settled as the robot's clock runs.

    Times are in seconds of one clock (the stand-in's: the kernel's arrival stamps, the
    wall clock's ``time.time()`` for the packets sent).

    Parameters
    ----------
    period : float
        The robot's cycle (s): a packet's command is in time within ``period`` of its sending.
    in_a_row : int
        The packets in a row without a command in time that make the reflex due.
    """

    def __init__(self, period, in_a_row=IN_A_ROW):
        self.period = period
        self.in_a_row = in_a_row
        self.cycles = 0
        self.first = None  # the message ids of the motion's first and last packets
        self.last = None
        self.late = 0
        self.missing = 0
        self._due = collections.OrderedDict()  # message id -> deadline, the packets not settled yet
        self._arrived = {}  # message id -> arrival, of packets in _due
        self._overdue = set()  # settled without a command in time, none arrived since
        self._streak = 0

    def sent(self, message_id, at):
        """Packet ``message_id`` was sent at ``at``."""
        self.cycles += 1
        self.first = message_id if self.first is None else self.first
        self.last = message_id
        self._due[message_id] = at + self.period

    def answered(self, message_id, at):
        """A command answering packet ``message_id`` arrived at ``at`` (others ignored)."""
        if message_id in self._due:
            self._arrived.setdefault(message_id, at)
        elif message_id in self._overdue:
            self._overdue.remove(message_id)
            self.late += 1

    def settle(self, now):
        """Settle, oldest first, the packets answered or overdue at ``now``; whether the reflex is due."""
        due = False
        while self._due:
            message_id, deadline = next(iter(self._due.items()))
            arrival = self._arrived.pop(message_id, None)
            if arrival is None and deadline > now:
                break
            del self._due[message_id]
            in_time = arrival is not None and arrival <= deadline
            if arrival is None:
                self._overdue.add(message_id)
            elif not in_time:
                self.late += 1
            self._streak = 0 if in_time else self._streak + 1
            due = due or self._streak >= self.in_a_row
        return due

    def end(self):
        """The motion's end: the commands received count, every packet unanswered is missing; the counts.

        Returns
        -------
        dict
            ``cycles``, ``late_commands`` and ``missing_commands``; ``first_packet`` and
            ``last_packet``, the message ids of the motion's first and last packets (None
            without a packet), which tell a client's reads within the motion from those before
            its first command and after its last.
        """
        self.settle(math.inf)  # every packet not settled: answered, in time or late, or overdue
        self.missing += len(self._overdue)
        self._overdue.clear()
        return {"cycles": self.cycles, "late_commands": self.late, "missing_commands": self.missing,
                "first_packet": self.first, "last_packet": self.last}
