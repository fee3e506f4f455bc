"""The ``safeadmit`` command line's options: its subcommands, their arguments, and the options' own checks."""

import argparse

from safeadmit_drake.errors import ScenarioError

PUSH_SOURCES = ("scenario", "meshcat")
"""The values of ``--push``: the scenario's force, or a person's in the browser."""


def parser():
    parser = argparse.ArgumentParser(
        prog="safeadmit", description="Safe admittance control as Drake diagrams."
    )
    commands = parser.add_subparsers(dest="command", required=True)
    commands.add_parser("list", help="list the named scenarios")
    commands.add_parser("arms", help="list the catalogue's arms (arm.robot): name, joints, URDF")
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
    drive.add_argument(
        "--realtime", action="store_true",
        help="with --stand-in: step the stand-in at 1 kHz of wall time as the robot does, late commands "
        "counted and 20 in a row stopping the motion (default: lockstep, waiting for each command)",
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


def check_executor_options(args):
    """``--workers`` (1 … cores, not with ``--scheduler``) and ``--scheduler-timeout``, naming the option.

    A command without ``--scheduler`` (``run``) has only ``--workers`` checked.
    """
    from safeadmit_drake.sweep import workers as sweep_workers

    scheduler = getattr(args, "scheduler", None)
    if scheduler and args.workers is not None:
        raise ScenarioError("--workers", "counts local processes; leave it out with --scheduler")
    if args.workers is not None:
        sweep_workers.check_workers(args.workers)
    if hasattr(args, "scheduler_timeout"):
        sweep_workers.check_scheduler_timeout(args.scheduler_timeout)
