"""The real-time stand-in's clock: franky-sim's FR3 stepped at 1 kHz of wall time, its commands timed.

:class:`RealtimeClock` attaches to franky-sim's robot server (``FrankaRobotServer``, private
state of franky-sim 1.0.4) and keeps, for each motion, the FR3's account of the commands
answering its state packets (:class:`~safeadmit_drake.drivers.packet_clock.PacketClock`):

- each command's arrival is the kernel's time stamp of its datagram (Linux's
  ``SO_TIMESTAMPNS``), so that the stand-in's own scheduling does not make a command late;
- the motion's packets are counted from its first command (the driver's hold) to its end;
- 20 packets in a row without a command in time stop the motion as the FR3's reflex does: the
  ``Move`` command is answered ``kReflexAborted`` and the packets from then on show the robot in
  reflex mode with ``communication_constraints_violation`` among its last motion's errors,
  until the next motion; libfranka's ``readOnce`` then raises the ``ControlException``
  ``libfranka: Move command aborted: motion aborted by reflex! ["communication_constraints_violation"]``.

The steps follow a tick of one period; a step begun more than a period after its tick (the
stand-in itself descheduled or slow) moves the tick to now, and is counted as an overrun: no
burst of packets makes up for it. The clock raises its thread to the highest real-time
priority (``SCHED_FIFO``) where the system allows, as libfranka raises its client's: a client
at that priority on the stand-in's core would otherwise hold it off for its whole cycle.
"""

import contextlib
import os
import socket
import struct
import time

from safeadmit_drake.drivers.packet_clock import IN_A_ROW, REFLEX, REFLEX_ERROR_INDEX, PacketClock

SO_TIMESTAMPNS = 35
"""Linux's socket option, and control message, of a datagram's arrival time (``struct timespec``)."""

TIMESPEC = struct.Struct("@ll")
"""``struct timespec``: seconds and nanoseconds."""


class _StampedReceiver:
    """franky-sim's receiver of UDP commands (``receive(size)``), telling ``noted(message_id, arrival)``."""

    def __init__(self, sock, noted):
        sock.setsockopt(socket.SOL_SOCKET, SO_TIMESTAMPNS, 1)
        self._sock = sock
        self._noted = noted

    def receive(self, expected_size):
        try:
            data, ancillary, _, _ = self._sock.recvmsg(65536, socket.CMSG_SPACE(TIMESPEC.size))
        except BlockingIOError:
            return None
        seconds, nanoseconds = TIMESPEC.unpack(ancillary[0][2][: TIMESPEC.size])
        self._noted(struct.unpack_from("<Q", data)[0], seconds + 1e-9 * nanoseconds)
        return data[:expected_size]


class RealtimeClock:
    """The FR3's clock on franky-sim's robot server ``server`` (see the module docstring).

    Parameters
    ----------
    server : franky_sim.franka_robot_server.FrankaRobotServer
    period : float
        The robot's cycle (s).
    """

    def __init__(self, server, period):
        from franky_sim.franka_robot_protocol import RobotMode

        self._server = server
        self.period = period
        self._motion = None  # the PacketClock of the motion under way
        self._reflexed = False  # the packets show the reflex, until the next motion
        self._overruns = 0
        with contextlib.suppress(PermissionError):
            highest = os.sched_get_priority_max(os.SCHED_FIFO)
            os.sched_setscheduler(0, os.SCHED_FIFO, os.sched_param(highest))
        self._tick = time.perf_counter()
        setup = server._setup_udp_connection
        reflex_reason = tuple(index == REFLEX_ERROR_INDEX for index in range(41))

        def setup_stamped(port):
            setup(port)
            sock = server._FrankaServer__udp_socket
            server._FrankaServer__udp_receiver = _StampedReceiver(sock, self._answered)

        def state_bytes():
            state = server.robot_state
            if self._reflexed and server.current_motion_id:
                self._reflexed = False  # a new motion
            if self._reflexed:
                state = state.replace(robot_mode=RobotMode.kReflex, reflex_reason=reflex_reason)
            return state.pack_state()

        server._setup_udp_connection = setup_stamped
        server._get_state_bytes = state_bytes

    def _answered(self, message_id, arrival):
        if self._motion is not None:
            self._motion.answered(message_id, arrival)

    def begin(self):
        """A motion begins (its first command was received)."""
        self._motion = PacketClock(self.period, IN_A_ROW)
        self._overruns = 0

    @property
    def in_motion(self):
        return self._motion is not None

    def sent(self):
        """The state packet just sent, counted when a motion is under way."""
        if self._motion is not None:
            self._motion.sent(self._server._FrankaServer__message_id - 1, time.time())

    def reflex_due(self):
        """Whether 20 packets in a row went without a command in time (the packets settled until now)."""
        return self._motion is not None and self._motion.settle(time.time())

    def reflex(self, t):
        """Stop the motion with the FR3's reflex at robot time ``t``; the motion's counts (:meth:`end`)."""
        from franky_sim.franka_robot_protocol import MoveStatus, RobotCommand
        from franky_sim.franka_server import BaseCommand

        server = self._server
        BaseCommand.send_response(server._tcp_socket, RobotCommand.kMove, server.current_motion_id,
                                  MoveStatus.kReflexAborted)
        server.stop_motion(send_preemption_signal=False)
        server.reset_current_motion_id()
        self._reflexed = True
        return {**self.end(), "reflexes": 1, "reflex": REFLEX, "reflex_time_s": t}

    def end(self):
        """The motion's end; its counts (``cycles``, ``late_commands``, ``missing_commands``, …)."""
        counts = {**self._motion.end(), "reflexes": 0, "overruns": self._overruns}
        self._motion = None
        return counts

    def wait(self):
        """Sleep until the next tick (see the module docstring)."""
        self._tick += self.period
        left = self._tick - time.perf_counter()
        if left < -self.period:
            self._tick = time.perf_counter()
            self._overruns += self._motion is not None
        elif left > 0:
            time.sleep(left)
