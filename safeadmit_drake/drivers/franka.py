"""Drive a Franka Research 3 through its protocol: the controller diagram in ``pylibfranka``'s torque loop.

Each cycle ``k`` of the loop reads the robot's state packet (``readOnce``), whose time
stamp gives the robot time ``t_k``, counted from the packet answering the motion's first
command (a hold: no torque beyond the robot's own gravity compensation, sent at once, so that
the first controlled packet does not wait for the first cycle's computation); the controller
diagram's cycle (:class:`~safeadmit_drake.diagrams.controller_cycle.ControllerCycle`, its systems'
laws without the Simulator) at ``t_k`` with the packet's ``q_k`` and ``dq_k`` returns ``τ̄_k``;
the driver sends
``τ̄_k − g(q_k)`` (``writeOnce``), since the robot adds the gravity torque of its own model
to every command. Every cycle is logged, so the run's figures, summary and verdict are
those of ``safeadmit run``, computed on the robot's log.

**The watchdog** ends the motion, in the cycle that finds it, on:

- a robot-time gap: a packet ``t_k − t_{k−1} > (1 + max_missed_packets) × period`` after the last;
- a lost connection: ``readOnce`` or ``writeOnce`` fails (the robot, or its stand-in, gone);
  a failure that is the robot's reflex (libfranka names it) is reported as such;
- a stalled controller: a cycle that took more than ``max_cycle_time`` s of wall time from
  the packet's arrival to the command;
- a fault of the :class:`~safeadmit_drake.systems.safety_monitor.SafetyMonitor`;

and so do an exception in a cycle and a signal: SIGINT (Ctrl-C), SIGTERM or SIGHUP, noted
as it comes (:func:`~safeadmit_drake.sweep.workers.note_signals`) and acted on at the next
packet, so that no signal cuts a cycle short.

Ending the motion sends the command ``motion_finished`` (the robot holds its position
itself); the run's :class:`~safeadmit_drake.simulation.simulate.RunFailure` says why and when, and the
log up to that cycle is kept.

Before anything moves, the controller diagram runs two cycles at rest on a spare context,
at the scenario's initial pose when the driver is made and at the robot's before the motion: a
fault of the safety monitor there is the scenario's settings', refused as a
:class:`~safeadmit_drake.errors.ScenarioError` naming the field
(:func:`~safeadmit_drake.laws.safety_limits.fault_field`).
"""

import contextlib
import math
import re
import signal
import time

import numpy as np

from safeadmit_drake.diagrams.controller_cycle import ControllerCycle, supports
from safeadmit_drake.diagrams.controller_only import ControllerLoop, build_controller_diagram
from safeadmit_drake.diagrams.loop_figures import force_estimate_summary
from safeadmit_drake.diagrams.sources import ForceSchedule
from safeadmit_drake.drivers.real_time import collector_held, memory_locked, scheduling_kept, thread_pinned
from safeadmit_drake.drivers.stalls import UsageReader, stall_cause
from safeadmit_drake.errors import ScenarioError
from safeadmit_drake.laws.safety_limits import fault_field
from safeadmit_drake.scenario.check import checked_for
from safeadmit_drake.simulation.metrics import max_constraint
from safeadmit_drake.simulation.simulate import RunFailure, SimulationResult, resample
from safeadmit_drake.simulation.verdict import failed_run, infeasible, robot_log
from safeadmit_drake.sweep.workers import Interrupted, note_signals

LOST_CONNECTION = "lost the connection to the robot"
REFLEX = "the robot's reflex"
ROBOT_TIME_GAP = "robot-time gap"
STALLED = "the controller stalled"


def interruption(signum):
    """The reason of a motion that the signal ``signum`` ended: ``interrupted (SIGTERM); …``."""
    return f"interrupted ({signal.Signals(signum).name}); the motion was ended"


def _reflex_named(failure, counts):
    """``failure``, or, when libfranka's exception was the robot's reflex, the failure that names it.

    The robot's reflex ends the motion in ``readOnce`` with the ``ControlException``
    ``libfranka: Move command aborted: motion aborted by reflex! ["communication_constraints_violation"]``;
    the reason becomes ``the robot's reflex: communication_constraints_violation: …``, with the
    reflex's robot time when the stand-in's ``counts`` give it.
    """
    found = failure and re.search(r"aborted by reflex! \[(.*?)\]", failure.reason)
    if not found:
        return failure
    errors = found.group(1).replace('"', "")
    when = f" at t = {counts['reflex_time_s']:.6g} s" if counts and "reflex_time_s" in counts else ""
    detail = " ".join(failure.reason.partition("(")[2].removesuffix(")").split())
    return RunFailure(failure.time, f"{REFLEX}: {errors}: the robot stopped the motion{when} ({detail})")


def _monitor_message(error):
    """The :class:`SafetyMonitor`'s message in the Simulator's error (``safety_monitor: …``)."""
    text = str(error).strip()
    found = re.search(r'message: "(.*)"', text)
    return found.group(1) if found else text.splitlines()[0]


class _Fault(Exception):
    """A watchdog fault at robot time ``time``."""

    def __init__(self, time, reason):
        super().__init__(reason)
        self.time = time
        self.reason = reason


class FrankaDriver:
    """One motion of a Franka arm under the scenario's sampled controller.

    Parameters
    ----------
    scenario : Scenario or CheckedScenario
        Its ``driver`` a :class:`~safeadmit_drake.scenario.drivers.FrankaArm` with the ``hostname``;
        checked for the drive (:func:`~safeadmit_drake.scenario.check.check_scenario`) unless it was.
    controller : str
    real : bool
        Whether the address is a real robot's: libfranka then enforces its real-time
        scheduling (``RealtimeConfig.kEnforce``).
    stand_in : StandIn, optional
        The stand-in the robot is: the push is sent to it, and the force it applies logged
        as ``interaction_force`` and ``disturbance``; a real-time one's counts of the motion
        (:meth:`~safeadmit_drake.drivers.stand_in.StandIn.motion_counts`) are among the
        result's figures as ``stand_in_cycles``, ``stand_in_late_commands``, … On a real robot
        ``interaction_force`` is the robot's own estimate of the force on its hand
        (``O_F_ext_hat_K``).
    push : callable, optional
        ``push() -> force (m,)``, the person's push
        (:class:`~safeadmit_drake.drivers.meshcat_push.MeshcatPush`),
        read once per cycle.
    view : callable, optional
        ``view(t, q)``, called once per cycle after the command is computed
        (:class:`~safeadmit_drake.diagrams.meshcat_view.RobotView`).
    """

    def __init__(self, scenario, controller="proposed", real=False, stand_in=None, push=None, view=None):
        checked = checked_for(scenario, controller, drive=True, franka=True, real_robot=real)
        self.scenario = scenario = checked.scenario
        self.controller = controller
        self.driver = scenario.driver
        self.built = build_controller_diagram(checked, controller)
        self.real = real
        self.stand_in = stand_in
        self.push = push
        self.view = view
        self._axes = [("x", "y", "z").index(axis) for axis in scenario.arm.task_axes]
        self.cycle_times = np.empty(0)
        self.cycles = 0
        self.slowest_cycle = None
        self._warm_up(np.asarray(self.built.initial_positions, dtype=float))

    def run(self, noted=None):
        """Drive one motion of ``scenario.duration`` s of robot time; the :class:`SimulationResult`.

        libfranka raises the calling thread to its highest real-time priority (``SCHED_FIFO``)
        whenever it may, with ``kIgnore`` too; the thread's scheduling is restored when the
        motion ends, so the process (a test suite, a notebook) goes on as it was.

        Parameters
        ----------
        noted : list, optional
            The signals noted so far, looked at once per packet (the list of
            :func:`~safeadmit_drake.sweep.workers.note_signals`); the first one ends the
            motion. By default the driver notes SIGINT, SIGTERM and SIGHUP itself while it runs:
            a signal then ends the motion and ``run`` returns its log, the signal spent.

        Raises
        ------
        ScenarioError
            Naming ``driver.start_tolerance`` when the robot does not stand at the scenario's
            initial joint positions (no motion is started), ``--robot`` when the robot
            cannot be reached or its torque control started, or the field whose bound the
            safety monitor finds broken with the arm at rest at the robot's pose.
        ~safeadmit_drake.sweep.workers.Interrupted
            When a signal was noted before the motion's first controlled packet: nothing moved
            beyond the hold, nothing was logged.
        """
        with scheduling_kept(), contextlib.ExitStack() as stack:
            if self.real:  # a robot's clock: no cycle waits for paged-out memory or a CPU migration
                stack.enter_context(memory_locked())
                stack.enter_context(thread_pinned())
            if noted is None:
                noted = stack.enter_context(note_signals())
            return self._run(noted)

    def _run(self, noted):
        import pylibfranka

        scenario, driver = self.scenario, self.driver
        period = scenario.control.period
        config = pylibfranka.RealtimeConfig.kEnforce if self.real else pylibfranka.RealtimeConfig.kIgnore
        try:
            robot = pylibfranka.Robot(driver.hostname, config)
            state = robot.read_once()
        except (pylibfranka.FrankaException, RuntimeError) as error:
            raise ScenarioError("--robot", f"cannot reach the robot at {driver.hostname}: {error}") from None
        q0 = self.built.initial_positions
        away = float(np.max(np.abs(np.asarray(state.q) - q0)))
        if away > driver.start_tolerance:
            raise ScenarioError(
                "driver.start_tolerance",
                f"the robot stands {away:.4g} rad from the scenario's initial joint positions "
                f"{np.round(q0, 4).tolist()}; move it there first",
            )
        self._warm_up(np.asarray(state.q))
        if noted:
            raise Interrupted(noted[0])
        try:
            control = robot.start_torque_control()
            control.readOnce()
            control.writeOnce(pylibfranka.Torques([0.0] * 7))  # the hold: the motion's time starts after it
            state, _ = control.readOnce()
        except (pylibfranka.FrankaException, RuntimeError) as error:
            raise ScenarioError(
                "--robot", f"cannot start torque control on {driver.hostname}: {error}"
            ) from None
        capacity = int(round(scenario.duration / period)) + 2
        loop = self._loop(capacity)
        times = np.empty(capacity)
        plant_states = np.empty((capacity, 2 * q0.size))
        forces = np.zeros((capacity, len(self._axes)))  # the push, or the robot's estimate
        self.cycle_times = np.empty(capacity)
        start_stamp = state.time.to_sec()
        last = None
        failure = None
        k = self.cycles = 0
        slowest, self.slowest_cycle = 0.0, None
        start = time.perf_counter()
        with contextlib.closing(UsageReader()) as usage, collector_held():
            while True:
                arrived = time.perf_counter()
                before = usage.read()
                t = round((state.time.to_sec() - start_stamp) / period) * period
                try:
                    if noted:
                        raise _Fault(t, interruption(noted[0]))
                    allowed = 1 + driver.max_missed_packets
                    if last is not None and t - last > (allowed + 0.5) * period:
                        raise _Fault(t, f"watchdog: {ROBOT_TIME_GAP}: a packet {1e3 * (t - last):.3g} ms of "
                                        f"robot time after the last, beyond {allowed} period(s)")
                    q, dq = np.asarray(state.q), np.asarray(state.dq)
                    try:
                        tau = loop.step(t, q, dq)
                    except RuntimeError as error:
                        raise _Fault(t, _monitor_message(error)) from None
                    times[k] = t
                    plant_states[k, : q.size], plant_states[k, q.size :] = q, dq
                    forces[k] = self._force(state)
                    finished = t >= scenario.duration - 0.5 * period
                    command = tau - loop.gravity_torque
                    if self.view is not None:
                        self.view(t, q)
                    spent = time.perf_counter() - arrived
                    self.cycle_times[k] = spent
                    if spent > slowest:  # rare once the motion runs: what made the longest cycle long
                        slowest, self.slowest_cycle = spent, stall_cause(spent, before, usage.read())
                    k = self.cycles = k + 1
                    if spent > driver.max_cycle_time:
                        raise _Fault(t, _stalled(spent, driver.max_cycle_time, before, usage.read()))
                except _Fault as fault:
                    failure = RunFailure(fault.time, fault.reason)
                except Exception as error:  # noqa: BLE001 - whatever fails in a cycle ends the motion
                    failure = RunFailure(t, f"the cycle failed: {type(error).__name__}: {error}")
                if failure is not None:
                    self._finish(control, pylibfranka)
                    break
                torques = pylibfranka.Torques(command.tolist())
                torques.motion_finished = finished
                try:
                    control.writeOnce(torques)
                    if finished:
                        break
                    state, _ = control.readOnce()
                except (pylibfranka.FrankaException, RuntimeError) as error:
                    failure = RunFailure(t, f"watchdog: {LOST_CONNECTION} ({type(error).__name__}: "
                                            f"{str(error).strip()})")
                    break
                last = t
        wall = time.perf_counter() - start
        del control, robot
        if not k:
            if noted:
                raise Interrupted(noted[0])
            raise ScenarioError("--robot", f"the motion ended at its first packet: {failure}")
        step_signals = {name: values[:k] for name, values in loop.signals().items()}  # the cycles ended
        step_signals.update(self._logged_forces(times[:k], forces[:k]))
        step_signals["plant_state"] = plant_states[:k]
        return self._result(loop, times[:k], step_signals, wall, failure)

    def _loop(self, capacity):
        """The controller's cycle: :class:`ControllerCycle` where it computes the controller's, else
        the diagram's :class:`ControllerLoop`."""
        if supports(self.built):
            return ControllerCycle(self.built, capacity)
        return ControllerLoop(self.built)

    def _warm_up(self, q):
        """Two cycles on a spare context, the arm at rest at ``q``, so that the first real cycle is not slow.

        Raises
        ------
        ScenarioError
            Naming the field whose bound the safety monitor finds broken there (a joint margin
            wider than the pose's room, a torque limit below the torque that holds the arm).
        """
        period = self.scenario.control.period
        try:
            loop = self._loop(2)
            for k in range(2):
                loop.step(k * period, q, np.zeros_like(q))
        except RuntimeError as error:
            fault = _monitor_message(error).partition(": ")[2]  # after "safety_monitor: "
            field = fault_field(fault)
            if field is None:
                raise
            raise ScenarioError(
                field, f"the safety monitor faults with the arm at rest at its initial pose: {fault}"
            ) from None

    @staticmethod
    def _finish(control, pylibfranka):
        """End the motion now: a command of no torque beyond gravity, marked ``motion_finished``."""
        torques = pylibfranka.Torques([0.0] * 7)
        torques.motion_finished = True
        try:
            control.writeOnce(torques)
        except (pylibfranka.FrankaException, RuntimeError):
            pass  # the connection is gone: the robot ends the motion itself

    def _force(self, state):
        """The force on the hand of this cycle: the push sent to the stand-in, or the robot's estimate."""
        if self.stand_in is None:
            return np.asarray(state.O_F_ext_hat_K)[self._axes]
        if self.push is None:
            return 0.0
        pushed = np.asarray(self.push(), dtype=float)
        self.stand_in.push(pushed)
        return pushed

    def _logged_forces(self, times, forces):
        """``interaction_force`` and ``disturbance`` of each cycle: on a real robot its estimate
        (and no disturbance known), on the stand-in the scenario's (the same systems as in Drake,
        evaluated at the cycles' times after the motion) plus the push."""
        if self.stand_in is None:
            return {"interaction_force": forces, "disturbance": np.zeros_like(forces)}
        schedule = ForceSchedule(self.scenario)
        interaction, disturbance = (np.array(values) for values in zip(*map(schedule.at, times), strict=True))
        return {"interaction_force": interaction + forces, "disturbance": disturbance}

    def _result(self, loop, step_time, step_signals, wall, failure):
        scenario = self.scenario
        reached = failure.time if failure is not None else float(step_time[-1])
        log_time, signals = resample(step_time, step_signals, scenario.log_period, reached)
        counts = self.stand_in.motion_counts() if self.stand_in is not None else None
        failure = _reflex_named(failure, counts)
        figures = {}
        cycles = self.cycle_times[: self.cycles]
        if failure is None:
            force, estimate = signals["interaction_force"], signals["force_estimate"]
            estimate = force_estimate_summary(log_time, force, estimate)
            figures = {**self.built.arm.figures(step_signals), **estimate}
        if failure is None and "intervention_count" in step_signals:  # a baseline's, as in a run
            figures["interventions"] = np.rint(step_signals["intervention_count"][-1]).astype(int).tolist()
        figures.update(
            driver_cycles=int(step_time.size),
            driver_cycles_per_wall_second=step_time.size / wall if wall > 0 else math.inf,
            driver_cycle_time_median_s=float(np.median(cycles)) if cycles.size else None,
            driver_cycle_time_p99_s=float(np.percentile(cycles, 99)) if cycles.size else None,
            driver_cycle_time_max_s=float(np.max(cycles)) if cycles.size else None,
            driver_slowest_cycle=self.slowest_cycle,
            driver_robot=("stand-in " if self.stand_in is not None else "") + scenario.driver.hostname,
        )
        figures.update({f"stand_in_{name}": value for name, value in (counts or {}).items()})
        result = SimulationResult(
            controller=self.controller,
            time=log_time,
            signals=signals,
            step_time=step_time,
            step_signals=step_signals,
            switch_events=loop.switch_events(),
            wall_time_s=wall,
            sim_time_s=reached,
            num_steps=int(step_time.size),
            design=self.built.parts.design,
            figures=figures,
            failure=failure,
            task_unit=self.built.arm.unit,
        )
        if failure is None:
            value = max_constraint(result, scenario)[0]
            result.limit_breaches = self.built.arm.limit_breaches(step_time, step_signals)
            if result.limit_breaches:  # the commands beyond the URDF's limits, as in a simulated run
                result.verdict = infeasible(result.limit_breaches, value, result.task_unit)
            else:
                result.verdict = robot_log(value, result.task_unit)
        else:
            result.verdict = failed_run()
        return result


def _stalled(spent, max_cycle_time, before, after):
    """The watchdog's reason for a cycle of ``spent`` s (the thread's usage ``before``, ``after`` it)."""
    return (f"watchdog: {STALLED}: a cycle took {1e3 * spent:.4g} ms of wall time, beyond "
            f"max_cycle_time = {1e3 * max_cycle_time:g} ms; {stall_cause(spent, before, after)}")
