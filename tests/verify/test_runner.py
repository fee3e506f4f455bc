"""Campaign runs: their identity, their confirmation runs, and the manifest that guards a folder."""

import dataclasses
import json
import os
import pickle

import numpy as np
import pytest
import yaml

from safeadmit_drake.errors import ScenarioError
from safeadmit_drake.scenario.load import dump_scenario, load_scenario
from safeadmit_drake.sweep.run import SweepPoint
from safeadmit_drake.verify import prepare
from safeadmit_drake.verify.runner import confirmation, manifest_differences, write_worst

SETUP, _ = prepare("paper-tracking", runs=2)
THETA = np.linspace(0.05, 0.95, SETUP.space.size)


def test_a_run_is_keyed_by_its_complete_scenario_and_controller():
    a = SETUP.run("proposed", THETA, "monte-carlo", "mc-000000")
    again = SETUP.run("proposed", THETA.copy(), "falsify-actual", "fa-proposed-actual-00003")
    assert a.key == again.key  # the same sample found twice is one run
    assert SETUP.run("ablf", THETA, "monte-carlo", "mc-000000").key != a.key
    assert SETUP.run("proposed", THETA * 0.9, "monte-carlo", "mc-000001").key != a.key
    assert yaml.safe_load(a.config_text)["controllers"] == ["proposed"]


@pytest.mark.parametrize("refined", [False, True])
@pytest.mark.parametrize("seed", range(5))
def test_the_drawn_scenario_a_worker_takes_is_what_the_runs_text_reads_back_as(seed, refined):
    """A worker skips reading the text; the scenario it takes is the text's, field for field."""
    theta = np.random.default_rng(seed).uniform(size=SETUP.space.size)
    run = SETUP.run("proposed", theta, "monte-carlo", f"mc-{seed:06d}", refined=refined)
    run = pickle.loads(pickle.dumps(run))  # as a worker process receives it
    taken = run.load()
    assert taken is not run.load()  # a copy: a run's changes stay its own
    read = SweepPoint.load(run)
    assert dataclasses.replace(taken, simulator=None) == dataclasses.replace(read, simulator=None)
    assert dump_scenario(taken) == dump_scenario(read) == run.config_text  # SimulatorConfig has no ==


def test_monte_carlo_sample_k_is_the_same_interaction_for_every_controller():
    proposed, ablf = list(SETUP.monte_carlo("proposed", 2)), list(SETUP.monte_carlo("ablf", 2))
    assert [run.theta for run in proposed] == [run.theta for run in ablf]
    assert [run.sample for run in proposed] == ["mc-000000", "mc-000001"]


def test_a_confirmation_runs_the_sample_100_times_finer():
    run = SETUP.run("proposed", THETA, "monte-carlo", "mc-000007")
    row = {**run.identity_row(), "controller": "proposed"}
    check = confirmation(SETUP, row)
    base = load_scenario("paper-tracking", config_text=run.config_text)
    fine = load_scenario("paper-tracking", config_text=check.config_text)
    assert fine.simulator.accuracy == base.simulator.accuracy * 0.01
    assert fine.witness_accuracy == base.witness_accuracy * 0.01
    assert fine.force == base.force and fine.bound == base.bound
    assert check.sample == "mc-000007-refined" and check.phase == "confirm-reference"


def test_the_manifest_names_what_differs():
    recorded = SETUP.manifest()
    assert manifest_differences(recorded, SETUP.manifest()) == []
    other, _ = prepare("paper-tracking", runs=2, seed=5)
    assert manifest_differences(recorded, other.manifest()) == ["--seed: 0 in the folder, 5 now"]
    broken, _ = prepare("paper-tracking", "switching-off", runs=2)
    differences = manifest_differences(recorded, broken.manifest())
    assert differences[0] == '--campaign: "within-assumptions" in the folder, "switching-off" now'


def test_only_a_guaranteed_reference_is_confirmed():
    from safeadmit_drake.verify.runner import beyond_tolerance

    crossing = {"error": "", "max_reference_constraint_value": "2e-5", "reference_tolerance": "1e-5"}
    assert beyond_tolerance({**crossing, "controller": "proposed"})
    assert not beyond_tolerance({**crossing, "controller": "invariance"})
    assert not beyond_tolerance({**crossing, "controller": "proposed", "reference_tolerance": "3e-5"})


def test_the_smallest_crossings_are_confirmed_first_up_to_the_limit():
    from safeadmit_drake.verify.runner import crossings_to_confirm

    def crossing(sample, value, controller="proposed", phase="monte-carlo"):
        return {
            "sample": sample,
            "controller": controller,
            "phase": phase,
            "error": "",
            "max_reference_constraint_value": str(value),
            "reference_tolerance": "1e-5",
        }

    rows = [crossing(f"mc-{k}", 1e-5 * (10 - k)) for k in range(8)]
    rows += [crossing("mc-x", 1e-3, phase="confirm-reference"), crossing("mc-y", 1e-3, controller="ablf")]
    rows.append(crossing("mc-z", 5e-6))  # inside its tolerance
    chosen = crossings_to_confirm(rows, limit=3)
    assert [row["sample"] for row in chosen] == ["mc-7", "mc-6", "mc-5"]


def test_a_campaigns_runs_are_submitted_as_they_are_made_chunk_by_chunk(tmp_path):
    import concurrent.futures
    import contextlib

    from safeadmit_drake.verify.runner import Runner, open_campaign

    class Recorder(concurrent.futures.Executor):
        def submit(self, fn, run):
            submitted.append(run.sample)
            future = concurrent.futures.Future()
            future.set_result({"error": "", "max_constraint_value": -0.1})
            return future

    submitted, progress = [], []

    def runs():
        for k, run in enumerate(SETUP.monte_carlo("proposed", 5)):
            assert len(submitted) == k  # each run went to the executor as soon as it was made
            assert len(folder.rows) >= k // 2 * 2  # and the runs of the chunks before it have their rows
            yield run

    with open_campaign(SETUP, tmp_path) as folder:
        executor = lambda: contextlib.nullcontext(Recorder())  # noqa: E731
        runner = Runner(folder, executor, progress=lambda *report: progress.append(report))
        runner.chunk = 2
        rows = runner.rows(runs(), "monte carlo", total=5)
        assert submitted == [f"mc-00000{k}" for k in range(5)] and len(rows) == 5
        assert [(done, total) for done, total, _, _ in progress] == [(k, 5) for k in range(1, 6)]
        # Again: every run is found in the folder, none submitted, each still counted by the progress.
        submitted.clear(), progress.clear()
        assert runner.rows(SETUP.monte_carlo("proposed", 5), "again", total=5) == rows
        assert submitted == [] and [done for done, *_ in progress] == [1, 2, 3, 4, 5]


def test_overrides_of_the_fields_the_assumptions_rest_on_are_named(tmp_path):
    from safeadmit_drake.verify.campaign import assumption_fields
    from safeadmit_drake.verify.verification import campaign_title

    assert {"proposed.gain_init", "proposed.switching_law"} <= set(assumption_fields())
    assert SETUP.changed_assumptions == ()
    assert campaign_title(SETUP) == "Campaign within-assumptions on paper-tracking"
    zero, _ = prepare("paper-tracking", runs=1, overrides=["proposed.gain_init=zero"])
    assert zero.changed_assumptions == ("proposed.gain_init=zero",)
    assert campaign_title(zero).endswith(
        ", with overrides that change its assumptions: proposed.gain_init=zero"
    )
    # The campaign that sets the gain to zero itself: the same --set changes nothing; the other value does.
    own, _ = prepare("paper-tracking", "gain-init-zero", runs=1, overrides=["proposed.gain_init=zero"])
    assert own.changed_assumptions == ()
    back, _ = prepare("paper-tracking", "gain-init-zero", runs=1, overrides=["proposed.gain_init=nominal"])
    assert back.changed_assumptions == ("proposed.gain_init=nominal",)
    config = tmp_path / "off.yaml"
    config.write_text("proposed: {switching_law: 'off'}\n")
    off, _ = prepare("paper-tracking", runs=1, config_file=config)
    assert off.changed_assumptions == ("proposed.switching_law=off",)


@pytest.mark.parametrize(
    "override",
    ["duration=5", "force.profile=paper-literal", "desired_position=[0, 0]", "disturbance.seed=3"],
)
def test_a_set_of_a_field_the_campaign_draws_is_refused(override):
    from safeadmit_drake.errors import ScenarioError

    with pytest.raises(ScenarioError, match="the campaign sets it anew in every run") as info:
        prepare("paper-tracking", runs=1, overrides=[override])
    assert info.value.field == override.partition("=")[0]


def test_a_set_that_the_samples_keep_is_accepted():
    setup, _ = prepare(
        "paper-tracking", runs=1, overrides=["disturbance.sample_rate=500", "bound.offset=[0.26, 0.36]"]
    )
    sample = load_scenario("paper-tracking", config_text=next(setup.monte_carlo("proposed", 1)).config_text)
    assert sample.disturbance.sample_rate == 500.0


def test_a_worst_case_whose_sample_file_was_removed_is_made_again_from_its_row(tmp_path):
    # A search's sample (theta off any Monte Carlo point), as a resume finds it in results.csv.
    theta = np.random.default_rng(5).random(SETUP.space.size) / 3.0
    run = SETUP.run("proposed", theta, "falsify-actual", "fa-proposed-actual-00003")
    row = json.loads(json.dumps(run.identity_row()))  # through the CSV's text, as read back
    command = write_worst(tmp_path, SETUP, row, "proposed-actual")
    assert (tmp_path / "worst" / "proposed-actual.yaml").read_text() == run.config_text
    assert (tmp_path / row["sample_file"]).read_text() == run.config_text
    assert command == f"safeadmit run paper-tracking --config {tmp_path / 'worst' / 'proposed-actual.yaml'}"

    edited = {**row, "theta": json.dumps([0.5] * SETUP.space.size)}
    with pytest.raises(ScenarioError) as info:
        write_worst(tmp_path, SETUP, edited, "proposed-actual")
    assert info.value.field == "--out" and "cannot be made again from its theta" in info.value.message


def test_a_worst_folder_that_is_a_link_is_refused_and_its_target_kept(tmp_path):
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    (elsewhere / "proposed-actual.yaml").write_text("mine")
    folder = tmp_path / "campaign"
    folder.mkdir()
    os.symlink(elsewhere, folder / "worst")
    run = SETUP.run("proposed", THETA, "monte-carlo", "mc-000000")
    with pytest.raises(ScenarioError) as info:
        write_worst(folder, SETUP, run.identity_row(), "proposed-actual")
    assert info.value.field == "--out" and str(folder / "worst") in info.value.message
    assert (elsewhere / "proposed-actual.yaml").read_text() == "mine"
