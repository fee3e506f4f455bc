"""Running a campaign: Monte Carlo samples, then a falsification search, every run kept on disk.

A campaign's folder (:func:`open_campaign`) is a sweep folder
(:class:`~safeadmit_drake.sweep.table.SweepFolder`) whose manifest is
``campaign.yaml``: the base scenario, the campaign, the seed. Each run is a
:class:`CampaignRun`, keyed by its sample's complete scenario and its
controller; its row is appended to ``results.csv`` as soon as it arrives,
and a run whose row is there is not run again, so an interrupted campaign
resumes, and a larger ``--runs`` or another controller extends it.

Monte Carlo sample ``k`` is the same interaction for every controller
(:func:`~safeadmit_drake.verify.sampling.monte_carlo_theta`). The
falsification (:func:`falsify`) maximizes the run's largest constraint
value over the campaign's cube with SciPy's ``differential_evolution``,
starting from the Monte Carlo's worst samples; each generation's runs go to
the executor together. Every sample's scenario is written to
``samples/ID.yaml``; ``safeadmit run SCENARIO --config samples/ID.yaml
--set controllers=[NAME]`` replays it.
"""

import concurrent.futures
import copy
import dataclasses
import functools
import hashlib
import itertools
import json
import pathlib

from safeadmit_drake.errors import ScenarioError
from safeadmit_drake.fields.domains import check_domains
from safeadmit_drake.outputs.folder import atomic_write_text, own_folder
from safeadmit_drake.outputs.run_files import PortableScenario
from safeadmit_drake.scenario.load import applied_settings, dump_scenario
from safeadmit_drake.simulation.metrics import VERDICT_COLUMNS
from safeadmit_drake.sweep.run import METRIC_COLUMNS, SweepPoint, run_point
from safeadmit_drake.sweep.table import SweepFolder, dump_manifest
from safeadmit_drake.verify.sampling import monte_carlo_theta

MANIFEST_NAME = "campaign.yaml"


MANIFEST_FIELDS = {
    "format": "the manifest format",
    "scenario": "the scenario",
    "config": "--config",
    "overrides": "--set",
    "campaign": "--campaign",
    "campaign_spec": "the campaign's ranges",
    "seed": "--seed",
    "base_scenario": "the resolved base scenario",
}
"""The fields of ``campaign.yaml``, each with the name a refusal gives it. The controllers,
``--runs`` and ``--falsify`` are not among them: a campaign grows by more of either."""


GUARANTEED_REFERENCE = ("proposed",)
"""Controllers whose reference carries a guarantee, the shrunken set of eq.errorset: their reference
is searched, its crossings confirmed and counted. The baselines' references (the raw admittance
reference of invariance control, the soft-clipped ones of ABLF, PPC and the CBF) promise nothing."""


SIMULATION_FAILED = "run failed: "
"""How a row's ``error`` begins when the simulation itself failed (see ``sweep.run_point``)."""


REFINEMENT = 0.01
"""A confirmation run's accuracies, as a fraction of the campaign's."""


MAX_CONFIRMATIONS = 20
"""Crossings confirmed per controller and call, the smallest first: a crossing no refined run has
cleared counts as a violation, so a campaign that breaks an assumption need not confirm them all."""


RUNS_PER_WORKER_PROCESS = 100
"""Runs a local worker process does before it is replaced (each diagram keeps some memory)."""


@dataclasses.dataclass(frozen=True)
class CampaignRun(SweepPoint):
    """One run of a campaign: a sample's complete scenario (``config_text``) and a controller.

    ``sample`` names the sample (``mc-000042``, ``fa-proposed-actual-0007``)
    and ``theta`` is its point of the unit cube. ``drawn`` is the sample's
    :class:`~safeadmit_drake.scenario.schema.Scenario` (what ``config_text`` reads
    back as) as a :class:`~safeadmit_drake.outputs.run_files.PortableScenario`:
    a worker takes it instead of reading the text again.
    """

    campaign: str = ""
    phase: str = "monte-carlo"
    sample: str = ""
    theta: tuple = ()
    drawn: object = dataclasses.field(default=None, compare=False, repr=False)

    def load(self):
        """The run's scenario: a copy of ``drawn``, checked, or else its text read (``SweepPoint.load``)."""
        if self.drawn is None:
            return super().load()
        scenario = copy.deepcopy(self.drawn.scenario)
        check_domains(scenario)
        return scenario

    @functools.cached_property
    def key(self):
        """A hash of the sample's complete scenario text and the controller."""
        text = f"{self.config_text}\ncontroller: {self.controller}\n"
        return hashlib.sha256(text.encode()).hexdigest()[:16]

    @property
    def sample_id(self):
        """The file stem of the sample: its scenario's hash."""
        return hashlib.sha256(self.config_text.encode()).hexdigest()[:16]

    def identity_row(self):
        """The columns that say which run this is (no scenario is loaded)."""
        return {
            "key": self.key,
            "scenario": self.scenario,
            "controller": self.controller,
            "campaign": self.campaign,
            "phase": self.phase,
            "sample": self.sample,
            "sample_file": f"samples/{self.sample_id}.yaml",
            "theta": json.dumps(list(self.theta)),  # each float as its repr, which reads back exactly
        }


def columns(axes):
    """The CSV header of a campaign with ``axes`` task axes."""
    positions = [f"max_position_{i}" for i in range(1, axes + 1)]
    identity = ["key", "scenario", "controller", "campaign", "phase", "sample", "sample_file", "theta"]
    return [*identity, *METRIC_COLUMNS, *VERDICT_COLUMNS, *positions, "error"]


def manifest_differences(recorded, wanted):
    """What differs between two campaign manifests, one phrase per field."""
    if not isinstance(recorded, dict):
        recorded = {}
    differences = []
    for field, label in MANIFEST_FIELDS.items():
        old, new = recorded.get(field), wanted.get(field)
        if old == new:
            continue
        if field in ("config", "campaign_spec", "base_scenario"):
            if not differences:
                differences.append(f"{label}: another text")
        else:
            differences.append(f"{label}: {json.dumps(old)} in the folder, {json.dumps(new)} now")
    return differences


@dataclasses.dataclass
class CampaignSetup:
    """Everything a campaign's runs are made from.

    ``scenario`` is the SCENARIO argument (a name or a file), ``base`` the
    loaded base scenario (campaign overrides and ``--set`` applied),
    ``space`` its :class:`~safeadmit_drake.verify.sampling.SampleSpace`.
    ``config_file`` is the ``--config`` path (its text is ``config_text``)
    and ``changed_assumptions`` the ``path=value`` of each field its
    campaign's assumptions rest on that ``--config`` or ``--set`` changed.
    Neither is in the manifest: a campaign is its texts and settings.
    """

    scenario: str
    campaign_name: str
    campaign: object
    base: object
    space: object
    seed: int
    config_text: str = None
    overrides: tuple = ()
    config_file: str = None
    changed_assumptions: tuple = ()

    def settings(self):
        """What the campaign applied, as its ``summary.json`` records it."""
        return {
            **applied_settings(self.scenario, self.config_file, self.overrides),
            "campaign": self.campaign_name,
            "campaign_overrides": list(self.campaign.overrides),
            "seed": self.seed,
            "changed_assumptions": list(self.changed_assumptions),
        }

    def manifest(self):
        return {
            "format": 1,
            "scenario": self.scenario,
            "config": self.config_text,
            "overrides": list(self.overrides),
            "campaign": self.campaign_name,
            "campaign_spec": dump_manifest(dataclasses.asdict(self.campaign)),
            "seed": self.seed,
            "base_scenario": dump_scenario(self.base),
        }

    def run(self, controller, theta, phase, sample, refined=False):
        """The :class:`CampaignRun` of ``controller`` on the sample at ``theta``.

        ``refined`` runs it with the integrator's and the witnesses' accuracy
        times :data:`REFINEMENT` (:func:`confirmation`).
        """
        scenario = self.space.scenario(theta)
        scenario.controllers = [controller]
        if refined:
            scenario.witness_accuracy = REFINEMENT * (
                scenario.witness_accuracy or scenario.simulator.accuracy
            )
            scenario.simulator.accuracy *= REFINEMENT
        return CampaignRun(
            scenario=self.scenario,
            controller=controller,
            config_text=dump_scenario(scenario),
            campaign=self.campaign_name,
            phase=phase,
            sample=sample,
            theta=tuple(float(value) for value in theta),
            drawn=PortableScenario(scenario),
        )

    def monte_carlo(self, controller, runs):
        """The first ``runs`` Monte Carlo runs of ``controller``, made one by one as they are iterated."""
        for k in range(runs):
            theta = monte_carlo_theta(self.seed, k, self.space.size)
            yield self.run(controller, theta, "monte-carlo", f"mc-{k:06d}")


def open_campaign(setup, out_dir):
    """The campaign's folder, to use in a ``with`` block (locked; the manifest checked or written)."""
    return SweepFolder(
        out_dir,
        setup.manifest(),
        columns(setup.space.m),
        manifest_name=MANIFEST_NAME,
        differences=manifest_differences,
    )


class Runner:
    """Runs campaign runs on an executor, writing each sample file and row as it comes.

    Parameters
    ----------
    folder : SweepFolder
        The open campaign folder.
    executor_factory : callable
        ``() -> context manager yielding a concurrent.futures.Executor``;
        called once per :data:`RUNS_PER_WORKER_PROCESS` × workers runs, so
        local worker processes are replaced.
    workers : int
        How many runs go to one executor before it is replaced.
    progress : callable, optional
        ``(done, total, violations, label)`` after each run of a call to
        :meth:`rows`, new or found in the folder: ``done`` of its ``total``
        runs are accounted for, ``violations`` of them judged unsafe.
    """

    def __init__(self, folder, executor_factory, workers=1, progress=None):
        self.folder = folder
        self.executor_factory = executor_factory
        self.chunk = RUNS_PER_WORKER_PROCESS * max(workers, 1)
        self.progress = progress
        self.computed = 0
        own_folder(folder.path / "samples")

    def rows(self, runs, label="", total=None):
        """The rows of ``runs`` (in order), running those the folder does not hold.

        ``runs`` is any iterable (:meth:`CampaignSetup.monte_carlo` makes
        each run as it is asked for), taken in chunks of one executor's runs:
        each run is submitted as soon as it is made and its sample file
        written, each row written as soon as its run is back, and a chunk's
        runs finish before the next chunk is made, so the first run starts
        once it is made, however many follow. ``total`` is the runs' count
        for the progress (default ``len(runs)``).
        """
        total = len(runs) if total is None else total
        keys, count = [], {"done": 0, "violations": 0}

        def account(row):
            count["done"] += 1
            count["violations"] += row.get("verdict") == "unsafe"
            if self.progress:
                self.progress(count["done"], total, count["violations"], label)

        def record(future, run):
            try:
                row = {**future.result(), **run.identity_row()}
            except Exception as error:  # e.g. a worker process died
                row = {**run.identity_row(), "error": f"{type(error).__name__}: {error}"}
            self.folder.append(row)
            self.computed += 1
            account(row)

        iterator = iter(runs)
        for first in iterator:
            chunk = itertools.chain([first], itertools.islice(iterator, self.chunk - 1))
            with self.executor_factory() as executor:
                futures, submitted, repeats = {}, set(), 0
                try:
                    for run in chunk:
                        self._write_sample(run)
                        keys.append(run.key)
                        if self.finished(run.key):
                            account(self.folder.rows[run.key])
                        elif run.key in submitted:  # the same sample twice: one run
                            repeats += 1
                        else:
                            futures[executor.submit(run_point, run)] = run
                            submitted.add(run.key)
                        for future in [future for future in futures if future.done()]:
                            record(future, futures.pop(future))
                    for future in concurrent.futures.as_completed(list(futures)):
                        record(future, futures.pop(future))
                finally:
                    for future in futures:
                        future.cancel()
            count["done"] += repeats
        return [self.folder.rows[key] for key in keys]

    def finished(self, key):
        """Whether the folder holds ``key``'s outcome: its figures, or the failure of its simulation.

        A simulation that failed (``run failed: …``) fails again, so it is
        not repeated; a run lost to its worker (a crash, an interruption) is.
        """
        row = self.folder.rows.get(key)
        return row is not None and (not row["error"] or row["error"].startswith(SIMULATION_FAILED))

    def _write_sample(self, run):
        path = self.folder.path / "samples" / f"{run.sample_id}.yaml"
        if not path.exists():
            atomic_write_text(path, run.config_text)


def cell_number(value, default=None):
    """A CSV cell or a metric as a float; ``default`` when empty."""
    if value is None or value == "":
        return default
    return float(value)


def crosses_beyond_tolerance(row):
    """Whether a completed row's reference crossed its bound by more than its tolerance."""
    value = cell_number(row.get("max_reference_constraint_value")) if not row.get("error") else None
    return value is not None and value > (cell_number(row.get("reference_tolerance")) or 0.0)


def beyond_tolerance(row):
    """Whether a completed row's guaranteed reference crossed its bound by more than its tolerance."""
    return row["controller"] in GUARANTEED_REFERENCE and crosses_beyond_tolerance(row)


def crossings_to_confirm(rows, limit=MAX_CONFIRMATIONS):
    """The rows whose crossing a refined run should check: per controller, the ``limit`` smallest.

    Rows of confirmation runs are left out.
    """
    chosen = []
    for controller in dict.fromkeys(row["controller"] for row in rows):
        crossing = [
            row
            for row in rows
            if row["controller"] == controller
            and row["phase"] != "confirm-reference"
            and beyond_tolerance(row)
        ]
        crossing.sort(key=lambda row: cell_number(row["max_reference_constraint_value"]))
        chosen += crossing[:limit]
    return chosen


def confirmation(setup, row):
    """The run that confirms a reference crossing: the same sample, 100 times finer accuracies.

    Drake tests a witness's sign at step ends, so a guard that rises above
    zero and falls back inside one step switches nothing: the reference then
    crosses its bound between two steps by up to its curvature × step² / 8.
    A crossing that the refined run (shorter steps, a smaller isolation
    window) does not repeat is of the integration, not of the law.
    """
    theta = json.loads(row["theta"])
    return setup.run(row["controller"], theta, "confirm-reference", f"{row['sample']}-refined", refined=True)


def write_worst(folder_path, setup, row, name):
    """Write the worst row's sample to ``worst/NAME.yaml``; return the replay command.

    The sample is made again from the row's ``theta``, as its run was, and
    checked against its file name (its scenario's hash); a missing
    ``samples/`` file is written again.

    Raises
    ------
    ScenarioError
        Naming ``--out`` when the row's sample cannot be made again (a row
        edited by hand or written by another version of the campaign).
    """
    folder = pathlib.Path(folder_path)
    run = setup.run(row["controller"], json.loads(row["theta"]), row["phase"], row["sample"])
    if run.identity_row()["sample_file"] != row["sample_file"]:
        raise ScenarioError(
            "--out",
            f"the run {row['sample']} of {folder / 'results.csv'} cannot be made again from its theta "
            f"(not {row['sample_file']}); run the campaign into a new folder",
        )
    source = own_folder(folder / "samples") / f"{run.sample_id}.yaml"
    if not source.exists():
        atomic_write_text(source, run.config_text)
    target = own_folder(folder / "worst") / f"{name}.yaml"
    atomic_write_text(target, run.config_text)
    return f"safeadmit run {setup.scenario} --config {target}"
