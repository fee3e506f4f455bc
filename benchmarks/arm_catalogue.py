"""Every arm of the catalogue in ``arm-box``: verdict, max h, switches, torque against its limits, wall time.

Each arm is one ``safeadmit run arm-box --set arm.robot=NAME --duration D`` (30 s by default),
two at a time, each ended after ``--timeout`` seconds (then reported ``hung``). A run's folder
under ``--runs`` keeps its ``stdout``, ``stderr``, ``rc`` (exit status and wall seconds) and
``out/summary.json``. The results go to ``docs/results/arm-catalogue.json`` (with ``arm-box``'s
``proposed.disturbance_bound`` D, against which each run's ``disturbance_acceleration`` is read),
which the site's page of the catalogue shows; its ``inputs`` key, a hash of the catalogue, the
scenario and the installed Drake and example-robot-data, tells the site build whether the file is
up to date.
With ``--collect`` the runs already in ``--runs`` are read, none is started.

Usage: python benchmarks/arm_catalogue.py [--runs FOLDER] [--collect] [--duration 30] [NAME ...]
"""

import argparse
import concurrent.futures
import hashlib
import importlib.metadata
import json
import pathlib
import subprocess
import sys
import tempfile
import time

from safeadmit_drake import load_scenario
from safeadmit_drake.arms.catalogue import CATALOGUE_FILE, catalogue
from safeadmit_drake.scenario.schema import NAMED_SCENARIO_FOLDER

RESULTS = pathlib.Path(__file__).resolve().parents[1] / "docs" / "results" / "arm-catalogue.json"
"""The results file the site's page of the catalogue is made from."""

SCENARIO = NAMED_SCENARIO_FOLDER / "arm-box.yaml"

TIMED_OUT, TIMED_OUT_KILLED = 124, 137
"""The ``rc`` of a run ended at its timeout (as ``timeout`` reports it: ended, or killed after)."""


def inputs_key():
    """A hash of what the results are made of but the code: the catalogue, ``arm-box``, Drake, the robots."""
    digest = hashlib.sha256(CATALOGUE_FILE.read_bytes() + b"\0" + SCENARIO.read_bytes())
    for distribution in ("drake", "example-robot-data"):
        digest.update(f"{distribution}={importlib.metadata.version(distribution)}".encode())
    return digest.hexdigest()


def run_arm(name, folder, duration, timeout):
    """Run ``arm-box`` for the arm ``name`` into ``folder / name``."""
    here = folder / name
    here.mkdir(parents=True, exist_ok=True)
    command = [sys.executable, "-m", "safeadmit_drake.cli", "run", "arm-box", "--set", f"arm.robot={name}"]
    command += ["--duration", str(duration), "--out", str(here / "out")]
    start = time.perf_counter()
    with open(here / "stdout", "w") as stdout, open(here / "stderr", "w") as stderr:
        try:
            completed = subprocess.run(command, stdout=stdout, stderr=stderr, timeout=timeout, check=False)
            status = completed.returncode
        except subprocess.TimeoutExpired:
            status = TIMED_OUT
    (here / "rc").write_text(f"{status} {time.perf_counter() - start:.1f}\n")
    print(f"{name}: exit {status}", flush=True)


def result(name, folder):
    """The catalogue's row of the arm ``name`` from its run in ``folder / name``."""
    here = folder / name
    status, wall = (here / "rc").read_text().split()
    status = int(status)
    errors = [line for line in (here / "stderr").read_text().splitlines() if line.strip()]
    row = {"name": name, "dof": len(catalogue()[name].joints), "exit": status, "process_wall_s": float(wall)}
    summary = here / "out" / "summary.json"
    run = json.loads(summary.read_text())["runs"]["proposed"] if summary.is_file() else None
    if status in (TIMED_OUT, TIMED_OUT_KILLED):
        row["outcome"] = "hung"
    elif status == 2 and run is None:
        row["outcome"] = "refused"
    elif run is None or run.get("status") != "completed":
        row["outcome"] = "failed"
    else:
        row["outcome"] = run["verdict"]
    if row["outcome"] in ("refused", "failed") and errors:
        row["message"] = errors[-1]
    if run is not None:
        keys = ("verdict", "max_constraint_value", "mode_switches", "max_control", "torque_limit_fraction",
                "joint_limit_margin", "max_tracking_deviation", "reference_envelope",
                "disturbance_acceleration", "wall_time_s")
        row.update({key: run.get(key) for key in keys})
    return row


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=pathlib.Path, help="the runs' folder (default: a new one)")
    parser.add_argument("--collect", action="store_true", help="read the runs in --runs, start none")
    parser.add_argument("--duration", type=float, default=30.0)
    parser.add_argument("--timeout", type=float, default=300.0)
    parser.add_argument("--jobs", type=int, default=2)
    parser.add_argument("names", nargs="*", help="the arms (default: every arm of the catalogue)")
    args = parser.parse_args()
    names = args.names or list(catalogue())
    folder = args.runs or pathlib.Path(tempfile.mkdtemp(prefix="arm-catalogue-"))
    if not args.collect:
        with concurrent.futures.ThreadPoolExecutor(args.jobs) as pool:
            list(pool.map(lambda name: run_arm(name, folder, args.duration, args.timeout), names))
    previous = json.loads(RESULTS.read_text())["arms"] if RESULTS.is_file() and args.names else []
    rows = {row["name"]: row for row in previous}
    rows.update({name: result(name, folder) for name in names})
    git = ["git", "-C", str(RESULTS.parent), "rev-parse", "--short", "HEAD"]
    commit = subprocess.run(git, capture_output=True, text=True, check=False)
    document = {
        "inputs": inputs_key(),
        "commit": commit.stdout.strip(),
        "duration": args.duration,
        "timeout": args.timeout,
        "disturbance_bound": load_scenario("arm-box").proposed.disturbance_bound,
        "arms": [rows[name] for name in catalogue() if name in rows],
    }
    RESULTS.write_text(json.dumps(document, indent=1) + "\n")
    print(f"wrote {RESULTS} ({len(document['arms'])} arms, runs in {folder})")


if __name__ == "__main__":
    main()
