"""The ``safeadmit`` command line: list scenarios, run one.

Bad input exits with status 2 and one message naming the field.
"""

import argparse
import sys

from safeadmit_drake.errors import ScenarioError
from safeadmit_drake.scenarios import load_scenario, scenario_names


def _parser():
    parser = argparse.ArgumentParser(
        prog="safeadmit", description="Safe admittance control as Drake diagrams."
    )
    commands = parser.add_subparsers(dest="command", required=True)
    commands.add_parser("list", help="list the named scenarios")
    run = commands.add_parser("run", help="simulate a scenario and write its results")
    run.add_argument("scenario", help="a name from `safeadmit list`")
    run.add_argument("--out", default=None, help="output folder (default results/SCENARIO)")
    run.add_argument("--duration", type=float, default=None, help="simulated seconds")
    run.add_argument("--config", default=None, help="YAML file overlaid on the scenario")
    run.add_argument(
        "--set", dest="overrides", action="append", default=[], metavar="PATH=VALUE",
        help="override one field, e.g. proposed.switching_law=off (repeatable)",
    )
    return parser


def _run(args):
    from safeadmit_drake.diagrams import build_diagram
    from safeadmit_drake.reporting import RunWriter, format_table
    from safeadmit_drake.simulate import simulate

    scenario = load_scenario(args.scenario, args.config, args.overrides, args.duration)
    if scenario.duration <= 0:
        raise ScenarioError("duration", f"must be positive, got {scenario.duration}")
    for controller in scenario.controllers:
        build_diagram(scenario, controller)  # validates every controller before any run
    writer = RunWriter(args.out or f"results/{scenario.name}", scenario)
    for controller in scenario.controllers:
        print(f"running {scenario.name}: {controller} ({scenario.duration:g} s) ...", flush=True)
        writer.add(simulate(scenario, controller))
    writer.finish()
    print(format_table(list(writer.summary["runs"].items())), end="")
    print(f"wrote {writer.out}/summary.json")


def main(argv=None):
    args = _parser().parse_args(argv)
    try:
        if args.command == "list":
            for name in scenario_names():
                print(f"{name}: {load_scenario(name).description}")
            return 0
        _run(args)
        return 0
    except ScenarioError as error:
        print(f"safeadmit: error: {error}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())


