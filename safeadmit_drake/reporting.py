"""Writes a run's outputs: ``summary.json``, time series, tables and figures.

Each controller's results are written as soon as its run finishes, so an
interrupted multi-controller run keeps what it finished. Every file is
written under a temporary name and renamed (:mod:`safeadmit_drake.results_folder`),
and ``manifest.json`` lists the files the run wrote (each from just before
it is renamed into place, so a stopped run leaves none unlisted). A new run into the
same folder first removes the files of the earlier run's manifest, so no
stale output stays beside the new summary; a folder that holds files no
run wrote is refused unless ``overwrite``, which removes its top-level files.

``summary.json`` is strict JSON: a number that is not finite is written as
``null`` and its path and value are listed in the run's ``null_reasons``.

A run's own files can be made in other processes: :func:`stage_run` (or
:func:`simulate_and_stage`, which also simulates) summarizes it and writes
its series under a temporary name, and :func:`render_run_figure` draws
each of its figures, one task each; :func:`render_run` does all of it
here. They return a picklable :class:`RenderedRun` and the staged files,
which :meth:`RunWriter.add_rendered` renames into place and records. Given
each run's position, the writer keeps ``summary.json``, the tables, the
comparison figures and the manifest in that order whatever order the runs
arrive in.
"""

import copy
import csv
import dataclasses
import io
import itertools
import json
import math
import os
import pathlib

import numpy as np

from safeadmit_drake.errors import ScenarioError
from safeadmit_drake.metrics import SCALAR_METRICS, summarize
from safeadmit_drake.results_folder import LOCK_NAME, atomic_path, atomic_write_text
from safeadmit_drake.scenarios import dump_scenario

TABLE_COLUMNS = SCALAR_METRICS
MANIFEST_NAME = "manifest.json"
COMPARISON_FIGURES = ("comparison_trajectories.png", "comparison_control.png")
"""The figures of several finished runs together, written by :meth:`RunWriter.finish`."""
RUN_FIGURES = ("tracking", "admittance", "forces")
"""A completed run's figures, ``CONTROLLER_FIGURE.png``, in the order the manifest lists them."""

_RENDER_SERIALS = itertools.count()
"""Numbers the temporary files of this process's renderings (:func:`_temporary_path`)."""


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


@dataclasses.dataclass
class RenderedRun:
    """One finished run, its files written under temporary names (see :func:`render_run`).

    Attributes
    ----------
    controller : str
    entry : dict
        Its entry of ``summary.json``.
    staged : list of (str, str)
        ``(name, temporary name)`` of each file written, in the folder, in
        the order the manifest lists them.
    result : SimulationResult
        The run's resampled series and design only (no per-step record or
        figures of the arm): what its figures and the comparison figures draw.
    """

    controller: str
    entry: dict
    staged: list
    result: object

    @property
    def failure(self):
        return self.result.failure

    def remove_staged(self, out_dir):
        """Remove the files staged so far under their temporary names."""
        for _, tmp in self.staged:
            (pathlib.Path(out_dir) / tmp).unlink(missing_ok=True)


def stage_run(out_dir, scenario, result):
    """Summarize ``result`` and write its series into ``out_dir`` under a temporary name.

    The temporary names are hidden, with this process's id, like those of
    :func:`~safeadmit_drake.results_folder.atomic_path`, so a writer stopped
    before :meth:`RunWriter.add_rendered` leaves only files that the next
    run into the folder removes.

    Returns
    -------
    RenderedRun
        Its figures not drawn yet (:func:`render_run_figure`).
    """
    out = pathlib.Path(out_dir)
    name = result.controller
    entry = summarize(result, scenario)
    reasons = {}
    entry = strict_json(entry, reasons=reasons)
    if reasons:
        entry["null_reasons"] = reasons
    final = f"{name}.npz"
    tmp = _temporary_path(out / final, next(_RENDER_SERIALS))
    try:
        result.save_npz(tmp)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise
    return RenderedRun(name, entry, [(final, tmp.name)], _series_only(result))


def render_run_figure(out_dir, scenario, result, figure):
    """Draw the figure ``figure`` of :data:`RUN_FIGURES` of a completed run under a temporary name.

    ``result`` is the run's :class:`~safeadmit_drake.simulate.SimulationResult`
    or its resampled series (:attr:`RenderedRun.result`), ``scenario`` a
    Scenario or :class:`PortableScenario`. Returns ``(name, temporary
    name)``, or None when the run has no such figure (the admittance profile
    of a controller without adaptive gains).
    """
    from safeadmit_drake import plotting  # matplotlib only where figures are drawn

    scenario = _unwrapped(scenario)
    final = f"{result.controller}_{figure}.png"
    tmp = _temporary_path(pathlib.Path(out_dir) / final, next(_RENDER_SERIALS))
    draw = {
        "tracking": lambda: plotting.plot_tracking(result, scenario, tmp),
        "admittance": lambda: plotting.plot_admittance_profile(result, scenario, tmp),
        "forces": lambda: plotting.plot_forces(result, tmp),
    }[figure]
    try:
        draw()
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise
    return (final, tmp.name) if tmp.exists() else None


def render_run(out_dir, scenario, result):
    """:func:`stage_run`, then every figure of :data:`RUN_FIGURES` here, one after another.

    Returns
    -------
    RenderedRun
    """
    rendered = stage_run(out_dir, scenario, result)
    if rendered.entry["status"] != "completed":
        return rendered
    try:
        for figure in RUN_FIGURES:
            staged = render_run_figure(out_dir, scenario, result, figure)
            if staged is not None:
                rendered.staged.append(staged)
    except BaseException:
        rendered.remove_staged(out_dir)
        raise
    return rendered


def simulate_and_stage(out_dir, scenario, controller):
    """Simulate one controller of ``scenario``, then :func:`stage_run`.

    Made for a worker process: give it the scenario as a
    :class:`PortableScenario`; its result pickles, and it imports the
    simulator only when called.
    """
    from safeadmit_drake.simulate import simulate

    scenario = _unwrapped(scenario)
    try:
        result = simulate(scenario, controller)
    except ScenarioError as error:
        raise _PicklableScenarioError(error.field, error.message) from None
    return stage_run(out_dir, scenario, result)


def render_comparison_figure(out_dir, scenario, results, name):
    """Draw the comparison figure ``name`` of :data:`COMPARISON_FIGURES` under a temporary name.

    ``results`` are the finished runs in their order, ``scenario`` a
    Scenario or :class:`PortableScenario`. Returns ``(name, temporary
    name)``, for :meth:`RunWriter.finish`.
    """
    from safeadmit_drake import plotting  # matplotlib only where figures are drawn

    scenario = _unwrapped(scenario)
    tmp = _temporary_path(pathlib.Path(out_dir) / name, next(_RENDER_SERIALS))
    try:
        if name == COMPARISON_FIGURES[0]:
            plotting.plot_comparison_trajectories(results, scenario, tmp)
        else:
            plotting.plot_comparison_control(results, tmp)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise
    return name, tmp.name


def submit_comparison_figures(executor, out_dir, scenario, results):
    """Each of :data:`COMPARISON_FIGURES` of ``results`` as an ``executor`` task; none for fewer than two.

    ``results`` are the completed runs' series in their order; the tasks
    return what :meth:`RunWriter.finish` renames into place.
    """
    if len(results) < 2:
        return []
    portable = PortableScenario(_unwrapped(scenario))
    return [executor.submit(render_comparison_figure, out_dir, portable, results, figure)
            for figure in COMPARISON_FIGURES]


class PortableScenario:
    """A scenario that pickles whole, to send to a worker process.

    Drake's ``SimulatorConfig`` does not pickle; it travels as its fields
    and is rebuilt on arrival. ``scenario`` is the scenario itself.
    """

    def __init__(self, scenario):
        self.scenario = scenario

    def __reduce__(self):
        simulator = self.scenario.simulator
        fields = {field.name: getattr(simulator, field.name) for field in type(simulator).__fields__}
        bare = copy.copy(self.scenario)
        bare.simulator = None
        return _rebuilt_scenario, (bare, type(simulator), fields)


def _rebuilt_scenario(bare, simulator_type, fields):
    bare.simulator = simulator_type(**fields)
    return PortableScenario(bare)


def _unwrapped(scenario):
    return scenario.scenario if isinstance(scenario, PortableScenario) else scenario


class _PicklableScenarioError(ScenarioError):
    """A :class:`ScenarioError` that unpickles as one (``ScenarioError.__init__`` takes two arguments)."""

    def __reduce__(self):
        return ScenarioError, (self.field, self.message)


def _temporary_path(path, serial):
    """A temporary name beside ``path``, of this process and its ``serial``-th :func:`render_run`.

    Hidden and with ``.tmp`` in it, as those of
    :func:`~safeadmit_drake.results_folder.atomic_path`, so the next run into
    the folder removes it; unique, so two runs of one controller in one
    process never share it.
    """
    return path.with_name(f".{path.stem}.{os.getpid()}-{serial}.tmp{path.suffix}")


def _series_only(result):
    """``result`` without what the figures do not draw, so it is small to send."""
    return dataclasses.replace(result, step_time=None, step_signals={}, figures={})


class RunWriter:
    """Collects the runs of one scenario into ``out_dir``.

    Parameters
    ----------
    out_dir : path-like
    scenario : Scenario
    overwrite : bool
        Accept a folder that holds files no run wrote, and remove them.
    settings : dict, optional
        What the command applied to the scenario
        (:func:`~safeadmit_drake.scenarios.applied_settings`), recorded as
        ``settings`` in ``summary.json`` (None when not given).

    Raises
    ------
    ScenarioError
        Naming ``--out`` when the folder holds files no run wrote and
        ``overwrite`` is false; nothing is removed then.
    """

    def __init__(self, out_dir, scenario, overwrite=False, settings=None):
        self.out = pathlib.Path(out_dir)
        self.out.mkdir(parents=True, exist_ok=True)
        _clear_earlier_outputs(self.out, overwrite)
        self.scenario = scenario
        self.summary = {"scenario": scenario.name, "settings": settings, "runs": {}}
        self._runs = {}  # position -> RenderedRun
        self._writer_files = []
        self._write("scenario.yaml", lambda tmp: tmp.write_text(dump_scenario(scenario)))

    @property
    def results(self):
        """The added runs' results (resampled series only), in the order of their positions."""
        return [run.result for run in self._ordered_runs()]

    def _ordered_runs(self):
        return [self._runs[position] for position in sorted(self._runs)]

    def add(self, result):
        """Write one controller's time series, figures and summary entry; return the entry."""
        return self.add_rendered(render_run(self.out, self.scenario, result))

    def add_rendered(self, rendered, position=None):
        """Move a :func:`render_run`'s files into place, record them and rewrite ``summary.json``.

        ``position`` orders the run among the others in the summary, the
        tables, the comparison figures and the manifest (default: after every
        run added so far). Returns the run's summary entry.
        """
        if position is None:
            position = max(self._runs, default=-1) + 1
        self._runs[position] = rendered
        # The manifest lists the files before they are renamed into place: a writer stopped in between
        # leaves a listed name that does not exist yet, never a file that no manifest lists.
        self._record()
        for final, tmp in rendered.staged:
            os.replace(self.out / tmp, self.out / final)
        self.summary["runs"] = {run.controller: run.entry for run in self._ordered_runs()}
        self._write("summary.json", lambda tmp: tmp.write_text(_dumps(self.summary)))
        return rendered.entry

    def finish(self, figures=None):
        """Write the comparison table and, for several finished controllers, comparison figures.

        The figures are drawn here, after the tables, unless ``figures`` are
        their tasks, submitted already (:func:`submit_comparison_figures`),
        whose results are awaited here.
        """
        rows = list(self.summary["runs"].items())
        finished = [run.result for run in self._ordered_runs() if run.entry["status"] == "completed"]
        if len(finished) > 1:
            self._record("comparison.csv", "comparison.md", *COMPARISON_FIGURES)
        self._write("comparison.csv", lambda tmp: tmp.write_text(_comparison_csv(rows)))
        self._write("comparison.md", lambda tmp: tmp.write_text(format_table(rows)))
        if figures is not None:
            staged = [figure.result() for figure in figures]
        elif len(finished) > 1:
            staged = [render_comparison_figure(self.out, self.scenario, finished, figure)
                      for figure in COMPARISON_FIGURES]
        else:
            staged = []
        for name, tmp in staged:
            os.replace(self.out / tmp, self.out / name)

    def remove_temporary(self):
        """Remove the temporary files in the folder, such as those of runs that never arrived."""
        for entry in self.out.iterdir():
            if _is_temporary(entry.name) and entry.is_file():
                entry.unlink(missing_ok=True)

    def _write(self, name, write):
        """List ``name`` in the manifest, then write it through a temporary file.

        Listed first: a writer stopped in between leaves a listed name that
        does not exist yet, which the next run into the folder passes over,
        never a file that no manifest lists, which it would refuse.
        """
        self._record(name)
        with atomic_path(self.out / name) as tmp:
            write(tmp)

    def _record(self, *names):
        """Rewrite the manifest, after listing ``names`` among the files the writer makes itself."""
        self._writer_files.extend(name for name in names if name not in self._writer_files)
        manifest = {"scenario": self.scenario.name, "files": self.files}
        atomic_write_text(self.out / MANIFEST_NAME, json.dumps(manifest, indent=2))

    @property
    def files(self):
        """The files written, as the manifest lists them.

        In the order in which adding the runs one after another, by
        position, writes them: ``scenario.yaml``, each run's files with
        ``summary.json`` after the first run's, then the comparison files.
        """
        ordered = [name for name in self._writer_files if name == "scenario.yaml"]
        for i, position in enumerate(sorted(self._runs)):
            ordered += [final for final, _ in self._runs[position].staged]
            if i == 0 and "summary.json" in self._writer_files:
                ordered.append("summary.json")
        ordered += [name for name in self._writer_files if name not in ("scenario.yaml", "summary.json")]
        return list(dict.fromkeys(ordered))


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
