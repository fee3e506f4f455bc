"""Figures of the single-link experiment: force estimation and real-time cost.

``force_estimate_rms_error`` is ``sqrt(mean_t (f̂ - f_ext)²)`` over the logged
samples (N); ``force_estimate_lag_s`` is the delay ``L`` (a whole number of
log periods up to ``max_lag``) minimizing the RMS of ``f̂(t) - f_ext(t - L)``.
The controller step times are the wall times of its sampled updates, to be
compared with the sample period (the real-time budget).
"""

import numpy as np


def force_estimate_lag(t, force, estimate, max_lag=0.2):
    """Delay of ``estimate`` behind ``force`` (s), or ``None`` when the force is constant."""
    force = np.asarray(force, dtype=float).ravel()
    estimate = np.asarray(estimate, dtype=float).ravel()
    if np.ptp(force) == 0.0:
        return None
    dt = float(np.median(np.diff(t)))
    shifts = np.arange(0, int(round(max_lag / dt)) + 1)
    errors = [np.mean((estimate[s:] - force[: force.size - s]) ** 2) for s in shifts]
    return float(shifts[int(np.argmin(errors))] * dt)


def hardware_summary(t, force, estimate, step_times, period, updates=None):
    """The hardware figures merged into a run's ``summary.json`` entry.

    Parameters
    ----------
    t : ndarray (N,)
        Log sample times.
    force, estimate : ndarray (N,) or (N, 1)
        True tip force ``f_ext`` and the observer's ``f̂``.
    step_times : ndarray
        Wall time (s) of each timed controller update.
    period : float
        Controller sample period (s).
    updates : int, optional
        The number of updates of the run, when not every one was timed
        (default: one per step time).
    """
    error = np.asarray(estimate, dtype=float) - np.asarray(force, dtype=float)
    steps = np.asarray(step_times, dtype=float)
    summary = {
        "force_estimate_rms_error": float(np.sqrt(np.mean(error**2))),
        "force_estimate_max_error": float(np.max(np.abs(error))),
        "force_estimate_lag_s": force_estimate_lag(t, force, estimate),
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
    return summary
