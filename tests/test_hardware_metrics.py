import numpy as np
import pytest

from safeadmit_drake.diagrams.loop_figures import force_estimate_lag, hardware_summary, update_time_summary

T = 1e-3


def _push(t):
    return np.clip(t - 1.0, 0.0, 1.0) * 1.5


@pytest.mark.parametrize("delay", [0.0, 0.01, 0.037])
def test_lag_of_a_delayed_copy(delay):
    t = np.arange(0.0, 3.0, T)
    assert force_estimate_lag(t, _push(t), _push(t - delay)) == pytest.approx(delay, abs=T / 2)


def test_lag_of_a_record_shorter_than_the_longest_lag_looks_only_at_lags_it_holds():
    t = np.arange(0.0, 0.05, T)  # 50 samples, the longest lag looked for 0.2 s
    force = np.clip(t - 0.01, 0.0, None)
    assert force_estimate_lag(t, force, np.clip(t - 0.015, 0.0, None)) == pytest.approx(0.005, abs=T / 2)


def test_lag_is_undefined_for_a_constant_force():
    t = np.arange(0.0, 1.0, T)
    assert force_estimate_lag(t, np.zeros_like(t), np.sin(t)) is None


def test_summary_figures():
    t = np.arange(0.0, 3.0, T)
    force = _push(t)[:, None]
    estimate = force + 0.1 * np.sign(np.sin(100 * t))[:, None]
    steps = np.concatenate([np.full(99, 1e-4), [5e-3]])
    summary = hardware_summary(t, force, estimate, steps, T)
    assert summary["force_estimate_rms_error"] == pytest.approx(0.1, rel=1e-2)
    assert summary["force_estimate_max_error"] == pytest.approx(0.1)
    assert summary["controller_updates"] == 100
    assert 1e-4 < summary["controller_step_time_p99_s"] < 5e-3
    assert summary["controller_step_time_median_s"] == pytest.approx(1e-4)
    assert summary["controller_step_time_max_s"] == pytest.approx(5e-3)
    assert summary["controller_step_budget_fraction_p99"] == pytest.approx(
        summary["controller_step_time_p99_s"] / T
    )


def test_summary_without_updates_has_no_step_times():
    t = np.arange(0.0, 1.0, T)
    summary = hardware_summary(t, np.zeros_like(t), np.zeros_like(t), [], T)
    assert summary["controller_updates"] == 0
    assert "controller_step_time_p99_s" not in summary


def test_the_figures_of_several_axes_take_the_norm_of_the_error():
    t = np.arange(0.0, 3.0, T)
    force = np.column_stack([_push(t), -_push(t)])
    offset = np.array([0.3, 0.4])  # a constant error of norm 0.5
    summary = hardware_summary(t, force, force + offset, [], T)
    assert summary["force_estimate_rms_error"] == pytest.approx(0.5)
    assert summary["force_estimate_max_error"] == pytest.approx(0.5)


def test_the_lag_of_several_axes_is_common_to_them():
    t = np.arange(0.0, 3.0, T)
    force = np.column_stack([_push(t), 0.5 * _push(t - 0.2)])
    delayed = np.column_stack([_push(t - 0.02), 0.5 * _push(t - 0.22)])
    assert force_estimate_lag(t, force, delayed) == pytest.approx(0.02, abs=T / 2)


def test_cpu_step_times_are_reported_beside_the_wall_times_when_given():
    summary = hardware_summary(np.arange(0.0, 1.0, T), np.zeros(1000), np.zeros(1000), [2e-4, 9e-3], T)
    assert "controller_step_cpu_time_p99_s" not in summary
    summary = update_time_summary([2e-4, 9e-3], T, cpu_step_times=[1e-4, 1e-4, 3e-4])
    assert summary["controller_step_cpu_time_median_s"] == pytest.approx(1e-4)
    assert 1e-4 < summary["controller_step_cpu_time_p99_s"] <= 3e-4
