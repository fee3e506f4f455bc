"""Performance and safety figures of a run (the ``summary.json`` contract).

Error integrals use the trapezoidal rule on the logged samples over the
whole horizon ``[0, T]``, with the Euclidean norm over task axes:

``ise = ∫‖e‖² dt``, ``iae = ∫‖e‖ dt``, ``itse = ∫ t‖e‖² dt``, ``itae = ∫ t‖e‖ dt``.

The top-level integrals use ``e = ξ - ξ_d`` (the paper's ``e``,
eq.erroradmittance); ``reference_tracking`` holds the same integrals for
``e_a = ξ - ξ_r``, the error to the controller's own reference.
Control figures use the joint torque ``τ``: ``rms_control = sqrt(mean_t ‖τ‖²)``
on the log samples; ``control_total_variation = Σ_k ‖τ_{k+1} - τ_k‖₁`` over
every simulator step (``control_total_variation_logged``: the same over the
log samples, which aliases a control that chatters faster than the log).
"""

import numpy as np

from safeadmit_drake.laws.box_bound import BoxBound

SCALAR_METRICS = (
    "max_constraint_value",
    "max_reference_constraint_value",
    "mode_switches",
    "ise",
    "iae",
    "itse",
    "itae",
    "rms_control",
    "control_total_variation",
    "wall_time_s",
    "realtime_factor",
)
"""The scalar figures of a run's summary that tables and sweeps report."""


def _trapezoid(y, t):
    return float(np.sum(0.5 * (y[1:] + y[:-1]) * np.diff(t)))


def error_integrals(t, error):
    """``ise, iae, itse, itae`` of ``error`` (N,) or (N, m) over ``t`` (N,)."""
    error = np.asarray(error, dtype=float)
    norm = np.abs(error) if error.ndim == 1 else np.linalg.norm(error, axis=1)
    return {
        "ise": _trapezoid(norm**2, t),
        "iae": _trapezoid(norm, t),
        "itse": _trapezoid(t * norm**2, t),
        "itae": _trapezoid(t * norm, t),
    }


def rms(signal):
    """``sqrt(mean_t ‖signal(t)‖²)`` of an (N, k) array."""
    return float(np.sqrt(np.mean(np.sum(np.asarray(signal) ** 2, axis=1))))


def total_variation(signal):
    """``Σ_k ‖s_{k+1} - s_k‖₁`` of an (N, k) array."""
    return float(np.sum(np.abs(np.diff(np.asarray(signal), axis=0))))


def max_box_violation(t, position, bound, margin=0.0):
    """``max_{t,i} |ξ_i(t)| - (k_ci(t) - margin)``; ``≤ 0`` means inside."""
    k, _, _ = bound.evaluate(t)
    return float(np.max(np.abs(position) - (k - margin)))


def summarize(result, scenario):
    """The per-controller entry of ``summary.json`` for one :class:`SimulationResult`."""
    t = result.time
    xi_d = np.asarray(scenario.desired_position, dtype=float)
    m = xi_d.size
    b = scenario.bound
    bound = BoxBound.from_lists(b.offset, b.amplitude, b.frequency, b.phase)
    E = result.signals["task_state"]
    xi = E[:, :m] + xi_d
    tau = result.signals["actuation"]
    summary = {
        "max_constraint_value": max_box_violation(t, xi, bound),
        "max_reference_constraint_value": None,
        "max_position": np.max(np.abs(xi), axis=0).tolist(),
        "mode_switches": len(result.switch_events),
        "switch_events": [event.to_dict() for event in result.switch_events],
        **error_integrals(t, E[:, :m]),
        "rms_control": rms(tau),
        "control_total_variation": result.control_total_variation,
        "control_total_variation_logged": total_variation(tau),
        "sim_time_s": result.sim_time_s,
        "wall_time_s": result.wall_time_s,
        "realtime_factor": result.realtime_factor,
        "num_steps": result.num_steps,
    }
    if "reference_state" in result.signals:
        E_r = result.signals["reference_state"]
        envelope = getattr(result.design, "envelope", 0.0)
        summary["max_reference_constraint_value"] = max_box_violation(
            t, E_r[:, :m] + xi_d, bound, margin=envelope
        )
        summary["reference_envelope"] = envelope
        summary["reference_tracking"] = error_integrals(t, E[:, :m] - E_r[:, :m])
    if result.switch_events:
        guards = [abs(event.guard) for event in result.switch_events]
        summary["max_abs_guard_at_switch"] = float(np.max(guards))
    if "clip_count" in result.signals:
        # ABLF and PPC: simulator steps at which the barrier or funnel argument was clipped.
        summary["clip_count"] = result.signals["clip_count"][-1].astype(int).tolist()
    summary.update(result.extra)
    return summary
