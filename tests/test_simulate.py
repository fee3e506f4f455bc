"""The per-step record: metrics independent of the log, and failed runs reported as failed."""

import json
import sys

import numpy as np
import pytest

from safeadmit_drake.cli import main
from safeadmit_drake.diagrams import continuous as diagrams
from safeadmit_drake.scenario.load import load_scenario
from safeadmit_drake.simulation.metrics import max_box_violation, summarize
from safeadmit_drake.simulation.simulate import resample, simulate
from safeadmit_drake.systems.interaction_force import InteractionForce

UNSAFE = ["duration=16", "proposed.switching_law=off"]
"""The arm leaves the box between 10 s and 16 s."""


def _summary(*overrides):
    scenario = load_scenario("paper-tracking", overrides=list(overrides))
    result = simulate(scenario)
    return result, summarize(result, scenario)


def test_safety_figures_do_not_depend_on_the_log_period():
    fine_result, fine = _summary(*UNSAFE)
    coarse_result, coarse = _summary(*UNSAFE, "log_period=100")
    assert coarse_result.time.tolist() == [0.0, 16.0]  # the saved series: t = 0 and the horizon
    assert fine["max_constraint_value"] > 0.03  # the violation is reported...
    for name in ("max_constraint_value", "max_reference_constraint_value", "ise", "itae", "num_steps"):
        assert coarse[name] == pytest.approx(fine[name], abs=1e-12), name  # ...whatever the log
    assert coarse["ise"] > 0.1


def test_the_step_record_sees_at_least_what_the_log_sees():
    scenario = load_scenario("paper-tracking", overrides=["duration=16"])
    result = simulate(scenario)
    summary = summarize(result, scenario)
    m = 2
    xi = result.signals["task_state"][:, :m] + np.asarray(scenario.desired_position)
    bound = result.design.bound
    assert summary["max_constraint_value"] >= max_box_violation(result.time, xi, bound)
    assert summary["control_total_variation"] >= summary["control_total_variation_logged"] > 0
    assert result.step_time.size == result.num_steps + 1  # Initialize, then every step


def test_resampling_interpolates_and_holds_modes():
    t = np.array([0.0, 0.3, 1.0])
    record = {"task_state": np.array([[0.0], [3.0], [10.0]]), "mode": np.array([[1.0], [2.0], [1.0]])}
    grid, signals = resample(t, record, 0.25, 1.0)
    np.testing.assert_allclose(grid, [0.0, 0.25, 0.5, 0.75, 1.0])
    np.testing.assert_allclose(signals["task_state"][:, 0], [0.0, 2.5, 5.0, 7.5, 10.0])
    np.testing.assert_array_equal(signals["mode"][:, 0], [1, 1, 2, 2, 1])
    grid, _ = resample(t, record, 0.4, 1.0)
    np.testing.assert_allclose(grid, [0.0, 0.4, 0.8, 1.0])


def _poison_force_after(monkeypatch, t_bad):
    calc = InteractionForce._calc_force

    def poisoned(self, context, output):
        calc(self, context, output)
        if context.get_time() > t_bad:
            output.SetFromVector(np.full(output.size(), np.nan))

    monkeypatch.setattr(InteractionForce, "_calc_force", poisoned)


def test_a_non_finite_signal_fails_the_run_with_its_time(monkeypatch):
    _poison_force_after(monkeypatch, 0.5)
    result, summary = _summary("duration=2")
    assert result.failure is not None and result.failure.time == pytest.approx(0.5, abs=0.05)
    assert summary["status"] == "failed" and "NaN" in summary["failure"]  # Drake's own check
    assert summary["max_constraint_value"] is None and summary["ise"] is None


def test_a_failed_run_exits_nonzero_with_a_strict_json_summary(monkeypatch, tmp_path, capsys):
    _poison_force_after(monkeypatch, 0.5)
    out = tmp_path / "run"
    assert main(["run", "paper-tracking", "--duration", "2", "--out", str(out)]) == 1
    err = capsys.readouterr().err
    assert "proposed run failed" in err and "Traceback" not in err
    run = json.loads((out / "summary.json").read_text(), parse_constant=_refuse)["runs"]["proposed"]
    assert run["status"] == "failed" and run["max_constraint_value"] is None
    assert "failed:" in (out / "comparison.md").read_text()


def test_a_run_over_its_step_budget_exits_2_naming_max_steps(tmp_path, capsys):
    out = tmp_path / "run"
    # 12 steps of 1 s would do at rest; the run takes about 60.
    budget = ["--set", "max_steps=30", "--set", "simulator.max_step_size=1"]
    args = ["run", "paper-tracking", "--duration", "12", *budget, "--out", str(out)]
    assert main(args) == 2
    err = capsys.readouterr().err
    assert "safeadmit: error: proposed run failed: max_steps: the run took more than 30" in err
    run = json.loads((out / "summary.json").read_text(), parse_constant=_refuse)["runs"]["proposed"]
    assert run["status"] == "failed" and run["failure_field"] == "max_steps"
    assert run["num_steps"] <= 31 and run["sim_time_s"] < 12


def _refuse(token):
    raise AssertionError(f"non-standard JSON token {token}")


def test_a_failed_drake_check_fails_the_run_with_its_message(monkeypatch):
    # A stateless SymbolicVectorSystem fails Drake's check `dynamics_.size() > 0` once the
    # integrator asks the diagram for its time derivatives; pydrake raises that as SystemExit.
    from pydrake.symbolic import Variable
    from pydrake.systems.primitives import SymbolicVectorSystem

    def symbolic_force(builder, force):
        t = Variable("t")
        source = SymbolicVectorSystem(time=t, output=[0 * t, 0 * t])
        return builder.AddNamedSystem("interaction_force", source)

    monkeypatch.setattr(diagrams, "add_interaction_force", symbolic_force)
    result, summary = _summary("duration=1")
    assert result.failure is not None and result.failure.reason.startswith("Drake: Failure at ")
    assert summary["status"] == "failed" and "dynamics_.size() > 0" in summary["failure"]


def test_an_exit_called_inside_a_system_is_not_taken_for_a_failed_run(monkeypatch):
    def exiting(builder, force):
        source = InteractionForce([0.0, 0.0], lambda t: sys.exit(3))
        return builder.AddNamedSystem("interaction_force", source)

    monkeypatch.setattr(diagrams, "add_interaction_force", exiting)
    with pytest.raises(SystemExit):
        _summary("duration=1")


_LOADS_DURING_A_RUN = """
import json, sys
from safeadmit_drake.laws import (compiled_adaptive, compiled_admittance, compiled_force_profiles,
                                  compiled_redundancy, compiled_reference)
from safeadmit_drake.scenario.load import load_scenario
from safeadmit_drake.simulation import simulate as S
modules = (compiled_adaptive, compiled_admittance, compiled_force_profiles, compiled_redundancy,
           compiled_reference)
laws = [law for module in modules for law in vars(module).values() if hasattr(law, "signatures")]
loaded = {}
load = S.load_compiled_laws
def recorded(diagram, handles):
    load(diagram, handles)
    loaded["before the run"] = [len(law.signatures) for law in laws]
S.load_compiled_laws = recorded
result = S.simulate(load_scenario(sys.argv[1], overrides=["controllers=[proposed]", "duration=11"]))
print(json.dumps([loaded["before the run"], [len(law.signatures) for law in laws], result.failure is None]))
"""


@pytest.mark.parametrize("name", ["paper-tracking", "panda-box"])
def test_a_run_loads_no_compiled_code_while_its_clock_runs(name):
    """Every compiled law a continuous run calls is loaded before its wall time starts, in a fresh process."""
    import subprocess

    done = subprocess.run([sys.executable, "-c", _LOADS_DURING_A_RUN, name], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    before, after, completed = json.loads(done.stdout.strip().splitlines()[-1])
    assert completed
    assert sum(before) >= 4  # the reference's rate and guards, the gains, the torque, the force
    assert after == before
