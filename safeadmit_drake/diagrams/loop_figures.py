"""Figures of a sampled control loop: force estimation and real-time cost.

``force_estimate_rms_error`` is ``sqrt(mean_t ‖f̂ - f_ext‖²)`` over the logged
samples (N; the Euclidean norm over the task axes, the absolute value on
one), ``force_estimate_max_error`` its largest ``‖f̂ - f_ext‖``;
``force_estimate_lag_s`` is the delay ``L`` (a whole number of log periods
up to ``max_lag``) minimizing the RMS of ``f̂(t) - f_ext(t - L)``.
The controller step times are the wall times of its sampled updates, to be
compared with the sample period (the real-time budget).
"""

import numpy as np


def _rows(values, count):
    """``values`` as an array of ``count`` rows, one column per task axis."""
    return np.asarray(values, dtype=float).reshape(count, -1)


def force_estimate_lag(t, force, estimate, max_lag=0.2):
    """Delay of ``estimate`` behind ``force`` (s), or ``None`` when the force is constant.

    ``force`` and ``estimate`` are (N,) or (N, m); the delay is common to the axes.
    """
    force = _rows(force, len(t))
    estimate = _rows(estimate, len(t))
    if np.ptp(force) == 0.0:
        return None
    dt = float(np.median(np.diff(t)))
    shifts = np.arange(0, min(int(round(max_lag / dt)), len(t) - 1) + 1)  # each overlap one sample at least
    errors = [np.mean((estimate[s:] - force[: len(force) - s]) ** 2) for s in shifts]
    return float(shifts[int(np.argmin(errors))] * dt)


def force_estimate_summary(t, force, estimate):
    """``force_estimate_rms_error``, ``…_max_error`` and ``…_lag_s`` of ``estimate`` against ``force``.

    Both are (N,) or (N, m), at the log times ``t`` (N,).
    """
    error = _rows(estimate, len(t)) - _rows(force, len(t))
    distance = np.abs(error[:, 0]) if error.shape[1] == 1 else np.linalg.norm(error, axis=1)
    return {
        "force_estimate_rms_error": float(np.sqrt(np.mean(distance**2))),
        "force_estimate_max_error": float(np.max(distance)),
        "force_estimate_lag_s": force_estimate_lag(t, force, estimate),
    }


def update_time_summary(step_times, period, updates=None, cpu_step_times=()):
    """The controller's period, its number of updates and, when timed, its step times' statistics.

    Parameters
    ----------
    step_times : ndarray
        Wall time (s) of each timed controller update.
    period : float
        Controller sample period (s).
    updates : int, optional
        The number of updates of the run, when not every one was timed
        (default: one per step time).
    cpu_step_times : ndarray, optional
        The CPU time (s) of each timed update, reported as
        ``controller_step_cpu_time_median_s`` and ``…_p99_s`` when given.
    """
    steps = np.asarray(step_times, dtype=float)
    summary = {
        "controller_period_s": float(period),
        "controller_updates": int(steps.size if updates is None else updates),
    }
    if steps.size:
        summary.update(
            controller_step_time_median_s=float(np.median(steps)),
            controller_step_time_p99_s=float(np.percentile(steps, 99)),
            controller_step_time_max_s=float(np.max(steps)),
            controller_step_budget_fraction_p99=float(np.percentile(steps, 99) / period),
        )
    cpu = np.asarray(cpu_step_times, dtype=float)
    if cpu.size:
        summary.update(
            controller_step_cpu_time_median_s=float(np.median(cpu)),
            controller_step_cpu_time_p99_s=float(np.percentile(cpu, 99)),
        )
    return summary


def hardware_summary(t, force, estimate, step_times, period, updates=None):
    """The figures of a sampled loop with a force estimate, merged into a run's ``summary.json`` entry.

    :func:`force_estimate_summary` of ``estimate`` against the true
    ``force`` at the log times ``t`` (N,), and :func:`update_time_summary`.
    """
    return {**force_estimate_summary(t, force, estimate), **update_time_summary(step_times, period, updates)}
