"""``safeadmit drive``: a scenario's controller in a Franka arm's torque loop, or its stand-in's.

The exit status is the motion's: 0 when it completed with the verdict ``safe``; 1 when it was
ended (a watchdog's or the monitor's fault), or its verdict is ``unsafe`` or ``inconclusive``;
2 for bad input, refused before anything moves; 128 + the signal's number (SIGHUP 129, SIGINT
130, SIGTERM 143) when a signal came.

Signals: while the scenario is checked and the driver built, before any file or process is
made, SIGINT, SIGTERM and SIGHUP stop the command at once
(:func:`~safeadmit_drake.sweep.workers.interrupt_on_signals`). From the output folder on they
are only noted (:func:`~safeadmit_drake.sweep.workers.note_signals`) and acted on where the
drive can stop cleanly: the stand-in's start is cancelled (no run is written), or the motion
ends at its next packet and its log is written; the stand-in and its folder are removed, and one
line says so, whatever signal comes meanwhile.
"""

import contextlib
import pathlib
import signal
import sys

from safeadmit_drake.errors import ScenarioError
from safeadmit_drake.scenario.check import check_scenario
from safeadmit_drake.scenario.load import applied_settings, load_scenario
from safeadmit_drake.sweep.workers import Interrupted, interrupt_on_signals, note_signals


def drive_command(args):
    """Drive the robot, or its stand-in, through one motion; the exit status (see the module docstring)."""
    try:
        with interrupt_on_signals():
            prepared = _prepare(args)
    except Interrupted as interruption:
        print(f"safeadmit: interrupted by {interruption.signal_name} before the motion started; nothing "
              "moved", file=sys.stderr)
        return interruption.exit_status
    with note_signals() as noted:
        return _drive(args, *prepared, noted)


def _prepare(args):
    """Check the scenario and options, build the driver, making no file or process; what the drive needs."""
    from safeadmit_drake.drivers.franka import FrankaDriver
    from safeadmit_drake.outputs.folder import default_folder
    from safeadmit_drake.scenario.drivers import FrankaArm, is_loopback

    overrides = list(args.overrides)
    if not isinstance(load_scenario(args.scenario, args.config).driver, FrankaArm):
        overrides.insert(0, "driver=!FrankaArm {}")  # a Franka arm: the scenario's entry, or the defaults
    scenario = load_scenario(args.scenario, args.config, overrides, args.duration)
    if args.realtime and not args.stand_in:
        raise ScenarioError("--realtime", "is the stand-in's clock: pass --stand-in (a robot keeps its own)")
    if args.stand_in and args.robot and not is_loopback(args.robot):
        raise ScenarioError("--robot", f"the stand-in serves a loopback address, not {args.robot}")
    hostname = args.robot or getattr(scenario.driver, "hostname", "")  # none if not a Franka arm's (refused)
    real = not args.stand_in and bool(hostname) and not is_loopback(hostname)
    controller = args.controller or scenario.controllers[0]
    drawn = args.push == "meshcat"  # the measured arm drawn in Meshcat
    checked = check_scenario(scenario, [controller], drive=True, franka=True, real_robot=real, meshcat=drawn)
    if args.robot:
        scenario.driver.hostname = args.robot
    if not args.stand_in and not scenario.driver.hostname:
        raise ScenarioError("--robot", "name the robot's address, or pass --stand-in")
    if real and args.push == "meshcat":
        raise ScenarioError("--push", "a person pushes a real robot by hand; meshcat pushes the stand-in")
    if args.stand_in and args.robot:
        _check_free(args.robot)
    out = pathlib.Path(args.out) if args.out else default_folder(f"{scenario.name}-drive")
    scenario.controllers = [controller]
    franka = FrankaDriver(checked, controller, real=real)  # built and warmed up before anything moves
    settings = applied_settings(args.scenario, args.config, args.overrides, args.duration)
    return scenario, controller, franka, out, settings


def _drive(args, scenario, controller, franka, out, settings, noted):
    """The drive itself, the signals ``noted`` (acted on where it can stop cleanly); the exit status."""
    from safeadmit_drake.outputs.run_writer import RunWriter

    with contextlib.ExitStack() as stack:
        writer = stack.enter_context(RunWriter(out, scenario, overwrite=args.overwrite, settings=settings))
        if args.push == "meshcat":
            from safeadmit_drake.diagrams.meshcat_view import RobotView, start_meshcat
            from safeadmit_drake.drivers.meshcat_push import MeshcatPush

            meshcat = start_meshcat()
            print(f"Meshcat: {meshcat.web_url()}", flush=True)
            franka.push = MeshcatPush(meshcat, scenario.arm.task_axes)
            franka.view = RobotView(scenario, franka.built.arm, franka.built.initial_positions, meshcat)
        try:
            if args.stand_in:
                status = _start_stand_in(franka, scenario, args, stack, noted)
                if status is not None:
                    return status
            if noted:
                raise Interrupted(noted[0])
            print(f"driving {scenario.driver.hostname}: {scenario.name}, {controller} "
                  f"({scenario.duration:g} s of robot time) ...", flush=True)
            result = franka.run(noted)  # a signal ends the motion at its next packet
        except Interrupted as interruption:  # noted before the motion's first controlled packet
            print(f"safeadmit: interrupted by {interruption.signal_name} before the motion started; nothing "
                  "moved", file=sys.stderr)
            return interruption.exit_status
        writer.add(result)
        writer.finish()
    return _report(writer, controller, result, noted)


def _check_free(hostname):
    """Refuse ``--robot`` for the stand-in when another robot or stand-in serves ``hostname`` already."""
    from safeadmit_drake.drivers.stand_in import COMMAND_PORT, address_in_use

    if address_in_use(hostname):
        raise ScenarioError("--robot", f"{hostname} is in use: a robot or stand-in listens on its port "
                            f"{COMMAND_PORT}; give another loopback address, or leave --robot out")


def _start_stand_in(franka, scenario, args, stack, noted):
    """Start the stand-in in ``stack`` (its folder and process) for ``franka``; None, or the exit status.

    At ``args.robot`` if given, on the robot's clock if ``args.realtime``.

    Raises
    ------
    ~safeadmit_drake.sweep.workers.Interrupted
        When a signal is ``noted`` before the stand-in is ready (it is stopped, its folder removed).
    """
    import tempfile

    from safeadmit_drake.drivers.stand_in import AddressInUse, StandIn, StandInCancelled, StandInError
    from safeadmit_drake.scenario.load import dump_scenario

    hostname = args.robot
    folder = stack.enter_context(tempfile.TemporaryDirectory(prefix="safeadmit-stand-in-"))
    scenario_file = pathlib.Path(folder) / "scenario.yaml"
    scenario_file.write_text(dump_scenario(scenario))
    stand_in = StandIn(scenario_file, franka.built.initial_positions,
                       hostnames=[hostname] if hostname else None, cancelled=lambda: bool(noted),
                       realtime=args.realtime)
    try:
        franka.stand_in = stack.enter_context(stand_in)
    except StandInCancelled:
        raise Interrupted(noted[0]) from None
    except AddressInUse as error:
        if hostname:  # taken since it was checked
            raise ScenarioError("--robot", f"{hostname} is in use: {error}") from None
        print(f"safeadmit: error: --stand-in: {error}", file=sys.stderr)
        return 1
    except StandInError as error:
        print(f"safeadmit: error: --stand-in: {error}", file=sys.stderr)
        return 1
    scenario.driver.hostname = franka.stand_in.hostname
    clock = "on the robot's clock, 1 kHz of wall time" if args.realtime else "in lockstep"
    print(f"stand-in: franky-sim's FR3 at {scenario.driver.hostname} (process {franka.stand_in.pid}), "
          f"{clock}", flush=True)
    return None


def _report(writer, controller, result, noted):
    """Print the run's table and verdict, or the one line of a signal; the exit status."""
    from safeadmit_drake.outputs.run_writer import format_table

    run = writer.summary["runs"][controller]
    if noted:
        name = signal.Signals(noted[0]).name
        if result.failure is not None and result.failure.reason.startswith("interrupted"):
            when = f"the motion was ended at t = {result.failure.time:.6g} s of robot time"
        else:
            when = f"after the motion had {run['status']}"
        print(f"safeadmit: interrupted by {name}: {when}; its log is in {writer.out}/summary.json "
              f"(verdict {run['verdict']})", file=sys.stderr)
        return 128 + noted[0]
    print(format_table([(controller, run)]), end="")
    print(f"{controller}: {run['verdict']} ({run['verdict_reason']})")
    figures = result.figures
    print(f"{figures['driver_cycles']} cycles of robot time, {figures['driver_cycles_per_wall_second']:.0f} "
          "cycles per wall second", end="")
    if figures["driver_cycle_time_median_s"] is not None:  # the driver's part, packet to command
        print(f"; a cycle {1e3 * figures['driver_cycle_time_median_s']:.3g} ms median, "
              f"{1e3 * figures['driver_cycle_time_p99_s']:.3g} ms p99, "
              f"{1e3 * figures['driver_cycle_time_max_s']:.3g} ms at most", end="")
        if figures["driver_cycle_time_max_s"] > writer.scenario.control.period:  # a packet late: why
            print(f" ({figures['driver_slowest_cycle']})", end="")
    print()
    if "stand_in_cycles" in figures:
        late, missing = figures["stand_in_late_commands"], figures["stand_in_missing_commands"]
        print(f"stand-in: {figures['stand_in_cycles']} packets, commands late {late}, missing {missing}, "
              f"reflexes {figures['stand_in_reflexes']} ({figures['stand_in_overruns']} of its own steps "
              "begun late)")
    print(f"wrote {writer.out}/summary.json")
    if result.failure is not None:
        print(f"safeadmit: error: the motion was ended: {result.failure}", file=sys.stderr)
        return 1
    if run["status"] != "completed":
        print(f"safeadmit: error: the run {run['status']}: {run.get('failure')}", file=sys.stderr)
        return 1
    return 0 if run["verdict"] == "safe" else 1
