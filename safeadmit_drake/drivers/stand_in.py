"""The FR3's stand-in: franky-sim's MuJoCo FR3 behind the Franka protocol, in lockstep or real time.

``python -m safeadmit_drake.drivers.stand_in SCENARIO.yaml --hostnames 127.a.b.c …`` serves one FR3 of
``franky-sim`` (MuJoCo physics; libfranka ≥ 0.18 clients connect to it as to the robot) on the
first loopback address it can bind, and prints ``ready HOST PUSH_PORT`` once it listens
(``unavailable MESSAGE`` and exit status 2 when every address given is in use). SIGINT, SIGTERM
and SIGHUP stop it quietly (status 0), as does the end of the process ``--parent``.
:class:`StandIn` starts it as a child process in a session of its own, so that a terminal's
Ctrl-C or hang-up reaches only the driver, which ends its motion first, and stops it by its
process id.

Differences from ``franky-sim -s mujoco`` (its :class:`~franky_sim.SimulationServer` loop):

- **Lockstep in torque control** (the default). Once the client's first torque command of a
  motion arrives, each simulator step waits for the command answering the last state sent, so
  the client's robot time advances 1 ms per packet however long its cycle takes (franky-sim's
  own loop steps on at 1 kHz and the client would see gaps). Before that, and between motions,
  it runs at 1 kHz of wall time, holding the arm as franky-sim does.
- **Or the robot's clock** (``--realtime``): 1 kHz of wall time throughout, the last command
  held, late commands treated as the FR3 does (:mod:`~safeadmit_drake.drivers.stand_in_clock`);
  at the end of each motion it prints ``motion {JSON}``, its counts (:meth:`StandIn.motion_counts`).
- **The human's force.** The first command of a motion is the driver's hold
  (:mod:`safeadmit_drake.drivers.franka`); from the second on, the scenario's force and the
  pushes received on the UDP port ``PUSH_PORT`` (:mod:`~safeadmit_drake.drivers.stand_in_force`)
  push the hand, at the driver's robot time ``t_k = k × 1 ms`` counted from the packet
  answering the hold.
- **Its start.** The arm starts at ``--initial-positions`` (the scenario's q0).
- **Its joints** (``--joints``): ``scenario`` (the default) gives MuJoCo's seven arm joints the
  friction and damping of the scenario's model, as Drake simulates it: the URDF's viscous
  damping and no Coulomb friction (``frictionloss``), which Drake's ``MultibodyPlant``
  ignores; ``franky-sim`` keeps franky-sim's friction of 0.25 to 1.14 N m and damping of
  0.21 N m s, nearer a real arm's, whose friction holds a hand pushed by a few newtons still.
  Either way the joints keep franky-sim's rotor inertia (``armature``, 0.074 to 0.195 kg m²),
  which the scenario's model lacks: without it franky-sim's holding gains are unstable at
  its 1 ms step.
- **Faults to test a driver's watchdog**: ``--skip-state-at T`` steps twice and counts the
  state between as sent without sending it (a lost packet: libfranka's time stamp is the
  message id, so the client sees 2 ms pass), ``--silent-at T`` stops sending states and
  answering (a connection lost) at robot time ``T``.

It reads franky-sim's servers' private state (the control mode, the UDP socket, the message
id): written for franky-sim 1.0.4.
"""

import argparse
import contextlib
import json
import os
import random
import select
import signal
import socket
import struct
import subprocess
import sys
import time

import numpy as np

from safeadmit_drake.drivers.stand_in_force import HandForce

MOTION = "motion"
"""The first word of the real-time stand-in's line at the end of a motion, its counts in JSON after it."""

READY = "ready"
"""The first word of the line the stand-in prints once it listens."""

UNAVAILABLE = "unavailable"
"""The first word of the line the stand-in prints when it can bind none of its addresses."""

COMMAND_PORT = 1337
"""The TCP port of the Franka protocol's commands (libfranka's ``kCommandPort``), which the stand-in binds."""

STOPPING_SIGNALS = (signal.SIGINT, signal.SIGTERM, signal.SIGHUP)
"""The signals that stop the stand-in process quietly."""

CANCEL_POLL_S = 0.05
"""How often :class:`StandIn` looks at ``cancelled()`` while the stand-in starts, in seconds."""

JOINTS = ("scenario", "franky-sim")
"""The values of ``--joints``: the scenario model's joint dynamics, or franky-sim's."""

STEP = 1e-3
"""The simulator's step and the robot's packet period (s)."""

MOTION_COUNTS_TIMEOUT = 2.0
"""How long :meth:`StandIn.motion_counts` waits for the real-time stand-in's line of a motion, in seconds."""


class StandInError(RuntimeError):
    """The stand-in did not start."""


class AddressInUse(StandInError):
    """The stand-in found every address it was given in use."""


class StandInCancelled(StandInError):
    """The stand-in's start was cancelled (``cancelled()`` became true) before it was ready."""


def address_in_use(hostname):
    """Whether ``hostname``'s command port (:data:`COMMAND_PORT`) is taken, bound as the stand-in binds it."""
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as probe:
        probe.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)  # as franky-sim's server
        try:
            probe.bind((hostname, COMMAND_PORT))
        except OSError:
            return True
    return False


def free_loopback_hostnames(count=64, rng=None):
    """``count`` random loopback addresses ``127.a.b.c`` (none of ``127.0.0.x``) to try in turn."""
    rng = rng or random.SystemRandom()
    return [f"127.{rng.randrange(1, 255)}.{rng.randrange(256)}.{rng.randrange(1, 255)}" for _ in range(count)]


def gravity_phantom_force(built):
    """The force the observer reads on the stand-in's arm at rest at q0, from the gravity models alone.

    franky-sim compensates its MuJoCo arm for gravity with its own Pinocchio model, so an
    arm commanded the controller's gravity torque is left with ``r = g_pin − g_mujoco``, which
    the controller's observer turns into ``f̂ = J̄ᵀ r``
    (:func:`~safeadmit_drake.laws.momentum_observer.task_force_estimate`).

    Parameters
    ----------
    built : ControllerDiagram
        The controller diagram (its initial positions and model of the arm).

    Returns
    -------
    ndarray, shape (m,)
    """
    import mujoco
    import pinocchio
    from franky_sim.mujoco_simulator import MujocoSimulator

    from safeadmit_drake.laws.momentum_observer import task_force_estimate

    q0 = np.asarray(built.initial_positions, dtype=float)
    sim = MujocoSimulator()
    sim.init()
    robot = sim.add_robot(initial_q=tuple(q0))
    sim.start()
    try:
        data = sim.data
        data.qpos[robot._qpos_addrs] = q0
        data.qvel[:] = 0.0
        mujoco.mj_forward(sim.model, data)
        g_mujoco = data.qfrc_bias[robot._dof_addrs].copy()
        model = robot._BaseRobot__model
        g_pin = pinocchio.computeGeneralizedGravity(model, model.createData(), q0).copy()
    finally:
        sim.cleanup()
    kin = built.task_model.evaluate(np.concatenate([q0, np.zeros_like(q0)]))
    return task_force_estimate(kin.jacobian, kin.mass_matrix, g_pin - g_mujoco)


class _Server:
    """One FR3 of franky-sim, in lockstep or on the robot's clock (see the module docstring)."""

    def __init__(self, scenario, hostnames, initial_positions, joints="scenario", skip_state_at=None,
                 silent_at=None, realtime=False):
        from franky_sim import SimulationServer
        from franky_sim.mujoco_simulator import MujocoSimulator

        self._sim = MujocoSimulator(enable_visualization=False)
        self._sim.init()
        self._robot = self._sim.add_robot(initial_q=tuple(initial_positions))
        self._server = SimulationServer(self._sim, hostname_candidates=hostnames)
        self._server.init()
        self._rs = self._server.robot_servers[0]
        self._new_command = False
        handle = self._rs._handle_udp_command

        def handle_and_mark(data):
            self._new_command = True
            handle(data)

        self._rs._handle_udp_command = handle_and_mark
        model = self._sim.model
        if joints == "scenario":
            self._use_scenario_joints(scenario, model, initial_positions)
        self._force = HandForce(scenario, model, self._sim.data, self._rs.hostname)
        self._skip_state_at = skip_state_at
        self._silent_at = silent_at
        self._steps = None  # torque-control steps since the motion's first command
        self._clock = None
        if realtime:
            from safeadmit_drake.drivers.stand_in_clock import RealtimeClock

            self._clock = RealtimeClock(self._rs, STEP)

    def _use_scenario_joints(self, scenario, model, initial_positions):
        """The arm's joints with the scenario model's damping and no friction (their armature kept)."""
        from safeadmit_drake.arms import make_arm

        damping = make_arm(scenario).task_model(np.asarray(initial_positions)).joint_damping()
        dofs = self._robot._dof_addrs
        model.dof_frictionloss[dofs] = 0.0
        model.dof_damping[dofs] = damping[: len(dofs)]

    @property
    def hostname(self):
        return self._rs.hostname

    @property
    def push_port(self):
        return self._force.push_port

    def _torque_mode(self):
        from franky_sim.franka_robot_server import ControlMode

        return self._rs._FrankaRobotServer__control_mode == ControlMode.TORQUE

    def _udp_socket(self):
        return self._rs._FrankaServer__udp_socket

    def _report(self, counts):
        print(f"{MOTION} {json.dumps(counts)}", flush=True)

    def serve(self, stopped):
        """Run until ``stopped()`` is true (looked at every step, and every 0.1 s while it waits)."""
        clock = self._clock
        while not stopped():
            start = time.perf_counter()
            self._rs.process_commands()
            if clock is not None and clock.reflex_due():
                self._report(clock.reflex((self._steps - 1) * STEP))
            if not self._torque_mode():
                if clock is not None and clock.in_motion:
                    self._report(clock.end())
                self._steps = None
                self._force.clear()
            elif self._new_command:
                if clock is not None and self._steps is None:
                    clock.begin()
                self._steps = 0 if self._steps is None else self._steps
            elif self._steps is not None and clock is None:  # lockstep: wait for the answer to the last state
                sock = self._udp_socket()
                if sock is not None:
                    select.select([sock], [], [], 0.1)
                continue
            self._new_command = False
            t = None if self._steps is None else (self._steps - 1) * STEP  # the first command: a hold
            if t is not None and self._silent_at is not None and t >= self._silent_at - 1e-9:
                while not stopped():  # alive, listening, never answering
                    time.sleep(0.1)
                return
            if t is not None and t >= 0.0:
                self._force.apply(t)
            self._server.sim.step()
            if t is not None:
                self._steps += 1
                if self._skip_state_at is not None and abs(t - self._skip_state_at) < 0.5 * STEP:
                    self._rs.process_commands()  # the last command again (none new: the client waits)
                    self._force.apply((self._steps - 1) * STEP)
                    self._server.sim.step()
                    self._rs._FrankaServer__message_id += 1  # a state lost: the client sees 2 ms pass
                    self._steps += 1
            self._rs.send_state()
            if clock is not None:
                clock.sent()
                clock.wait()
            elif t is None:
                time.sleep(max(0.0, STEP - (time.perf_counter() - start)))

    def close(self):
        self._server.cleanup()
        self._sim.cleanup()
        self._force.close()


def _parser():
    parser = argparse.ArgumentParser(
        prog="python -m safeadmit_drake.drivers.stand_in", description=__doc__.split("\n")[0]
    )
    parser.add_argument("scenario", help="the scenario's YAML file (its force, disturbance and task axes)")
    parser.add_argument("--hostnames", nargs="+", required=True, help="loopback addresses to try in turn")
    parser.add_argument(
        "--initial-positions", type=lambda text: [float(q) for q in text.split(",")], required=True,
        metavar="Q1,…,Q7",
    )
    parser.add_argument("--joints", choices=JOINTS, default="scenario")
    parser.add_argument("--skip-state-at", type=float, default=None, metavar="T")
    parser.add_argument("--silent-at", type=float, default=None, metavar="T")
    parser.add_argument("--realtime", action="store_true", help="step at 1 kHz of wall time, as the robot")
    parser.add_argument("--parent", type=int, default=None, metavar="PID",
                        help="stop when this process is no longer the stand-in's parent")
    return parser


def main(argv=None):
    """The stand-in: serve until a signal of :data:`STOPPING_SIGNALS` or the parent's end; the exit status."""
    stops = []
    for signum in STOPPING_SIGNALS:
        signal.signal(signum, lambda signum, frame: stops.append(signum))
    args = _parser().parse_args(argv)
    from safeadmit_drake.scenario.load import load_scenario

    def stopped():
        return bool(stops) or (args.parent is not None and os.getppid() != args.parent)

    scenario = load_scenario(args.scenario)
    try:
        server = _Server(
            scenario, args.hostnames, args.initial_positions, args.joints, args.skip_state_at, args.silent_at,
            args.realtime,
        )
    except OSError as error:  # franky-sim found every address in use
        print(f"{UNAVAILABLE} {error}", flush=True)
        return 2
    try:
        if not stopped():
            print(f"{READY} {server.hostname} {server.push_port}", flush=True)
            server.serve(stopped)
    finally:
        server.close()
    return 0


class StandIn:
    """The stand-in as a child process on a loopback address, free or given (a context manager).

    Entering starts ``python -m safeadmit_drake.drivers.stand_in`` in a session of its own (no
    terminal's signal reaches it) and waits for its ``ready`` line; ``hostname`` is the address
    it serves, :meth:`push` sends it a force. Leaving stops it by its own process id (SIGTERM,
    then SIGKILL after ``stop_timeout`` s); it also stops itself when this process ends.

    Parameters
    ----------
    scenario_file : path-like
        The scenario as YAML (:func:`~safeadmit_drake.scenario.load.dump_scenario`).
    initial_positions : array_like, shape (7,)
    joints : {"scenario", "franky-sim"}
        The joints' dynamics: see the module docstring.
    faults : dict, optional
        ``skip_state_at`` and ``silent_at`` (robot time, s): see the module docstring.
    realtime : bool
        Step at 1 kHz of wall time, as the robot, rather than in lockstep: see the module docstring.
    hostnames : sequence of str, optional
        Loopback addresses to try in turn (default: random ones, :func:`free_loopback_hostnames`).
    start_timeout : float
        Seconds to wait for the ``ready`` line (importing MuJoCo, Pinocchio and Drake takes a
        few seconds, a minute and more on a loaded machine at low priority).
    cancelled : callable, optional
        ``cancelled() -> bool``, looked at every :data:`CANCEL_POLL_S` s while it waits for
        that line: true cancels the start (a signal noted by the driver).

    Raises
    ------
    StandInError
        On entering, when the child exits or is not ready in time; :class:`AddressInUse` when
        it found every address of ``hostnames`` in use, :class:`StandInCancelled` when the start
        was cancelled. The child is stopped.
    """

    def __init__(self, scenario_file, initial_positions, joints="scenario", faults=None, hostnames=None,
                 start_timeout=300.0, stop_timeout=5.0, cancelled=None, realtime=False):
        self._command = [
            sys.executable, "-m", "safeadmit_drake.drivers.stand_in", str(scenario_file),
            "--hostnames", *(hostnames or free_loopback_hostnames()),
            "--initial-positions=" + ",".join(repr(float(q)) for q in initial_positions),
            f"--joints={joints}", f"--parent={os.getpid()}", *(["--realtime"] if realtime else []),
        ]
        self.realtime = realtime
        for name, value in (faults or {}).items():
            self._command.append(f"--{name.replace('_', '-')}={float(value)!r}")
        self._start_timeout = start_timeout
        self._stop_timeout = stop_timeout
        self._cancelled = cancelled or (lambda: False)
        self.process = None
        self.hostname = None
        self._push_address = None
        self._push_socket = None

    @property
    def pid(self):
        return self.process.pid

    def __enter__(self):
        self.process = subprocess.Popen(
            self._command, stdout=subprocess.PIPE, stdin=subprocess.DEVNULL, text=True,
            env={**os.environ, "PYTHONUNBUFFERED": "1"}, start_new_session=True,
        )
        try:
            line = self._ready_line()
        except BaseException:
            self.stop()
            raise
        _, self.hostname, port = line.split()
        self._push_address = (self.hostname, int(port))
        self._push_socket = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        return self

    def _ready_line(self):
        deadline = time.monotonic() + self._start_timeout
        ready = False
        while not ready and (left := deadline - time.monotonic()) > 0:
            if self._cancelled():
                raise StandInCancelled("its start was cancelled")
            ready = bool(select.select([self.process.stdout], [], [], min(left, CANCEL_POLL_S))[0])
        line = self.process.stdout.readline() if ready else ""
        if line.startswith(UNAVAILABLE):
            self.process.wait()
            raise AddressInUse(line.removeprefix(UNAVAILABLE).strip())
        if not line.startswith(READY):
            with contextlib.suppress(subprocess.TimeoutExpired):
                self.process.wait(1.0 if ready else 0.0)
            code = self.process.poll()
            why = f"exited with status {code}" if code is not None else (
                f"not ready in {self._start_timeout:g} s"
            )
            raise StandInError(f"the stand-in (franky-sim) {why}")
        return line

    def push(self, force):
        """Send the force (task axes, N) the stand-in adds to the scenario's from its next step."""
        force = np.asarray(force, dtype=float)
        self._push_socket.sendto(struct.pack(f"<{force.size}d", *force), self._push_address)

    def motion_counts(self, timeout=MOTION_COUNTS_TIMEOUT):
        """The real-time stand-in's counts of the motion just ended (its ``motion`` line), as a dict.

        None in lockstep, and when no line came within ``timeout`` s (the stand-in gone or silent).
        """
        deadline = time.monotonic() + timeout
        while self.realtime and (left := deadline - time.monotonic()) > 0:
            if not select.select([self.process.stdout], [], [], left)[0]:
                break
            line = self.process.stdout.readline()
            if not line:
                break
            if line.startswith(MOTION):
                return json.loads(line.removeprefix(MOTION))
        return None

    def __exit__(self, *exc):
        self.stop()
        return False

    def stop(self):
        """Stop the child by its process id, if it still runs."""
        if self._push_socket is not None:
            self._push_socket.close()
            self._push_socket = None
        if self.process is None or self.process.poll() is not None:
            return
        self.process.terminate()
        try:
            self.process.wait(self._stop_timeout)
        except subprocess.TimeoutExpired:
            self.process.kill()
            self.process.wait()
        with contextlib.suppress(Exception):
            self.process.stdout.close()


if __name__ == "__main__":
    status = main()
    sys.stdout.flush()
    os._exit(status)  # without the interpreter's teardown of MuJoCo, Pinocchio and Drake (about 2 s)
