"""From a scenario to the matrices of the proposed controller, validated.

Every check names the scenario field at fault (:class:`ScenarioError`).
"""

import dataclasses

import numpy as np

from safeadmit_drake.errors import ScenarioError
from safeadmit_drake.laws.adaptive import per_axis_lyapunov
from safeadmit_drake.laws.admittance import (
    admittance_matrices,
    matching_gain,
    require_hurwitz,
    second_order_matrix,
)
from safeadmit_drake.laws.box_bound import BoxBound
from safeadmit_drake.laws.envelope import error_envelope
from safeadmit_drake.laws.force_profiles import PROFILES
from safeadmit_drake.laws.invariance import a2_condition_margin
from safeadmit_drake.laws.lyapunov import (
    PAPER_LYAPUNOV,
    NoCommonLyapunovError,
    common_lyapunov_function,
    is_common_lyapunov,
)
from safeadmit_drake.laws.switching import SWITCHING_LAWS
from safeadmit_drake.scenario_domains import check_scenario
from safeadmit_drake.systems.adaptive_gain import GAIN_INITIALIZATIONS

INTEGRATION_SCHEMES = (
    "runge_kutta2",
    "runge_kutta3",
    "runge_kutta5",
    "bogacki_shampine3",
    "explicit_euler",
    "semi_explicit_euler",
    "implicit_euler",
    "radau1",
    "radau3",
)
"""Drake's integration schemes that reproduce the closed loop. Left out: ``cenic``, which needs
a SceneGraph with contact, and ``velocity_implicit_euler``, under which the arm does not
respond to the interaction force (max h -0.14 m, ISE 1e-6 where every other scheme gives
4.5e-4 on the first 11 s of ``paper-tracking``)."""


@dataclasses.dataclass
class ProposedDesign:
    """Everything the proposed controller's systems are built from."""

    A_a: np.ndarray
    B_a: np.ndarray
    A_1: np.ndarray
    A_2: np.ndarray
    P: np.ndarray
    envelope: float
    matching_gains: np.ndarray
    initial_estimates: np.ndarray
    bound: BoxBound
    force_bound: np.ndarray


def task_bound(scenario):
    """The scenario's box, checked against the task dimension."""
    m = len(scenario.desired_position)
    b = scenario.bound
    for name in ("offset", "amplitude", "frequency", "phase"):
        _require_size(f"bound.{name}", getattr(b, name), m)
    bound = BoxBound.from_lists(b.offset, b.amplitude, b.frequency, b.phase)
    if np.any(bound.minimum() <= 0):
        raise ScenarioError("bound", "offset - |amplitude| must be positive on every axis")
    return bound


def validate_common(scenario):
    """Checks every controller needs: field domains and limits, sizes, force, box (not the arm's)."""
    check_scenario(scenario)
    m = len(scenario.desired_position)
    if scenario.simulator.integration_scheme not in INTEGRATION_SCHEMES:
        raise ScenarioError(
            "simulator.integration_scheme",
            f"expected one of {list(INTEGRATION_SCHEMES)}, got {scenario.simulator.integration_scheme!r}",
        )
    adm = scenario.admittance
    for name in ("mass", "damping", "stiffness"):
        _require_size(f"admittance.{name}", getattr(adm, name), m)
    force = scenario.force
    if force.profile not in PROFILES:
        raise ScenarioError("force.profile", f"expected one of {list(PROFILES)}, got {force.profile!r}")
    _require_size("force.amplitude", force.amplitude, m)
    if force.profile == "table":
        times = np.asarray(force.times, dtype=float)
        if times.size < 2 or np.any(np.diff(times) <= 0):
            raise ScenarioError("force.times", "need at least two strictly increasing times")
        values = np.asarray(force.values, dtype=float)
        if values.shape != (times.size, m):
            raise ScenarioError("force.values", f"expected {times.size} rows of {m} values")
    dist = scenario.disturbance
    _require_size("disturbance.gain", dist.gain, m)
    if dist.end <= dist.start:
        raise ScenarioError("disturbance.end", "must be after disturbance.start")
    if dist.hold not in ("first_order", "zero_order"):
        raise ScenarioError("disturbance.hold", f"expected first_order or zero_order, got {dist.hold!r}")
    bound = task_bound(scenario)
    if np.any(np.abs(scenario.desired_position) >= bound.minimum()):
        raise ScenarioError("desired_position", "ξ_d lies outside the safe set")
    return bound


def design_proposed(scenario):
    """Validate the ``proposed`` section and build its :class:`ProposedDesign`."""
    bound = validate_common(scenario)
    cfg = scenario.proposed
    m = len(scenario.desired_position)
    if cfg.switching_law not in SWITCHING_LAWS:
        raise ScenarioError(
            "proposed.switching_law",
            f"expected one of {list(SWITCHING_LAWS)}, got {cfg.switching_law!r}",
        )
    if cfg.gain_init not in GAIN_INITIALIZATIONS:
        raise ScenarioError(
            "proposed.gain_init",
            f"expected one of {list(GAIN_INITIALIZATIONS)}, got {cfg.gain_init!r}",
        )
    _require_size("proposed.adaptation_rate", cfg.adaptation_rate, m)

    modes = []
    for name in ("compliant", "stiff"):
        mode = getattr(cfg, name)
        _require_size(f"proposed.{name}.stiffness", mode.stiffness, m)
        _require_size(f"proposed.{name}.damping", mode.damping, m)
        A = second_order_matrix(mode.stiffness, mode.damping)
        require_hurwitz(A, f"proposed.{name}")
        modes.append((np.asarray(mode.stiffness, float), np.asarray(mode.damping, float)))
    A_1 = second_order_matrix(*modes[0])
    A_2 = second_order_matrix(*modes[1])
    adm = scenario.admittance
    A_a, B_a = admittance_matrices(adm.mass, adm.damping, adm.stiffness)

    if cfg.envelope is None:
        try:
            envelope = error_envelope(cfg.disturbance_bound, modes)
        except ValueError as error:
            raise ScenarioError("proposed.compliant", f"{error}; set proposed.envelope") from None
    else:
        envelope = float(cfg.envelope)
    shrunken_min = bound.minimum() - envelope
    if np.any(shrunken_min <= np.abs(scenario.desired_position)):
        raise ScenarioError(
            "desired_position",
            f"ξ_d lies outside the shrunken safe set k_c - D̄ (D̄ = {envelope:.4g})",
        )
    _require_size("proposed.force_bound", cfg.force_bound, m)
    f_bound = np.asarray(cfg.force_bound, dtype=float)
    margin = a2_condition_margin(modes[1][0], shrunken_min, scenario.desired_position, f_bound, adm.mass)
    if np.any(margin < 0):
        i = int(np.argmin(margin))
        raise ScenarioError(
            "proposed.stiff",
            f"the A_2 condition (eq.A2cond) fails on axis {i}: the stiff mode pulls back "
            f"{margin[i] + 2 * f_bound[i] / adm.mass[i]:.4g} m/s² at the boundary, less than twice "
            f"the acceleration {2 * f_bound[i] / adm.mass[i]:.4g} m/s² of the force bound "
            f"proposed.force_bound = {f_bound[i]:g} N",
        )

    if cfg.lyapunov == "paper":
        P = per_axis_lyapunov(PAPER_LYAPUNOV, m)
        if not is_common_lyapunov(P, [A_1, A_2]):
            raise ScenarioError(
                "proposed.lyapunov",
                "the paper's P is not a common Lyapunov function of these modes; use sdp",
            )
    elif cfg.lyapunov == "sdp":
        try:
            P = common_lyapunov_function([A_1, A_2])
        except NoCommonLyapunovError as error:
            raise ScenarioError("proposed.lyapunov", str(error)) from None
    else:
        raise ScenarioError("proposed.lyapunov", f"expected paper or sdp, got {cfg.lyapunov!r}")

    gains = np.stack([matching_gain(A, A_a, B_a) for A in (A_1, A_2)])
    initial = gains.copy() if cfg.gain_init == "nominal" else np.zeros_like(gains)
    return ProposedDesign(A_a, B_a, A_1, A_2, P, envelope, gains, initial, bound, f_bound)


def _require_size(field, values, size):
    if len(values) != size:
        raise ScenarioError(field, f"expected {size} values (one per task axis), got {len(values)}")
