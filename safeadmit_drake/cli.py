"""The ``safeadmit`` command line: list scenarios, run one, sweep one, verify one.

Bad input exits with status 2 and one message naming the field.
"""

import argparse
import os
import pathlib
import sys
import time

from safeadmit_drake.errors import ScenarioError
from safeadmit_drake.scenarios import applied_settings, load_scenario, scenario_names

PUSH_SOURCES = ("scenario", "meshcat")
"""The values of ``--push``: the scenario's force, or a person's in the browser."""


def _parser():
    parser = argparse.ArgumentParser(
        prog="safeadmit", description="Safe admittance control as Drake diagrams."
    )
    commands = parser.add_subparsers(dest="command", required=True)
    commands.add_parser("list", help="list the named scenarios")
    run = commands.add_parser("run", help="simulate a scenario and write its results")
    run.add_argument("scenario", help="a name from `safeadmit list`, or a scenario YAML file")
    run.add_argument("--out", default=None, help="output folder (default results/SCENARIO)")
    run.add_argument("--duration", type=float, default=None, help="simulated seconds")
    run.add_argument("--config", default=None, help="YAML file overlaid on the scenario")
    run.add_argument(
        "--set",
        dest="overrides",
        action="append",
        default=[],
        metavar="PATH=VALUE",
        help="override one field, e.g. proposed.switching_law=off (repeatable)",
    )
    run.add_argument(
        "--meshcat", action="store_true", help="show the arm and its safe box in Meshcat (prints the URL)"
    )
    run.add_argument("--record", default=None, metavar="FILE.html", help="save the Meshcat animation as HTML")
    run.add_argument(
        "--push", choices=PUSH_SOURCES, default="scenario",
        help="the human's force: the scenario's (default), or meshcat: sliders or a gamepad in the browser, "
        "at real time (with --meshcat)",
    )
    run.add_argument(
        "--overwrite",
        action="store_true",
        help="write into a folder that holds files no run wrote, beside them (they are kept)",
    )
    run.add_argument(
        "--workers",
        type=int,
        default=None,
        help="simulate the controllers in this many local processes, 1 to the number of cores, and draw "
        "the figures in as many more at the lowest priority (default 1: one after another in this process)",
    )
    drive = commands.add_parser(
        "drive", help="drive a Franka Research 3 (or its stand-in) with a scenario's controller, and write "
        "the same results as run"
    )
    drive.add_argument("scenario", help="a name from `safeadmit list`, or a scenario YAML file")
    drive.add_argument("--robot", default=None, metavar="HOST", help="the robot's address (driver.hostname)")
    drive.add_argument(
        "--stand-in", action="store_true",
        help="start franky-sim's FR3 as the robot, at --robot (a loopback address) or a free one, and stop "
        "it at the end",
    )
    drive.add_argument("--duration", type=float, default=None, help="seconds of robot time")
    drive.add_argument("--out", default=None, help="output folder (default results/SCENARIO-drive)")
    drive.add_argument("--config", default=None, help="YAML file overlaid on the scenario")
    drive.add_argument(
        "--set", dest="overrides", action="append", default=[], metavar="PATH=VALUE",
        help="override one field, e.g. driver.max_cycle_time=0.01 (repeatable)",
    )
    drive.add_argument(
        "--controller", default=None, help="the controller to run (default: the scenario's first)"
    )
    drive.add_argument(
        "--push", choices=PUSH_SOURCES, default="scenario",
        help="the human's force on the stand-in: the scenario's (default), or meshcat: added from sliders or "
        "a gamepad in the browser",
    )
    drive.add_argument(
        "--overwrite", action="store_true",
        help="write into a folder that holds files no run wrote, beside them (they are kept)",
    )
    sweep = commands.add_parser("sweep", help="run a scenario over a grid of field values")
    sweep.add_argument("scenario", help="a name from `safeadmit list`, or a scenario YAML file")
    sweep.add_argument(
        "--grid",
        action="append",
        default=[],
        required=True,
        metavar="PATH=V1,V2,...",
        help="values of one field, separated by commas or semicolons outside brackets, "
        "e.g. force.amplitude=[1,0],[2,0] (repeatable; the sweep is the Cartesian product)",
    )
    sweep.add_argument(
        "--set",
        dest="overrides",
        action="append",
        default=[],
        metavar="PATH=VALUE",
        help="override one field in every point (repeatable)",
    )
    sweep.add_argument("--config", default=None, help="YAML file overlaid on the scenario")
    sweep.add_argument("--duration", type=float, default=None, help="simulated seconds")
    sweep.add_argument(
        "--out",
        required=True,
        help="output folder of this sweep (sweep.yaml, results.csv, results.parquet); "
        "the same command resumes it, another sweep is refused there",
    )
    sweep.add_argument(
        "--controller",
        dest="controllers",
        action="append",
        default=None,
        metavar="NAME",
        help="controller to run (repeatable; default the scenario's controllers)",
    )
    sweep.add_argument(
        "--workers", type=int, default=None, help="local processes, 1 to the number of cores (default: all)"
    )
    sweep.add_argument("--scheduler", default=None, metavar="ADDRESS", help="dask.distributed scheduler")
    sweep.add_argument(
        "--scheduler-timeout",
        type=float,
        default=10.0,
        metavar="SECONDS",
        help="give up when the scheduler cannot be reached or has no worker within SECONDS, "
        "in (0, 600] (default 10)",
    )
    verify = commands.add_parser(
        "verify", help="Monte Carlo and falsification campaigns of a scenario's controllers, with a report"
    )
    verify.add_argument("scenario", help="a name from `safeadmit list`, or a scenario YAML file")
    verify.add_argument(
        "--controllers", default=None, metavar="A,B,...", help="controllers (default: the scenario's)"
    )
    verify.add_argument("--runs", type=int, required=True, help="Monte Carlo runs per controller")
    verify.add_argument(
        "--falsify", type=int, default=0, metavar="EVALS", help="search runs per controller and objective"
    )
    verify.add_argument(
        "--campaign", default="within-assumptions", help="a named campaign or a campaign YAML file"
    )
    verify.add_argument("--config", default=None, help="YAML file overlaid on the scenario")
    verify.add_argument(
        "--set",
        dest="overrides",
        action="append",
        default=[],
        metavar="PATH=VALUE",
        help="override one field of every run (repeatable)",
    )
    verify.add_argument("--out", required=True, help="the campaign's folder; the same command resumes it")
    verify.add_argument("--seed", type=int, default=0, help="the campaign's seed (default 0)")
    verify.add_argument(
        "--workers", type=int, default=None, help="local processes, 1 to the number of cores (default: all)"
    )
    verify.add_argument("--scheduler", default=None, metavar="ADDRESS", help="dask.distributed scheduler")
    verify.add_argument("--scheduler-timeout", type=float, default=10.0, metavar="SECONDS")
    return parser


def _run(args):
    """Run every controller of the scenario; 0 when all completed, else the failures' status.

    With ``--workers`` N > 1 the controllers run in N forked processes, each
    writing its run's files as it finishes; SIGINT and SIGTERM then stop it,
    with every worker, keep the finished runs and give 130 and 143.
    """
    from safeadmit_drake.diagrams import validate_scenario
    from safeadmit_drake.reporting import RunWriter, format_table
    from safeadmit_drake.results_folder import default_folder

    _check_executor_options(args)
    workers = args.workers or 1
    if workers > 1 and (args.meshcat or args.record):
        raise ScenarioError("--workers", "runs the controllers in other processes; leave it out with "
                            "--meshcat or --record")
    if args.push == "meshcat" and not args.meshcat:
        raise ScenarioError("--push", "meshcat pushes from the browser: add --meshcat")
    scenario = load_scenario(args.scenario, args.config, args.overrides, args.duration)
    if args.push == "meshcat":
        scenario.simulator.target_realtime_rate = 1.0  # a person pushes at the pace of the arm
    validate_scenario(scenario)  # every controller, before any run; each run builds its diagram once
    out = pathlib.Path(args.out) if args.out else default_folder(scenario.name)
    if args.record:
        from safeadmit_drake.visualization import check_recording_path

        for controller in scenario.controllers:  # before any run
            check_recording_path(_recording_path(args.record, controller, len(scenario.controllers)))
    settings = applied_settings(args.scenario, args.config, args.overrides, args.duration)
    with RunWriter(out, scenario, overwrite=args.overwrite, settings=settings) as writer:
        if workers > 1:
            from safeadmit_drake import sweep_workers
            from safeadmit_drake.parallel_run import run_in_workers

            try:
                with sweep_workers.interrupt_on_signals():
                    failures = run_in_workers(scenario, writer, workers)  # and writer.finish()
            except sweep_workers.Interrupted as interruption:
                writer.remove_temporary()  # the files of the runs still running
                print(
                    f"safeadmit: interrupted by {interruption.signal_name}; {len(writer.summary['runs'])} of "
                    f"{len(scenario.controllers)} runs finished, in {writer.out}/summary.json",
                    file=sys.stderr,
                )
                return interruption.exit_status
        else:
            failures = _run_here(scenario, writer, args)
            writer.finish()
    print(format_table(list(writer.summary["runs"].items())), end="")
    for controller, run in writer.summary["runs"].items():
        print(f"{controller}: {run['verdict']} ({run['verdict_reason']})")
    print(f"wrote {writer.out}/summary.json")
    for controller, failure in failures:
        print(f"safeadmit: error: {controller} run failed: {failure}", file=sys.stderr)
    if args.meshcat and sys.stdin.isatty():
        input("Meshcat replays the run in the browser; press Enter to quit. ")
    if not failures:
        return 0
    # A run stopped by a limit of the scenario is bad input; any other failure is the run's.
    return 2 if all(failure.field for _, failure in failures) else 1


def _run_here(scenario, writer, args):
    """Simulate the controllers one after another in this process; the ``(controller, failure)`` pairs."""
    from safeadmit_drake.simulate import simulate

    meshcat = _start_meshcat(scenario, args)
    push = None
    if args.push == "meshcat":
        from safeadmit_drake.meshcat_push import MeshcatPush

        push = MeshcatPush(meshcat, scenario.arm.task_axes)
    failures = []
    for controller in scenario.controllers:
        print(f"running {scenario.name}: {controller} ({scenario.duration:g} s) ...", flush=True)
        result = simulate(scenario, controller, meshcat=meshcat, push=push)
        writer.add(result)
        if result.failure is not None:
            failures.append((controller, result.failure))
        if args.record:
            _save_recording(meshcat, args.record, controller, len(scenario.controllers))
    return failures


def _start_meshcat(scenario, args):
    """A Meshcat server for ``--meshcat`` or ``--record``, or None."""
    if not (args.meshcat or args.record):
        return None
    from safeadmit_drake.visualization import require_drawable, start_meshcat

    require_drawable(scenario)
    meshcat = start_meshcat()
    if args.meshcat:
        print(f"Meshcat: {meshcat.web_url()}", flush=True)
    return meshcat


def _recording_path(record, controller, count):
    """``--record FILE.html``; with several controllers, ``FILE_<controller>.html`` each."""
    path = pathlib.Path(record)
    return path.with_name(f"{path.stem}_{controller}{path.suffix}") if count > 1 else path


def _save_recording(meshcat, record, controller, count):
    """Write the recording of ``controller`` (:func:`_recording_path`)."""
    from safeadmit_drake.visualization import save_static_html

    print(f"wrote {save_static_html(meshcat, _recording_path(record, controller, count))}")


def _drive(args):
    """Drive the robot, or its stand-in, through one motion; 0 when it completed, 1 when it was ended."""
    import contextlib
    import tempfile

    from safeadmit_drake.drivers import FrankaArm, is_loopback, validate_franka
    from safeadmit_drake.franka_driver import FrankaDriver
    from safeadmit_drake.reporting import RunWriter, format_table
    from safeadmit_drake.results_folder import default_folder
    from safeadmit_drake.scenarios import dump_scenario

    overrides = list(args.overrides)
    if not isinstance(load_scenario(args.scenario, args.config).driver, FrankaArm):
        overrides.insert(0, "driver=!FrankaArm {}")  # a Franka arm: the scenario's entry, or the defaults
    scenario = load_scenario(args.scenario, args.config, overrides, args.duration)
    driver = scenario.driver
    if args.robot:
        driver.hostname = args.robot
    if not args.stand_in and not driver.hostname:
        raise ScenarioError("--robot", "name the robot's address, or pass --stand-in")
    if args.stand_in and args.robot and not is_loopback(args.robot):
        raise ScenarioError("--robot", f"the stand-in serves a loopback address, not {args.robot}")
    real = not args.stand_in and not is_loopback(driver.hostname)
    validate_franka(scenario, driver, real)
    if real and args.push == "meshcat":
        raise ScenarioError("--push", "a person pushes a real robot by hand; meshcat pushes the stand-in")
    controller = args.controller or scenario.controllers[0]
    out = pathlib.Path(args.out) if args.out else default_folder(f"{scenario.name}-drive")
    scenario.controllers = [controller]
    franka = FrankaDriver(scenario, controller, real=real)  # the diagram built before anything moves
    settings = applied_settings(args.scenario, args.config, args.overrides, args.duration)
    with contextlib.ExitStack() as stack:
        writer = stack.enter_context(RunWriter(out, scenario, overwrite=args.overwrite, settings=settings))
        if args.push == "meshcat":
            from safeadmit_drake.meshcat_push import MeshcatPush
            from safeadmit_drake.visualization import RobotView, start_meshcat

            meshcat = start_meshcat()
            print(f"Meshcat: {meshcat.web_url()}", flush=True)
            franka.push = MeshcatPush(meshcat, scenario.arm.task_axes)
            franka.view = RobotView(scenario, franka.built.arm, franka.built.initial_positions, meshcat)
        if args.stand_in:
            from safeadmit_drake.stand_in import StandIn, StandInError

            folder = stack.enter_context(tempfile.TemporaryDirectory(prefix="safeadmit-stand-in-"))
            scenario_file = pathlib.Path(folder) / "scenario.yaml"
            scenario_file.write_text(dump_scenario(scenario))
            hostnames = [args.robot] if args.robot else None
            try:
                franka.stand_in = stack.enter_context(
                    StandIn(scenario_file, franka.built.initial_positions, hostnames=hostnames)
                )
            except StandInError as error:
                print(f"safeadmit: error: --stand-in: {error}", file=sys.stderr)
                return 1
            driver.hostname = franka.stand_in.hostname
            print(f"stand-in: franky-sim's FR3 at {driver.hostname} (process {franka.stand_in.pid})",
                  flush=True)
        print(f"driving {driver.hostname}: {scenario.name}, {controller} ({scenario.duration:g} s of robot "
              "time) ...", flush=True)
        result = franka.run()
        writer.add(result)
        writer.finish()
    run = writer.summary["runs"][controller]
    print(format_table([(controller, run)]), end="")
    print(f"{controller}: {run['verdict']} ({run['verdict_reason']})")
    figures = result.figures
    print(f"{figures['driver_cycles']} cycles of robot time, {figures['driver_cycles_per_wall_second']:.0f} "
          "cycles per wall second")
    print(f"wrote {writer.out}/summary.json")
    if result.failure is not None:
        print(f"safeadmit: error: the motion was ended: {result.failure}", file=sys.stderr)
        return 1
    return 0


def _sweep(args):
    """Run the sweep into its folder; 0 when every point finished, 1 when some failed.

    SIGINT and SIGTERM stop it, with every worker, and give 130 and 143.
    """
    from safeadmit_drake import sweep, sweep_workers

    grid = {}
    for item in args.grid:
        path, values = sweep.parse_grid_option(item)
        if path in grid:
            raise ScenarioError(path, "given twice in --grid")
        grid[path] = values
    base = load_scenario(args.scenario, args.config, args.overrides, args.duration)
    controllers = args.controllers or base.controllers
    _check_controllers(base, controllers)
    _check_executor_options(args)
    points = sweep.grid_points(args.scenario, grid, controllers, args.overrides, args.config, args.duration)
    sweep.validate_points(points)
    if args.scheduler:
        workers = sweep.dask_executor(args.scheduler, args.scheduler_timeout)
    else:
        workers = sweep.process_executor(args.workers)
    folder = sweep.open_sweep(points, args.out)
    try:
        # The scheduler is reached before the folder is touched; the workers end after it is closed.
        with sweep_workers.interrupt_on_signals(), workers as executor, folder:
            finished = sum(folder.done(point.key) for point in points)
            print(
                f"sweep {args.scenario}: {len(points)} points into {args.out} ({finished} already done)",
                flush=True,
            )
            if folder.repaired:
                print(f"repaired {folder.csv_path}: cut off a partial last row ({folder.repaired} bytes)")
            start = time.perf_counter()
            outcome = sweep.run_sweep(points, executor, folder)
    except sweep_workers.Interrupted as interruption:
        done = sweep.finished_keys(args.out)  # the file, which may hold a row written as the signal came
        finished = sum(point.key in done for point in points)
        print(
            f"safeadmit: interrupted by {interruption.signal_name}; {finished} of {len(points)} points "
            f"finished, in {folder.csv_path}; run the same command to resume",
            file=sys.stderr,
        )
        return interruption.exit_status
    print(sweep.format_outcome(outcome, time.perf_counter() - start), end="")
    return 1 if outcome.failed else 0


def _verify(args):
    """Run the campaign and print its table; 0 when every run was safe, 1 otherwise."""
    import contextlib

    from safeadmit_drake import sweep_workers, verify
    from safeadmit_drake.verify.report import evidence_table

    controllers = args.controllers.split(",") if args.controllers else None
    _check_executor_options(args)
    workers = 1 if args.scheduler else args.workers or os.cpu_count() or 1
    setup, controllers = verify.prepare(
        args.scenario,
        args.campaign,
        controllers,
        args.runs,
        args.falsify,
        args.config,
        args.overrides,
        args.seed,
    )
    progress = _Progress()
    with contextlib.ExitStack() as stack:
        if args.scheduler:
            executor = stack.enter_context(
                sweep_workers.dask_executor(args.scheduler, args.scheduler_timeout)
            )
            factory = lambda: contextlib.nullcontext(executor)  # noqa: E731
        else:
            factory = lambda: sweep_workers.process_executor(workers)  # noqa: E731
        print(
            f"verify {args.scenario}: campaign {args.campaign}, {args.runs} runs × {len(controllers)} "
            f"controllers, search {args.falsify} per objective, into {args.out}",
            flush=True,
        )
        try:
            stack.enter_context(sweep_workers.interrupt_on_signals())
            outcome = verify.verify(
                setup, controllers, args.runs, args.out, factory, workers, args.falsify, progress
            )
        except sweep_workers.Interrupted as interruption:
            progress.close()
            print(
                f"safeadmit: interrupted by {interruption.signal_name}; every finished run is in "
                f"{args.out}/results.csv; run the same command to resume",
                file=sys.stderr,
            )
            return interruption.exit_status
    progress.close()
    print(evidence_table(outcome.evidence))
    for case in outcome.worst_cases:
        print(
            f"worst {case['controller']} {case['objective']}: {case['recorded']:.6g} "
            f"(replayed {case['replayed']:.6g}): {case['command']}"
        )
    print(f"{outcome.computed} new runs in {outcome.elapsed_s:.1f} s; wrote {outcome.report_path}")
    failed = any(item.violations or item.failed or item.inconclusive for item in outcome.evidence)
    return 1 if failed else 0


class _Progress:
    """A tqdm bar per stage of a campaign, showing the violations so far."""

    def __init__(self):
        self.bar, self.label = None, None

    def __call__(self, done, total, violations, label):
        from tqdm.auto import tqdm

        if label != self.label or self.bar is None:
            self.close()
            self.bar = tqdm(total=total, desc=label, unit="run", mininterval=2.0, file=sys.stderr)
            self.label = label
        elif done == 1:  # the next batch of one stage (a generation of the search)
            self.bar.total = (self.bar.total or 0) + total
        self.bar.set_postfix(violations=violations, refresh=False)
        self.bar.update(1)

    def close(self):
        if self.bar is not None:
            self.bar.close()
            self.bar = None
            self.label = None


def _check_executor_options(args):
    """``--workers`` (1 … cores, not with ``--scheduler``) and ``--scheduler-timeout``, naming the option.

    A command without ``--scheduler`` (``run``) has only ``--workers`` checked.
    """
    from safeadmit_drake import sweep_workers

    scheduler = getattr(args, "scheduler", None)
    if scheduler and args.workers is not None:
        raise ScenarioError("--workers", "counts local processes; leave it out with --scheduler")
    if args.workers is not None:
        sweep_workers.check_workers(args.workers)
    if hasattr(args, "scheduler_timeout"):
        sweep_workers.check_scheduler_timeout(args.scheduler_timeout)


def _check_controllers(scenario, controllers):
    """Exit before the sweep if a controller name is unknown (other design errors are per point)."""
    from safeadmit_drake.controllers import controller_module

    for controller in controllers:
        controller_module(controller)


def main(argv=None):
    args = _parser().parse_args(argv)
    try:
        if args.command == "list":
            for name in scenario_names():
                print(f"{name}: {load_scenario(name).description}")
            return 0
        if args.command == "sweep":
            return _sweep(args)
        if args.command == "verify":
            return _verify(args)
        if args.command == "drive":
            return _drive(args)
        return _run(args)
    except ScenarioError as error:
        print(f"safeadmit: error: {error}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        kept = "; summary.json holds the runs that finished" if args.command == "run" else ""
        print(f"safeadmit: interrupted{kept}", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
