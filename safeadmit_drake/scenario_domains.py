"""The domain of every numeric scenario field, and the limits that keep a run bounded.

:data:`FIELD_DOMAINS` is the one place that states, for each numeric field
of :class:`~safeadmit_drake.scenarios.Scenario` (list fields element by
element), the interval it must lie in. Every value must be finite: no field
gives infinity a meaning. Each check is written as ``not (low <= x <= high)``
so that NaN fails it. :func:`check_scenario` applies the domains and then
the resource limits, which bound a run's time and memory:

- ``duration / simulator.max_step_size`` simulator steps at the least, at
  most ``max_steps`` (a sampled arm bounds its controller updates too,
  :mod:`safeadmit_drake.arms`); the Simulator also stops a run that takes
  more than ``max_steps`` steps (:mod:`safeadmit_drake.simulate`);
- at most :data:`MAX_LOG_SAMPLES` samples of the saved time series;
- at most :data:`MAX_DISTURBANCE_SAMPLES` disturbance samples;
- at most :data:`MAX_FORCE_TABLE_ROWS` rows of a force table.

Semantic checks between fields (ξ_d inside the box, the A_2 condition, …)
are the designs' (:mod:`safeadmit_drake.validation`, :mod:`safeadmit_drake.controllers`);
they run on values that passed these domains.
"""

import dataclasses
import math
import typing

from safeadmit_drake.errors import ScenarioError

MAX_LOG_SAMPLES = 1_000_000
"""Largest ``duration / log_period``: the saved series' length."""

MAX_DISTURBANCE_SAMPLES = 1_000_000
"""Largest ``(disturbance.end - disturbance.start) × disturbance.sample_rate``."""

MAX_FORCE_TABLE_ROWS = 100_000
"""Largest number of rows of ``force.times`` and ``force.values``."""


@dataclasses.dataclass(frozen=True)
class Domain:
    """A closed or open interval of finite values, optionally of integers.

    ``zero`` admits 0 besides the interval (``target_realtime_rate``: 0 means
    as fast as possible).
    """

    low: float
    high: float
    low_open: bool = False
    high_open: bool = False
    integer: bool = False
    zero: bool = False
    unit: str = ""

    def contains(self, value):
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            return False
        if not math.isfinite(value):
            return False
        if self.integer and value != int(value):
            return False
        if self.zero and value == 0:
            return True
        above = self.low < value if self.low_open else self.low <= value
        below = value < self.high if self.high_open else value <= self.high
        return above and below

    def describe(self):
        left = "(" if self.low_open else "["
        right = ")" if self.high_open else "]"
        kind = "an integer" if self.integer else "finite"
        unit = f" {self.unit}" if self.unit else ""
        zero = "0 or " if self.zero else ""
        return f"must be {kind} and {zero}in {left}{self.low:g}, {self.high:g}{right}{unit}"


def _positive(high, unit=""):
    return Domain(0.0, high, low_open=True, unit=unit)


def _nonnegative(high, unit=""):
    return Domain(0.0, high, unit=unit)


def _symmetric(high, unit=""):
    return Domain(-high, high, unit=unit)


_SEED = Domain(0, 2**63 - 1, integer=True)
_FRACTION = Domain(0.0, 1.0, low_open=True, high_open=True)
_GAIN = _positive(1e6)

FIELD_DOMAINS = {
    "duration": _positive(3600.0, "s"),
    "desired_position": _symmetric(1e3),
    "bound.offset": _positive(1e3),
    "bound.amplitude": _symmetric(1e3),
    "bound.frequency": _symmetric(1e3, "rad/s"),
    "bound.phase": _symmetric(1e3, "rad"),
    "admittance.mass": _GAIN,
    "admittance.damping": _GAIN,
    "admittance.stiffness": _GAIN,
    "force.amplitude": _symmetric(1e4, "N"),
    "force.times": _symmetric(1e4, "s"),
    "force.values": _symmetric(1e4, "N"),
    "disturbance.sine_amplitude": _symmetric(1e4, "N"),
    "disturbance.sine_frequency": _symmetric(1e5, "rad/s"),
    "disturbance.random_amplitude": _symmetric(1e4, "N"),
    "disturbance.start": _symmetric(1e4, "s"),
    "disturbance.end": _symmetric(1e4, "s"),
    "disturbance.sample_rate": _positive(1e5, "Hz"),
    "disturbance.seed": _SEED,
    "disturbance.gain": _symmetric(1e4),
    "proposed.compliant.stiffness": _GAIN,
    "proposed.compliant.damping": _GAIN,
    "proposed.stiff.stiffness": _GAIN,
    "proposed.stiff.damping": _GAIN,
    "proposed.hysteresis": _positive(1e3),
    "proposed.disturbance_bound": _nonnegative(1e4),
    "proposed.envelope": _nonnegative(1e3),
    "proposed.force_bound": _nonnegative(1e4, "N"),
    "proposed.adaptation_rate": _GAIN,
    "hardware.inertia": _positive(1e3, "kg m²"),
    "hardware.damping": _nonnegative(1e3, "N m s/rad"),
    "hardware.torque_constant": _positive(1e3, "N m/V"),
    "hardware.link_length": _positive(1e2, "m"),
    "hardware.voltage_limit": _positive(1e4, "V"),
    "hardware.control_rate": _positive(1e5, "Hz"),
    "hardware.encoder_counts": Domain(1, 2**31, integer=True),
    "hardware.tachometer_noise": _nonnegative(1e3, "rad/s"),
    "hardware.noise_seed": _SEED,
    "hardware.observer_gain": _positive(1e5, "1/s"),
    "invariance.gamma": Domain(-1e6, 0.0, high_open=True, unit="m/s²"),
    "invariance.pull_back": _nonnegative(1e6, "1/s²"),
    "invariance.margin": _nonnegative(1e3),
    "invariance.sample_period": _nonnegative(10.0, "s"),
    "invariance.blend_band": _positive(1e3),
    "ablf.kappa1": _GAIN,
    "ablf.kappa2": _GAIN,
    "ablf.beta": _GAIN,
    "ablf.margin": _nonnegative(1e3),
    "ablf.band": _positive(1e3),
    "ablf.clip": _FRACTION,
    "ppc.rho_initial": _positive(1e3),
    "ppc.rho_final": _positive(1e3),
    "ppc.decay_rate": _nonnegative(1e6, "1/s"),
    "ppc.k1": _GAIN,
    "ppc.k2": _GAIN,
    "ppc.margin": _nonnegative(1e3),
    "ppc.band": _positive(1e3),
    "ppc.clip": _FRACTION,
    "simulator.max_step_size": _positive(10.0, "s"),
    "simulator.accuracy": Domain(1e-12, 1.0),
    "simulator.start_time": Domain(0.0, 0.0, unit="s (a run starts at t = 0; set duration)"),
    "simulator.target_realtime_rate": Domain(0.1, 1e3, zero=True),
    "log_period": _positive(3600.0, "s"),
    "witness_accuracy": Domain(1e-12, 1.0),
    "max_steps": Domain(1, 10_000_000, integer=True),
    "arm.end_effector_point": _symmetric(1e3, "m"),
    "arm.task_origin": _symmetric(1e3, "m"),
    "arm.gravity": _symmetric(1e3, "m/s²"),
    "arm.initial_positions": _symmetric(1e3),
    "arm.initial_guess": _symmetric(1e3),
    "arm.posture_stiffness": _nonnegative(1e6, "1/s²"),
    "arm.posture_damping": _nonnegative(1e6, "1/s"),
}
"""Dotted field path -> :class:`Domain` of its value (of each element, for a list)."""


def numeric_fields(node, prefix=""):
    """``(path, value)`` of every numeric leaf of a scenario (lists flattened to their elements).

    Booleans and strings are not numeric; a null optional field is skipped.
    """
    for name, hint in field_hints(type(node)).items():
        path = f"{prefix}{name}"
        value = getattr(node, name)
        if field_hints(type(value)):
            yield from numeric_fields(value, f"{path}.")
        elif _is_numeric_hint(hint):
            yield from ((path, item) for item in _flatten(value))


def numeric_paths(cls, prefix=""):
    """The dotted path of every numeric field of the schema ``cls`` (from its types, not values).

    A union of dataclasses (``arm``) contributes the fields of each variant.
    """
    for name, hint in field_hints(cls).items():
        path = f"{prefix}{name}"
        variants = [arg for arg in typing.get_args(hint) if field_hints(arg)]
        if field_hints(hint):
            yield from numeric_paths(hint, f"{path}.")
        elif variants:
            yield from dict.fromkeys(p for variant in variants for p in numeric_paths(variant, f"{path}."))
        elif _is_numeric_hint(hint):
            yield path


def check_scenario(scenario):
    """Check every numeric field against :data:`FIELD_DOMAINS`, then the resource limits.

    Raises
    ------
    ScenarioError
        Naming the first field out of its domain, with the domain in the
        message, or the field whose limit a run would exceed.
    """
    for path, value in numeric_fields(scenario):
        domain = FIELD_DOMAINS[path]
        if not domain.contains(value):
            raise ScenarioError(path, f"{domain.describe()}, got {value!r}")
    _check_limits(scenario)


def _check_limits(scenario):
    steps = scenario.max_steps
    least = scenario.duration / scenario.simulator.max_step_size
    if least > steps:
        raise ScenarioError(
            "simulator.max_step_size",
            f"duration / max_step_size = {least:.4g} steps exceeds max_steps = {steps}",
        )
    samples = scenario.duration / scenario.log_period
    if samples > MAX_LOG_SAMPLES:
        raise ScenarioError(
            "log_period",
            f"duration / log_period = {samples:.4g} samples exceeds the limit of {MAX_LOG_SAMPLES}",
        )
    dist = scenario.disturbance
    if dist.enabled:
        count = (dist.end - dist.start) * dist.sample_rate
        if count > MAX_DISTURBANCE_SAMPLES:
            raise ScenarioError(
                "disturbance.sample_rate",
                f"(end - start) × sample_rate = {count:.4g} samples exceeds the limit of "
                f"{MAX_DISTURBANCE_SAMPLES}",
            )
    for name in ("times", "values"):
        rows = len(getattr(scenario.force, name))
        if rows > MAX_FORCE_TABLE_ROWS:
            raise ScenarioError(
                f"force.{name}", f"{rows} rows exceed the limit of {MAX_FORCE_TABLE_ROWS}"
            )
    period = scenario.invariance.sample_period
    if "invariance" in scenario.controllers and period > 0 and scenario.duration / period > steps:
        raise ScenarioError(
            "invariance.sample_period",
            f"duration / sample_period = {scenario.duration / period:.4g} samples exceeds "
            f"max_steps = {steps}",
        )


def field_hints(cls):
    """Field name -> type of a dataclass or a Drake struct (``__fields__``); ``{}`` otherwise."""
    if dataclasses.is_dataclass(cls):
        return typing.get_type_hints(cls)
    fields = getattr(cls, "__fields__", ())
    return {field.name: field.type for field in fields}


def _is_numeric_hint(hint):
    """Whether ``hint`` is float or int, optionally inside Optional and lists."""
    if hint in (float, int):
        return True
    args = [arg for arg in typing.get_args(hint) if arg is not type(None)]
    return bool(args) and all(_is_numeric_hint(arg) for arg in args)


def _flatten(value):
    if value is None:
        return []
    if isinstance(value, (list, tuple)):
        return [item for element in value for item in _flatten(element)]
    return [value]
