import numpy as np
import pytest

from safeadmit_drake.laws.box_bound import BoxBound
from safeadmit_drake.metrics import error_integrals, max_box_violation, rms, summarize, total_variation
from safeadmit_drake.scenarios import load_scenario
from safeadmit_drake.simulate import simulate


def test_error_integrals_of_a_constant_error():
    t = np.linspace(0, 10, 1001)
    e = np.full((t.size, 2), [0.3, 0.4])  # ‖e‖ = 0.5
    metrics = error_integrals(t, e)
    assert metrics["ise"] == pytest.approx(0.25 * 10)
    assert metrics["iae"] == pytest.approx(0.5 * 10)
    assert metrics["itse"] == pytest.approx(0.25 * 50)
    assert metrics["itae"] == pytest.approx(0.5 * 50)


def test_error_integrals_of_a_ramp():
    t = np.linspace(0, 2, 20001)
    metrics = error_integrals(t, t)
    assert metrics["ise"] == pytest.approx(8 / 3, rel=1e-6)
    assert metrics["itae"] == pytest.approx(8 / 3, rel=1e-6)


def test_rms_and_total_variation():
    u = np.array([[1.0, 0.0], [-1.0, 0.0], [1.0, 2.0]])
    assert rms(u) == pytest.approx(np.sqrt((1 + 1 + 5) / 3))
    assert total_variation(u) == pytest.approx(2 + 2 + 2)


def test_box_violation_sign():
    bound = BoxBound.from_lists([0.25], [0.0], [0.0], [0.0])
    t = np.array([0.0, 1.0])
    assert max_box_violation(t, np.array([[0.2], [-0.24]]), bound) == pytest.approx(-0.01)
    assert max_box_violation(t, np.array([[0.2], [-0.26]]), bound) == pytest.approx(0.01)
    assert max_box_violation(t, np.array([[0.2], [-0.24]]), bound, margin=0.015) == pytest.approx(0.005)


def test_summary_reports_the_baselines_clip_count():
    scenario = load_scenario("paper-comparison-tight", overrides=["duration=12"])
    summary = summarize(simulate(scenario, "ablf"), scenario)
    assert summary["clip_count"] == [0, 0]  # the barrier argument never reached its clip
    assert summary["max_constraint_value"] < 0
