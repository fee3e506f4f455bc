"""Writes a run's outputs: ``summary.json``, time series, tables and figures.

Each controller's results are written as soon as its run finishes, so an
interrupted multi-controller run keeps what it finished.
"""

import csv
import json
import pathlib

import numpy as np

from safeadmit_drake import plotting
from safeadmit_drake.metrics import SCALAR_METRICS, summarize
from safeadmit_drake.scenarios import dump_scenario

TABLE_COLUMNS = SCALAR_METRICS


def _json_default(value):
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, np.ndarray):
        return value.tolist()
    raise TypeError(f"cannot serialize {type(value).__name__}")


class RunWriter:
    """Collects the runs of one scenario into ``out_dir``."""

    def __init__(self, out_dir, scenario):
        self.out = pathlib.Path(out_dir)
        self.out.mkdir(parents=True, exist_ok=True)
        self.scenario = scenario
        self.results = []
        self.summary = {"scenario": scenario.name, "runs": {}}
        (self.out / "scenario.yaml").write_text(dump_scenario(scenario))

    def add(self, result):
        """Write one controller's time series, figures and summary entry."""
        name = result.controller
        self.results.append(result)
        self.summary["runs"][name] = summarize(result, self.scenario)
        result.save_npz(self.out / f"{name}.npz")
        plotting.plot_tracking(result, self.scenario, self.out / f"{name}_tracking.png")
        plotting.plot_admittance_profile(result, self.scenario, self.out / f"{name}_admittance.png")
        plotting.plot_forces(result, self.out / f"{name}_forces.png")
        self._write_summary()
        return self.summary["runs"][name]

    def finish(self):
        """Write the comparison table and, for several controllers, comparison figures."""
        self._write_tables()
        if len(self.results) > 1:
            plotting.plot_comparison(
                self.results,
                self.scenario,
                self.out / "comparison_trajectories.png",
                self.out / "comparison_control.png",
            )

    def _write_summary(self):
        text = json.dumps(self.summary, indent=2, default=_json_default, allow_nan=True)
        path = self.out / "summary.json"
        tmp = path.with_suffix(".json.tmp")
        tmp.write_text(text)
        tmp.replace(path)

    def _write_tables(self):
        rows = [(name, run) for name, run in self.summary["runs"].items()]
        with open(self.out / "comparison.csv", "w", newline="") as stream:
            writer = csv.writer(stream)
            writer.writerow(["controller", *TABLE_COLUMNS])
            for name, run in rows:
                writer.writerow([name, *(run.get(key) for key in TABLE_COLUMNS)])
        (self.out / "comparison.md").write_text(format_table(rows))


def _cell(value):
    if value is None:
        return "–"
    if isinstance(value, int):
        return str(value)
    return f"{value:.4g}"


def format_table(rows):
    """Markdown table of :data:`TABLE_COLUMNS` for ``(controller, summary)`` rows."""
    lines = [
        "| controller | " + " | ".join(TABLE_COLUMNS) + " |",
        "|---" * (len(TABLE_COLUMNS) + 1) + "|",
    ]
    for name, run in rows:
        lines.append(f"| {name} | " + " | ".join(_cell(run.get(k)) for k in TABLE_COLUMNS) + " |")
    return "\n".join(lines) + "\n"
