"""The checks every controller's design shares: integration, sizes, force, disturbance, box.

Every check names the scenario field at fault (:class:`ScenarioError`).
"""

import numpy as np

from safeadmit_drake.errors import ScenarioError
from safeadmit_drake.laws.box_bound import BoxBound
from safeadmit_drake.laws.force_profiles import PROFILES
from safeadmit_drake.scenario_domains import check_scenario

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


def task_bound(scenario):
    """The scenario's box, checked against the task dimension."""
    m = len(scenario.desired_position)
    b = scenario.bound
    for name in ("offset", "amplitude", "frequency", "phase"):
        require_size(f"bound.{name}", getattr(b, name), m)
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
        require_size(f"admittance.{name}", getattr(adm, name), m)
    force = scenario.force
    if force.profile not in PROFILES:
        raise ScenarioError("force.profile", f"expected one of {list(PROFILES)}, got {force.profile!r}")
    require_size("force.amplitude", force.amplitude, m)
    if force.profile == "table":
        times = np.asarray(force.times, dtype=float)
        if times.size < 2 or np.any(np.diff(times) <= 0):
            raise ScenarioError("force.times", "need at least two strictly increasing times")
        values = np.asarray(force.values, dtype=float)
        if values.shape != (times.size, m):
            raise ScenarioError("force.values", f"expected {times.size} rows of {m} values")
    if force.profile == "bumps":
        bumps = force.bumps
        if not bumps or any(len(row) != 3 + m for row in bumps):
            raise ScenarioError(
                "force.bumps",
                f"expected at least one row [centre, half_width, hold, {m} peaks] of {3 + m} values",
            )
        if any(row[2] < 0 for row in bumps):
            raise ScenarioError("force.bumps", "every hold (the third value of a row) must be at least 0")
        if any(row[1] <= 0 for row in bumps):
            raise ScenarioError(
                "force.bumps", "every half_width (the second value of a row) must be positive"
            )
    dist = scenario.disturbance
    require_size("disturbance.gain", dist.gain, m)
    if dist.end <= dist.start:
        raise ScenarioError("disturbance.end", "must be after disturbance.start")
    if dist.hold not in ("first_order", "zero_order"):
        raise ScenarioError("disturbance.hold", f"expected first_order or zero_order, got {dist.hold!r}")
    bound = task_bound(scenario)
    if np.any(np.abs(scenario.desired_position) >= bound.minimum()):
        raise ScenarioError("desired_position", "ξ_d lies outside the safe set")
    return bound


def require_size(field, values, size):
    if len(values) != size:
        raise ScenarioError(field, f"expected {size} values (one per task axis), got {len(values)}")


def require(condition, field, message):
    """Raise ``ScenarioError(field, message)`` unless ``condition``."""
    if not condition:
        raise ScenarioError(field, message)


def require_inner_box(scenario, bound, inset, field):
    """``ξ_d`` strictly inside the box shrunk by ``inset`` (``≥ 0`` by the field domains)."""
    room = bound.minimum() - inset - np.abs(np.asarray(scenario.desired_position, dtype=float))
    if np.any(room <= 0):
        i = int(np.argmin(room))
        raise ScenarioError(
            field,
            f"leaves no room on axis {i}: ξ_d = {scenario.desired_position[i]} is not inside "
            f"k_c - {inset:.4g} = {bound.minimum()[i] - inset:.4g}",
        )
