"""Writes a run's outputs: ``summary.json``, time series, tables and figures.

Each controller's results are written as soon as its run finishes, so an
interrupted multi-controller run keeps what it finished. Every file is
written under a temporary name and renamed (:mod:`safeadmit_drake.results_folder`),
and ``manifest.json`` lists the files the run wrote. A new run into the
same folder first removes the files of the earlier run's manifest, so no
stale output stays beside the new summary; a folder that holds files no
run wrote is refused unless ``overwrite``, which removes its top-level files.

``summary.json`` is strict JSON: a number that is not finite is written as
``null`` and its path and value are listed in the run's ``null_reasons``.
"""

import csv
import io
import json
import math
import pathlib

import numpy as np

from safeadmit_drake import plotting
from safeadmit_drake.errors import ScenarioError
from safeadmit_drake.metrics import SCALAR_METRICS, summarize
from safeadmit_drake.results_folder import LOCK_NAME, atomic_path, atomic_write_text
from safeadmit_drake.scenarios import dump_scenario

TABLE_COLUMNS = SCALAR_METRICS
MANIFEST_NAME = "manifest.json"


def strict_json(value, path="", reasons=None):
    """``value`` with every non-finite float replaced by None; ``reasons[path] = "nan"`` etc."""
    if isinstance(value, dict):
        return {key: strict_json(item, f"{path}.{key}" if path else str(key), reasons)
                for key, item in value.items()}
    if isinstance(value, (list, tuple)):
        return [strict_json(item, f"{path}[{i}]", reasons) for i, item in enumerate(value)]
    if isinstance(value, np.ndarray):
        return strict_json(value.tolist(), path, reasons)
    if isinstance(value, np.generic):
        value = value.item()
    if isinstance(value, float) and not math.isfinite(value):
        if reasons is not None:
            reasons[path] = str(value)
        return None
    return value


class RunWriter:
    """Collects the runs of one scenario into ``out_dir``.

    Parameters
    ----------
    out_dir : path-like
    scenario : Scenario
    overwrite : bool
        Accept a folder that holds files no run wrote, and remove them.

    Raises
    ------
    ScenarioError
        Naming ``--out`` when the folder holds files no run wrote and
        ``overwrite`` is false; nothing is removed then.
    """

    def __init__(self, out_dir, scenario, overwrite=False):
        self.out = pathlib.Path(out_dir)
        self.out.mkdir(parents=True, exist_ok=True)
        _clear_earlier_outputs(self.out, overwrite)
        self.scenario = scenario
        self.results = []
        self.files = []
        self.summary = {"scenario": scenario.name, "runs": {}}
        self._write("scenario.yaml", lambda tmp: tmp.write_text(dump_scenario(scenario)))

    def add(self, result):
        """Write one controller's time series, figures and summary entry; return the entry."""
        name = result.controller
        self.results.append(result)
        run = summarize(result, self.scenario)
        reasons = {}
        run = strict_json(run, reasons=reasons)
        if reasons:
            run["null_reasons"] = reasons
        self.summary["runs"][name] = run
        self._write(f"{name}.npz", result.save_npz)
        if run["status"] == "completed":
            self._write(
                f"{name}_tracking.png", lambda tmp: plotting.plot_tracking(result, self.scenario, tmp)
            )
            self._write(
                f"{name}_admittance.png",
                lambda tmp: plotting.plot_admittance_profile(result, self.scenario, tmp),
            )
            self._write(f"{name}_forces.png", lambda tmp: plotting.plot_forces(result, tmp))
        self._write("summary.json", lambda tmp: tmp.write_text(_dumps(self.summary)))
        return run

    def finish(self):
        """Write the comparison table and, for several finished controllers, comparison figures."""
        rows = list(self.summary["runs"].items())
        self._write("comparison.csv", lambda tmp: tmp.write_text(_comparison_csv(rows)))
        self._write("comparison.md", lambda tmp: tmp.write_text(format_table(rows)))
        finished = [r for r in self.results if self.summary["runs"][r.controller]["status"] == "completed"]
        if len(finished) > 1:
            names = ("comparison_trajectories.png", "comparison_control.png")
            with atomic_path(self.out / names[0]) as trajectories:
                with atomic_path(self.out / names[1]) as control:
                    plotting.plot_comparison(finished, self.scenario, trajectories, control)
            self._record(*names)

    def _write(self, name, write):
        """Write ``name`` through a temporary file, then list it in the manifest if it was written."""
        with atomic_path(self.out / name) as tmp:
            write(tmp)
        if (self.out / name).exists():
            self._record(name)

    def _record(self, *names):
        self.files.extend(name for name in names if name not in self.files)
        manifest = {"scenario": self.scenario.name, "files": self.files}
        atomic_write_text(self.out / MANIFEST_NAME, json.dumps(manifest, indent=2))


def _clear_earlier_outputs(out, overwrite):
    """Remove the files of the earlier run's manifest; refuse or remove any other file."""
    earlier = []
    manifest = out / MANIFEST_NAME
    if manifest.exists():
        try:
            earlier = list(json.loads(manifest.read_text())["files"]) + [MANIFEST_NAME]
        except (ValueError, KeyError, TypeError):
            earlier = []
    others = sorted(
        entry.name
        for entry in out.iterdir()
        if entry.name not in earlier and entry.name != LOCK_NAME and not _is_temporary(entry.name)
    )
    if others and not overwrite:
        shown = ", ".join(others[:5]) + (", …" if len(others) > 5 else "")
        raise ScenarioError(
            "--out",
            f"{out} holds files no run wrote ({shown}); choose an empty folder, or pass --overwrite "
            "to remove its files",
        )
    temporary = [entry.name for entry in out.iterdir() if _is_temporary(entry.name)]
    for name in earlier + temporary + (others if overwrite else []):
        path = out / name
        if path.is_file() or path.is_symlink():
            path.unlink()


def _is_temporary(name):
    return name.startswith(".") and ".tmp" in name


def _dumps(summary):
    return json.dumps(summary, indent=2, allow_nan=False)


def _comparison_csv(rows):
    stream = io.StringIO()
    writer = csv.writer(stream, lineterminator="\n")
    writer.writerow(["controller", "status", *TABLE_COLUMNS])
    for name, run in rows:
        writer.writerow([name, run["status"], *(run.get(key) for key in TABLE_COLUMNS)])
    return stream.getvalue()


def _cell(value):
    if value is None:
        return "–"
    if isinstance(value, int):
        return str(value)
    return f"{value:.4g}"


def format_table(rows):
    """Markdown table of :data:`TABLE_COLUMNS` for ``(controller, summary)`` rows; failed runs say so."""
    lines = [
        "| controller | " + " | ".join(TABLE_COLUMNS) + " |",
        "|---" * (len(TABLE_COLUMNS) + 1) + "|",
    ]
    for name, run in rows:
        if run.get("status") == "failed":
            lines.append(f"| {name} | failed: {run['failure']} |" + " |" * (len(TABLE_COLUMNS) - 1))
            continue
        lines.append(f"| {name} | " + " | ".join(_cell(run.get(k)) for k in TABLE_COLUMNS) + " |")
    return "\n".join(lines) + "\n"
