"""The site's figures and tables, made by the code at build time.

Each job below is a ``safeadmit`` command (a named scenario's run, a recorded
Meshcat replay, a verification campaign) whose output folder is
``docs/_generated/JOB``. A folder is reused only when its key, a hash of the
library's source, the shipped models and scenarios, the installed Drake and
robot packages and the job's own arguments, is the current one: a figure and its
numbers cannot outlive the code that made them. The tables the pages include
are then written from the runs' ``summary.json``
(``docs/_generated/tables/*.md``).
"""

import concurrent.futures
import csv
import hashlib
import importlib.metadata
import importlib.util
import json
import math
import pathlib
import shutil
import subprocess
import sys
import time

from sphinx.errors import ExtensionError
from sphinx.util import logging

DOCS = pathlib.Path(__file__).resolve().parents[1]
ROOT = DOCS.parent
GENERATED = DOCS / "_generated"
CAMPAIGN_RUNS = 40
"""Monte Carlo runs per controller of the site's campaign (the full record on the Safety page has 1,000)."""
CONTROLLERS = "proposed,invariance,ablf,ppc,cbf"

JOBS = {
    "paper-tracking": ["run", "paper-tracking"],
    "paper-tracking-off": ["run", "paper-tracking", "--set", "proposed.switching_law=off"],
    "paper-tracking-gain-zero": ["run", "paper-tracking", "--set", "proposed.gain_init=zero"],
    "paper-tracking-literal-profile": ["run", "paper-tracking", "--set", "force.profile=paper-literal"],
    "paper-comparison": ["run", "paper-comparison"],
    "paper-comparison-tight": ["run", "paper-comparison-tight"],
    "hardware-single-link": ["run", "hardware-single-link"],
    "hardware-single-link-true-force": [
        "run",
        "hardware-single-link",
        "--set",
        "hardware.force_feedback=true",
    ],
    "panda-box": ["run", "panda-box"],
    "fr3-box": ["run", "fr3-box"],
    "replay-two-link": ["run", "paper-tracking", "--record", "{out}/two-link.html"],
    "replay-panda": [
        "run",
        "panda-box",
        "--set",
        "controllers=[proposed]",
        "--record",
        "{out}/panda-box.html",
    ],
    "campaign": [
        "verify",
        "paper-tracking",
        "--controllers",
        CONTROLLERS,
        "--runs",
        str(CAMPAIGN_RUNS),
        "--workers",
        "2",
    ],
}
"""Job name → the ``safeadmit`` arguments; ``{out}`` is the job's folder (``--out`` is added)."""

NOT_EVERY_RUN_SAFE = 1
"""``safeadmit run`` and ``verify`` exit 1 when a run is not ``safe``: a finding the page shows, not an
error (a ``run`` job's runs must still all have completed)."""

logger = logging.getLogger(__name__)


def code_key():
    """A hash of everything the runs' results depend on but their arguments."""
    digest = hashlib.sha256()
    files = sorted(
        [
            *(ROOT / "safeadmit_drake").rglob("*.py"),
            *(ROOT / "safeadmit_drake").rglob("*.yaml"),
            *(ROOT / "safeadmit_drake" / "models").glob("*.urdf"),
        ]
    )
    for path in files:
        digest.update(str(path.relative_to(ROOT)).encode() + b"\0" + path.read_bytes() + b"\0")
    for distribution in ("drake", "franky-sim", "example-robot-data"):
        try:
            digest.update(f"{distribution}={importlib.metadata.version(distribution)}".encode())
        except importlib.metadata.PackageNotFoundError:
            digest.update(f"{distribution} missing".encode())
    return digest.hexdigest()


def _job_key(code, name, arguments):
    return hashlib.sha256(json.dumps([code, name, arguments]).encode()).hexdigest()


def _runs_completed(arguments, folder):
    """Whether every run of a ``run`` job's ``summary.json`` completed (a ``verify`` job counts its own)."""
    if arguments[0] != "run":
        return True
    summary = folder / "summary.json"
    if not summary.is_file():
        return False
    return all(run["status"] == "completed" for run in json.loads(summary.read_text())["runs"].values())


def _run_job(name, arguments, key):
    """Run one job into its folder unless the folder already holds this key's output; its wall time."""
    out = GENERATED / name
    stamp = out / ".key"
    if stamp.is_file() and stamp.read_text() == key:
        return None
    if out.exists():
        shutil.rmtree(out)
    out.mkdir(parents=True)
    command = [sys.executable, "-m", "safeadmit_drake.cli", *(a.format(out=out) for a in arguments)]
    command += ["--out", str(out / "run")]
    start = time.perf_counter()
    completed = subprocess.run(command, cwd=ROOT, capture_output=True, text=True, check=False)
    elapsed = time.perf_counter() - start
    (out / "log.txt").write_text(completed.stdout + completed.stderr)
    if completed.returncode not in (0, NOT_EVERY_RUN_SAFE) or not _runs_completed(arguments, out / "run"):
        raise ExtensionError(
            f"site job {name} ({' '.join(command[3:])}) exited {completed.returncode}: "
            f"{(completed.stderr or completed.stdout).strip().splitlines()[-1:]}"
        )
    (out / "wall_time.txt").write_text(f"{elapsed:.1f}\n")
    stamp.write_text(key)
    return elapsed


def generate():
    """Run every stale job (two at a time: the campaign alone, on both cores) and write the tables."""
    code = code_key()
    keys = {name: _job_key(code, name, arguments) for name, arguments in JOBS.items()}
    pending = [name for name in JOBS if not _fresh(name, keys[name])]
    start = time.perf_counter()
    serial = [name for name in pending if "--workers" in JOBS[name]]
    parallel = [name for name in pending if name not in serial]
    with concurrent.futures.ThreadPoolExecutor(2) as pool:
        futures = {pool.submit(_run_job, name, JOBS[name], keys[name]): name for name in parallel}
        for future in concurrent.futures.as_completed(futures):
            logger.info(f"[safeadmit] {futures[future]}: {future.result():.1f} s")
    for name in serial:
        logger.info(f"[safeadmit] {name}: {_run_job(name, JOBS[name], keys[name]):.1f} s")
    if pending:
        logger.info(f"[safeadmit] {len(pending)} jobs in {time.perf_counter() - start:.1f} s")
    write_tables()


def _fresh(name, key):
    stamp = GENERATED / name / ".key"
    return stamp.is_file() and stamp.read_text() == key


# --- tables ---------------------------------------------------------------------------------------


def summary(name):
    """The ``summary.json`` of a run job."""
    return json.loads((GENERATED / name / "run" / "summary.json").read_text())


def _number(value, digits=4):
    """A figure to ``digits`` significant digits; thousands whole, with separators."""
    if value is None:
        return "–"
    if isinstance(value, int) or abs(value) >= 10 ** (digits - 1):
        return f"{value:,.0f}"
    if value != 0 and abs(value) < 1e-3:
        return f"{value:.2e}"
    return f"{value:#.{digits}g}" if abs(value) >= 1 else f"{value:.{digits}g}"


def _signed(value):
    """A constraint value (m or rad) with its sign, the minus sign typeset."""
    if value is None:
        return "–"
    text = f"{value:+.2e}" if value != 0 and abs(value) < 1e-3 else f"{value:+.4f}"
    return text.replace("-", "−")


def _duration(seconds):
    """A wall time of microseconds or milliseconds, in its unit."""
    if seconds is None:
        return "–"
    return f"{seconds * 1e6:.0f} µs" if seconds < 1e-3 else f"{seconds * 1e3:.2f} ms"


COMPARISON_COLUMNS = [
    ("max h (m)", lambda r: _signed(r.get("max_constraint_value"))),
    ("max h_ref (m)", lambda r: _signed(r.get("max_reference_constraint_value"))),
    ("switches", lambda r: _number(r.get("mode_switches"))),
    ("ISE", lambda r: _number(r.get("ise"))),
    ("IAE", lambda r: _number(r.get("iae"))),
    ("ITAE", lambda r: _number(r.get("itae"))),
    ("RMS τ", lambda r: _number(r.get("rms_control"), 3)),
    ("TV τ", lambda r: _number(r.get("control_total_variation"), 4)),
    ("wall time (s)", lambda r: _number(r.get("wall_time_s"), 3)),
]

ARM_COLUMNS = [
    ("orientation drift (rad)", lambda r: _number(r.get("orientation_drift"), 2)),
    ("joint margin (rad)", lambda r: _number(r.get("joint_limit_margin"), 3)),
    ("max \\|τ\\|/τ̄", lambda r: _number(r.get("torque_limit_fraction"), 2)),
]


def _table(header, rows):
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(row) + " |" for row in rows]
    return "\n".join(lines) + "\n"


def comparison_table(name, columns=COMPARISON_COLUMNS):
    """One row per controller of a run job, failed runs saying why."""
    rows = []
    for controller, run in summary(name)["runs"].items():
        if run.get("status") == "failed":
            rows.append([controller, f"failed: {run.get('failure')}"] + [""] * (len(columns) - 1))
        else:
            rows.append([controller] + [cell(run) for _, cell in columns])
    return _table(["controller"] + [title for title, _ in columns], rows)


def _proposed(name):
    return summary(name)["runs"]["proposed"]


def tracking_table(name):
    """The proposed controller's figures of one run, as a 'figure | value' table."""
    run = _proposed(name)
    events = run.get("switch_events") or []
    span = f", {events[0]['time']:.1f} s to {events[-1]['time']:.1f} s" if events else ""
    rows = [
        (
            "max h of the end effector (`max_constraint_value`)",
            f"**{_signed(run['max_constraint_value'])} m**",
        ),
        ("max h of the reference against k_c − D̄", f"**{_signed(run['max_reference_constraint_value'])} m**"),
        ("mode switches", f"{run['mode_switches']}{span}"),
        ("max \\|guard\\| at the switch events", _number(run.get("max_abs_guard_at_switch"), 2)),
        (
            "max \\|ξ − ξ_r\\| against D̄",
            f"{_number(run['max_tracking_deviation'], 2)} m, D̄ = {_number(run['reference_envelope'], 3)}",
        ),
        (
            "ISE / IAE / ITSE / ITAE of ξ − ξ_d",
            " / ".join(_number(run[k]) for k in ("ise", "iae", "itse", "itae")),
        ),
        (
            "RMS and total variation of τ",
            f"{_number(run['rms_control'], 3)}, {_number(run['control_total_variation'])}",
        ),
        ("verdict", f"{run.get('verdict')} ({run.get('verdict_basis')})"),
        (
            "simulator steps, wall time",
            f"{run['num_steps']:,}, {run['wall_time_s']:.2f} s "
            f"(real-time factor {run['realtime_factor']:.3g})",
        ),
    ]
    return _table(["figure", "value"], rows)


def variants_table():
    """paper-tracking's variants: the safety layer off, zero initial gains, the literal force."""
    rows = []
    for label, name in (
        ("default (`hysteresis`, nominal gains, `paper-smooth`)", "paper-tracking"),
        ("`--set proposed.switching_law=off`", "paper-tracking-off"),
        ("`--set proposed.gain_init=zero`", "paper-tracking-gain-zero"),
        ("`--set force.profile=paper-literal`", "paper-tracking-literal-profile"),
    ):
        run = _proposed(name)
        rows.append(
            [
                label,
                _signed(run["max_constraint_value"]),
                _signed(run["max_reference_constraint_value"]),
                _number(run["mode_switches"]),
                _number(run["max_tracking_deviation"], 3),
                _number(run["ise"]),
                str(run.get("verdict")),
            ]
        )
    return _table(
        ["run", "max h (m)", "max h_ref (m)", "switches", "max \\|ξ − ξ_r\\|", "ISE", "verdict"], rows
    )


def hardware_table():
    """The single link with the estimated force and with the true force."""
    rows = []
    for label, name in (
        ("estimated force (observer)", "hardware-single-link"),
        ("true force (`hardware.force_feedback=true`)", "hardware-single-link-true-force"),
    ):
        run = _proposed(name)
        position = run["max_position"][0] if run.get("max_position") else None
        rows.append(
            [
                label,
                _number(position, 4),
                _signed(run["max_constraint_value"]),
                _number(run["mode_switches"]),
                _number(run.get("force_estimate_rms_error"), 3),
                _duration(run.get("controller_step_time_median_s")),
                _duration(run.get("controller_step_time_p99_s")),
                _number(run["rms_control"], 3),
            ]
        )
    return _table(
        [
            "run",
            "max \\|θ\\| (rad)",
            "max h (rad)",
            "switches",
            "force estimate RMS error (N)",
            "update median",
            "update p99",
            "RMS voltage (V)",
        ],
        rows,
    )


def fr3_table():
    """The FR3's sampled run: safety, the observer, the update's wall time."""
    run = _proposed("fr3-box")
    rows = [
        ("status", str(run.get("status")) + (f": {run.get('failure')}" if run.get("failure") else "")),
        ("max h (m)", _signed(run.get("max_constraint_value"))),
        ("max h_ref (m)", _signed(run.get("max_reference_constraint_value"))),
        ("mode switches", _number(run.get("mode_switches"))),
        (
            "max \\|ξ − ξ_r\\| against D̄",
            f"{_number(run.get('max_tracking_deviation'), 3)}, "
            f"D̄ = {_number(run.get('reference_envelope'), 3)}",
        ),
        ("force estimate RMS error (N)", _number(run.get("force_estimate_rms_error"), 3)),
        (
            "controller update wall time, median / p99",
            f"{_duration(run.get('controller_step_time_median_s'))} / "
            f"{_duration(run.get('controller_step_time_p99_s'))}",
        ),
        (
            "orientation drift (rad), joint margin (rad), max \\|τ\\|/τ̄",
            ", ".join(
                _number(run.get(k), 3)
                for k in ("orientation_drift", "joint_limit_margin", "torque_limit_fraction")
            ),
        ),
        ("verdict", str(run.get("verdict"))),
    ]
    return _table(["figure", "value"], rows)


def speed_table():
    """Each run job's simulator steps and wall time on the machine that built the site."""
    rows = []
    for name in ("paper-tracking", "paper-comparison-tight", "hardware-single-link", "panda-box", "fr3-box"):
        for controller, run in summary(name)["runs"].items():
            if run.get("status") != "completed":
                continue
            rows.append(
                [
                    f"`{name}`",
                    controller,
                    _number(run["num_steps"]),
                    f"{run['wall_time_s']:.2f}",
                    f"{run['realtime_factor']:.3g}",
                ]
            )
    return _table(["scenario", "controller", "steps", "wall time (s)", "real-time factor"], rows)


def campaign_table():
    """Per controller: runs, failed, left the box, worst max h, from the campaign's results.csv."""
    path = GENERATED / "campaign" / "run" / "results.csv"
    with open(path, newline="") as stream:
        rows = list(csv.DictReader(stream))
    by_controller = {}
    for row in rows:
        by_controller.setdefault(row["controller"], []).append(row)
    table = []
    for controller in CONTROLLERS.split(","):
        runs = by_controller.get(controller, [])
        values = [float(r["max_constraint_value"]) for r in runs if r.get("max_constraint_value")]
        failed = sum(1 for r in runs if r.get("error"))
        unsafe = sum(1 for r in runs if r.get("verdict") == "unsafe")
        worst = max(values) if values else math.nan
        median = sorted(values)[len(values) // 2] if values else math.nan
        table.append([controller, str(len(runs)), str(failed), str(unsafe), _signed(worst), _signed(median)])
    return _table(
        ["controller", "runs", "failed", "left the box (`unsafe`)", "worst max h (m)", "median max h (m)"],
        table,
    )


def campaign_worst_table():
    """Each controller's worst case: its value, the value replayed from its file, the command."""
    rows = []
    for line in (GENERATED / "campaign" / "log.txt").read_text().splitlines():
        if not line.startswith("worst "):
            continue
        head, command = line.split("): ", 1)
        label, values = head.split(": ", 1)
        _, controller, objective = label.split(" ")
        recorded, replayed = values.split(" (replayed ")
        command = command.replace(str(GENERATED / "campaign" / "run"), "CAMPAIGN")
        rows.append([controller, objective, recorded, replayed, f"`{command}`"])
    return _table(["controller", "objective", "worst", "replayed from its file", "replay"], rows)


ARM_CATALOGUE = DOCS / "results" / "arm-catalogue.json"
"""The catalogue's runs, made by ``benchmarks/arm_catalogue.py`` and committed (one run per arm, 30 s)."""


MESSAGE_WIDTH = 110
"""The characters of a refusal's message the catalogue's table shows."""


def _catalogue_benchmark():
    """The module ``benchmarks/arm_catalogue.py``: its ``inputs_key`` says whether the results are current."""
    spec = importlib.util.spec_from_file_location("arm_catalogue", ROOT / "benchmarks" / "arm_catalogue.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def _ratio(value, bound):
    """``value / bound`` to three figures, or a dash where either is missing."""
    return "–" if value is None or not bound else f"{value / bound:.3g}"


def arm_catalogue_table():
    """One row per arm of the catalogue from its committed runs; a warning when they are out of date.

    Out of date: made from another catalogue, ``arm-box`` scenario, Drake or example-robot-data, or
    missing an arm. The runs take most of an hour, so the site reads them rather than making them.
    """
    from safeadmit_drake.arms.catalogue import catalogue

    results = json.loads(ARM_CATALOGUE.read_text())
    benchmark = _catalogue_benchmark()
    names = [row["name"] for row in results["arms"]]
    if results["inputs"] != benchmark.inputs_key() or names != list(catalogue()):
        logger.warning(
            f"{ARM_CATALOGUE.relative_to(ROOT)} is out of date (the catalogue, arm-box, Drake or "
            "example-robot-data changed): run python benchmarks/arm_catalogue.py"
        )
    rows, counts = [], {}
    bound = results["disturbance_bound"]
    for row in results["arms"]:
        counts[row["outcome"]] = counts.get(row["outcome"], 0) + 1
        message = row.get("message", "").removeprefix("safeadmit: error: ").replace("|", "\\|")
        disturbance = row.get("disturbance_acceleration")
        beyond = disturbance is not None and disturbance > bound
        if row["outcome"] == "unsafe" and beyond:
            message = f"the disturbance's ‖Λ⁻¹d‖∞ reaches {disturbance / bound:.3g} D"
        if len(message) > MESSAGE_WIDTH:
            message = message[: message.rfind(" ", 0, MESSAGE_WIDTH)] + " …"
        wall = _number(row.get("wall_time_s"), 3)
        if row["outcome"] == "hung":
            wall = f"> {results['timeout']:g} (ended)"
        rows.append(
            [
                f"`{row['name']}`",
                str(row["dof"]),
                row["outcome"] + (f": {message}" if message else ""),
                _signed(row.get("max_constraint_value")),
                _number(row.get("mode_switches")),
                _number(row.get("torque_limit_fraction"), 3),
                _number(row.get("max_control"), 3),
                _ratio(row.get("max_tracking_deviation"), row.get("reference_envelope")),
                _ratio(disturbance, bound),
                wall,
            ]
        )
    header = ["arm", "DOF", "outcome", "max h (m)", "switches", "max \\|τ\\|/τ̄", "max \\|τ\\| (N m)"]
    header += ["‖ξ − ξ_r‖∞/D̄", "‖Λ⁻¹d‖∞/D", "wall time (s)"]
    tally = ", ".join(f"{count} {outcome}" for outcome, count in sorted(counts.items()))
    return _table(header, rows) + f"\n{len(rows)} arms: {tally}; the runs of commit `{results['commit']}`.\n"


TABLES = {
    "paper-tracking": lambda: tracking_table("paper-tracking"),
    "paper-tracking-variants": variants_table,
    "paper-comparison": lambda: comparison_table("paper-comparison"),
    "paper-comparison-tight": lambda: comparison_table("paper-comparison-tight"),
    "hardware-single-link": hardware_table,
    "panda-box": lambda: comparison_table(
        "panda-box", COMPARISON_COLUMNS[:3] + COMPARISON_COLUMNS[3:4] + COMPARISON_COLUMNS[6:8] + ARM_COLUMNS
    ),
    "fr3-box": fr3_table,
    "speed": speed_table,
    "campaign": campaign_table,
    "campaign-worst": campaign_worst_table,
    "arm-catalogue": arm_catalogue_table,
}


def write_tables():
    """Write every table the pages include, rewritten only when its text changed."""
    folder = GENERATED / "tables"
    folder.mkdir(parents=True, exist_ok=True)
    for name, make in TABLES.items():
        path = folder / f"{name}.md"
        text = make()
        if not path.is_file() or path.read_text() != text:
            path.write_text(text)


REPLAYS = {"two-link.html": "replay-two-link", "panda-box.html": "replay-panda"}
"""The Meshcat recordings the site serves at ``replays/NAME`` (``html_extra_path``)."""


def copy_replays():
    """Copy each recording into ``_generated/extra/replays``, which the build copies to the site."""
    folder = GENERATED / "extra" / "replays"
    folder.mkdir(parents=True, exist_ok=True)
    for name, job in REPLAYS.items():
        source, target = GENERATED / job / name, folder / name
        if not target.is_file() or target.stat().st_mtime < source.stat().st_mtime:
            shutil.copy2(source, target)


def substitutions():
    """The figures the pages' prose quotes, as MyST substitutions (``{{ name }}``)."""
    values = {}
    for name in ("paper-tracking", "paper-tracking-off", "paper-tracking-gain-zero"):
        run = _proposed(name)
        key = name.replace("-", "_")
        values[f"{key}_max_h"] = _signed(run["max_constraint_value"])
        values[f"{key}_max_h_ref"] = _signed(run["max_reference_constraint_value"])
        values[f"{key}_switches"] = f"{run['mode_switches']:,}"
        values[f"{key}_max_position"] = f"{max(run['max_position']):.4f}"
        values[f"{key}_deviation"] = _number(run["max_tracking_deviation"], 2)
    values["campaign_runs"] = str(CAMPAIGN_RUNS)
    values["campaign_command"] = f"`safeadmit {' '.join(JOBS['campaign'])} --out CAMPAIGN`"
    return values


def _config_inited(app, config):
    generate()
    copy_replays()
    config.myst_substitutions = {**substitutions(), **config.myst_substitutions}


def setup(app):
    (GENERATED / "extra").mkdir(parents=True, exist_ok=True)
    app.connect("config-inited", _config_inited)
    return {"parallel_read_safe": True, "parallel_write_safe": True}
