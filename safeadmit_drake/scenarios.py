"""Typed scenarios, loadable from YAML with ``pydrake.common.yaml``.

A :class:`Scenario` holds everything a run needs; its defaults are the
paper's main simulation (``paper-tracking``). Named scenarios overlay YAML
on those defaults; users overlay a ``--config`` file and ``--set`` paths.
"""

import dataclasses
import pathlib
import typing

import yaml
from pydrake.common.yaml import yaml_dump_typed, yaml_load_typed
from pydrake.systems.analysis import SimulatorConfig

from safeadmit_drake.arms.config import ArmConfig, SingleLinkArm, UrdfArm
from safeadmit_drake.controllers import CONTROLLER_NAMES, controller_module
from safeadmit_drake.drivers import DrakePlant, DriverConfig
from safeadmit_drake.errors import ScenarioError
from safeadmit_drake.laws.safety_limits import FR3_TORQUE_LIMIT, FR3_TORQUE_RATE_LIMIT
from safeadmit_drake.scenario_domains import (
    MAX_FORCE_TABLE_ROWS,
    MAX_YAML_BYTES,
    MAX_YAML_NODES,
    Domain,
    bounded,
    check_scenario,
    field_hints,
    nonnegative,
    positive,
)


@dataclasses.dataclass
class BoundConfig:
    """Box ``|ξ_i| < k_ci(t) = offset + amplitude sin(frequency t + phase)`` (eq.xbound)."""

    offset: list[float] = dataclasses.field(default_factory=lambda: [0.25, 0.35])
    amplitude: list[float] = dataclasses.field(default_factory=lambda: [0.01, 0.0])
    frequency: list[float] = dataclasses.field(default_factory=lambda: [-0.75, 0.0])
    phase: list[float] = dataclasses.field(default_factory=lambda: [0.0, 0.0])


@dataclasses.dataclass
class AdmittanceConfig:
    """Desired admittance ``M_a, D_a, K_a`` (diagonals) of eq.admittance."""

    mass: list[float] = dataclasses.field(default_factory=lambda: [1.0, 1.0])
    damping: list[float] = dataclasses.field(default_factory=lambda: [15.0, 15.0])
    stiffness: list[float] = dataclasses.field(default_factory=lambda: [10.0, 10.0])


@dataclasses.dataclass
class ForceConfig:
    """Interaction force (eq:external_force).

    ``profile`` is ``paper-smooth`` (default), ``paper-literal``, ``table``
    (piecewise linear through ``times`` and ``values``, one row per time) or
    ``bumps`` (pushes with raised-cosine flanks, one row ``[centre, half_width,
    hold, peak_1 … peak_m]`` each; :func:`~safeadmit_drake.laws.force_profiles.bump_force`).
    """

    profile: str = "paper-smooth"
    amplitude: list[float] = dataclasses.field(default_factory=lambda: [1.0, 0.0])
    times: list[float] = dataclasses.field(default_factory=list)
    values: list[list[float]] = dataclasses.field(default_factory=list)
    bumps: list[list[float]] = dataclasses.field(default_factory=list)


@dataclasses.dataclass
class DisturbanceConfig:
    """``d(t) = sine_amplitude sin(sine_frequency t) + random_amplitude r_o`` on (start, end)."""

    enabled: bool = True
    sine_amplitude: float = 0.1
    sine_frequency: float = 50.0
    random_amplitude: float = 0.05
    start: float = 15.0
    end: float = 25.0
    sample_rate: float = 1000.0
    hold: str = "first_order"
    seed: int = 0
    gain: list[float] = dataclasses.field(default_factory=lambda: [1.0, 1.0])


@dataclasses.dataclass
class HardwareConfig:
    """The single-link experiment (``arm: !SingleLinkArm {}``; eq.hardwareeq).

    ``inertia``, ``damping``, ``torque_constant`` and ``link_length`` are the
    controller's and observer's model of the testbed (``J_eq``, ``B_eq``,
    ``A_m``, ``l``); the simulated link always has the identified values of
    :mod:`safeadmit_drake.arms.single_link_arm`, so changing these studies model
    error. The controller runs at ``control_rate`` (Hz) with its voltage
    held between samples and clipped to ``±voltage_limit`` by the amplifier.
    Sensors: an encoder with ``encoder_counts`` per revolution and a
    tachometer with noise uniform in ``±tachometer_noise`` (rad/s), drawn
    once per sample from ``noise_seed``. ``observer_gain`` is ``K_O`` (1/s)
    of the residual observer; ``force_feedback`` is ``estimate`` (the
    observer's ``f̂``, as on the testbed) or ``true`` (the simulated force,
    an ablation). The push is the scenario's ``force`` (a tip force, N).
    """

    inertia: float = 0.0023
    damping: float = 0.0844
    torque_constant: float = 0.129
    link_length: float = 0.1525
    voltage_limit: float = 10.0
    control_rate: float = 1000.0
    encoder_counts: int = 4096
    tachometer_noise: float = 0.05
    noise_seed: int = 0
    observer_gain: float = 100.0
    force_feedback: str = "estimate"


@dataclasses.dataclass
class ControlConfig:
    """How the controllers of a URDF arm run: continuous (the default) or sampled, as on a robot.

    With ``sampled: true`` the controller updates every ``period`` s from
    the measured joint positions and velocities and holds its torque in
    between (zero-order hold); every controller named must have a sampled
    version. ``force_input`` is the force it reads: ``sensor`` (the human's
    force, as a force–torque sensor at the end effector measures it) or
    ``observer`` (the estimate of a momentum observer on the controller's
    model of the arm, with gain ``observer_gain`` ``K_O`` (1/s),
    ``0 < K_O period < 1``). The single link is always sampled, by its
    ``hardware`` section.
    """

    sampled: bool = False
    period: float = 1e-3
    force_input: str = "sensor"
    observer_gain: float = 100.0


@dataclasses.dataclass
class SafetyConfig:
    """The safety layer of a sampled arm (``control.sampled``), as a robot's driver runs it.

    With ``enabled: true`` the controller's torque passes a limiter of
    ``torque_limit`` (N m) and ``torque_rate_limit`` (N m/s) per joint (by default the
    Franka Research 3's published limits, :mod:`safeadmit_drake.laws.safety_limits`), and
    a monitor ends the run at the first sample with a command non-finite or beyond
    ``torque_fault_ratio × torque_limit``, a joint closer than ``joint_margin`` (rad, or m)
    to the model's joint limits, or the task position beyond its box by more than
    ``box_margin`` (task unit).
    """

    enabled: bool = False
    torque_limit: list[float] = bounded(list(FR3_TORQUE_LIMIT), positive(1e5, "N m"))
    torque_rate_limit: list[float] = bounded(list(FR3_TORQUE_RATE_LIMIT), positive(1e8, "N m/s"))
    torque_fault_ratio: float = bounded(1.5, Domain(1.0, 1e3))
    joint_margin: float = bounded(0.05, nonnegative(10.0))
    box_margin: float = bounded(0.005, nonnegative(1e3))


@dataclasses.dataclass
class _ScenarioFields:
    """A complete run: arm, task, force, disturbance, controllers, numerics.

    Each controller registered in :data:`~safeadmit_drake.controllers.CONTROLLER_NAMES`
    adds its section, named after it, of its module's ``Config`` type.

    ``control`` runs a URDF arm's controller continuous or sampled
    (:class:`ControlConfig`), ``safety`` is its safety layer (:class:`SafetyConfig`).
    ``driver`` is what the controller drives (:mod:`safeadmit_drake.drivers`): the arm
    simulated in Drake (``!DrakePlant {}``, the default) or a Franka arm (``!FrankaArm``).
    ``simulator`` is Drake's ``SimulatorConfig`` (integrator and its accuracy).
    ``witness_accuracy`` is the context accuracy that sets the
    witness isolation window, ``0.01 × witness_accuracy`` seconds (null: the
    integrator's accuracy); 1e-2 locates each mode switch to 1e-4 s, where
    ``|Φ|`` is below 5e-6 on ``paper-tracking``. ``log_period`` is the
    sampling period of the saved time series and figures, resampled from
    the record of every simulator step; no metric depends on it.
    ``max_steps`` bounds the simulator steps of one run. The domain of
    every numeric field is in :data:`safeadmit_drake.scenario_domains.FIELD_DOMAINS`.
    """

    name: str = "paper-tracking"
    description: str = "The paper's main simulation: time-varying box, proposed controller."
    duration: float = 30.0
    arm: ArmConfig = dataclasses.field(default_factory=lambda: UrdfArm(initial_guess=[0.0, 1.0]))  # elbow up
    controllers: list[str] = dataclasses.field(default_factory=lambda: ["proposed"])
    desired_position: list[float] = dataclasses.field(default_factory=lambda: [0.1, 0.2])
    bound: BoundConfig = dataclasses.field(default_factory=BoundConfig)
    admittance: AdmittanceConfig = dataclasses.field(default_factory=AdmittanceConfig)
    force: ForceConfig = dataclasses.field(default_factory=ForceConfig)
    disturbance: DisturbanceConfig = dataclasses.field(default_factory=DisturbanceConfig)
    hardware: HardwareConfig = dataclasses.field(default_factory=HardwareConfig)
    control: ControlConfig = dataclasses.field(default_factory=ControlConfig)
    safety: SafetyConfig = dataclasses.field(default_factory=SafetyConfig)
    driver: DriverConfig = dataclasses.field(default_factory=DrakePlant)
    simulator: SimulatorConfig = dataclasses.field(
        default_factory=lambda: SimulatorConfig(
            integration_scheme="runge_kutta3", accuracy=1e-3, max_step_size=0.1
        )
    )
    log_period: float = 0.01
    witness_accuracy: typing.Optional[float] = 1e-2
    max_steps: int = 1_000_000


def reads_hardware(scenario):
    """Whether a run of ``scenario`` reads its ``hardware`` section: only the single link's does."""
    return isinstance(scenario.arm, SingleLinkArm)


def _controller_sections():
    """``(name, Config, field)`` of each registered controller's section."""
    sections = []
    for name in CONTROLLER_NAMES:
        config = controller_module(name).Config
        sections.append((name, config, dataclasses.field(default_factory=config)))
    return sections


Scenario = dataclasses.make_dataclass("Scenario", _controller_sections(), bases=(_ScenarioFields,))
Scenario.__doc__ = _ScenarioFields.__doc__
Scenario.__module__ = __name__


NAMED_SCENARIO_FOLDER = pathlib.Path(__file__).with_name("named_scenarios")
"""The named scenarios: one YAML file each, overlaid on the :class:`Scenario` defaults."""


def scenario_names():
    """The names of the scenarios shipped with the package."""
    return sorted(path.stem for path in NAMED_SCENARIO_FOLDER.glob("*.yaml"))


def load_scenario(source, config_file=None, overrides=(), duration=None, config_text=None):
    """A scenario from a name, a YAML file or YAML text, with overlays, overrides and a duration.

    Parameters
    ----------
    source : str or path-like
        A name from :func:`scenario_names`, the path of a YAML file, or YAML
        text of a mapping; each is overlaid on the :class:`Scenario` defaults.
        The scenario's ``name`` is the name, the file's stem or ``custom``,
        unless the YAML sets it.
    config_file : path-like, optional
        A YAML file overlaid next (``--config``).
    overrides : sequence of str
        ``path=value`` strings applied next (``--set``).
    duration : float, optional
        Simulated seconds, applied last.
    config_text : str, optional
        YAML text overlaid after ``config_file``: the content of a
        ``--config`` file that a sweep point carries to its worker.

    Raises
    ------
    ScenarioError
        Naming the unknown scenario, the unreadable file, the bad field or
        the malformed YAML; ``scenario`` (a scenario file: its path) or
        ``--config`` for YAML that is not a mapping, is larger than
        :data:`~safeadmit_drake.scenario_domains.MAX_YAML_BYTES` or expands
        beyond :data:`~safeadmit_drake.scenario_domains.MAX_YAML_NODES`.
    """
    name, text, field = _source_text(source)
    scenario = _overlay(Scenario(), text, field)
    if not _sets_name(text):
        scenario.name = name
    if config_file is not None:
        scenario = _overlay(scenario, read_yaml_file(config_file, "--config"), "--config")
    if config_text is not None:
        scenario = _overlay(scenario, config_text, "--config")
    for item in overrides:
        scenario = apply_override(scenario, item)
    if duration is not None:
        scenario.duration = duration
    if not scenario.controllers:
        raise ScenarioError("controllers", "name at least one controller")
    check_scenario(scenario)
    return scenario


def applied_settings(source, config_file=None, overrides=(), duration=None):
    """What a command applied to its scenario, as its reports record it.

    Returns
    -------
    dict
        ``scenario`` (the name, file or text given), ``config`` (the
        ``--config`` path or None), ``overrides`` (every ``--set``, in order)
        and ``duration`` (``--duration`` or None).
    """
    return {
        "scenario": str(source),
        "config": None if config_file is None else str(config_file),
        "overrides": list(overrides),
        "duration": duration,
    }


def _source_text(source):
    """``(name, YAML text, field)`` of a scenario name, YAML file or YAML text.

    ``field`` names the source in errors: the file's path, else ``scenario``.
    """
    text = str(source)
    if text in scenario_names():
        return text, (NAMED_SCENARIO_FOLDER / f"{text}.yaml").read_text(), "scenario"
    path = pathlib.Path(text)
    if "\n" not in text and (path.suffix in (".yaml", ".yml") or path.is_file()):
        return path.stem, read_yaml_file(path, "scenario"), text
    if ":" in text and _is_mapping(text):
        return "custom", text, "scenario"
    raise ScenarioError(
        "scenario",
        f"unknown scenario {text!r}: not a name ({', '.join(scenario_names())}), a YAML file or YAML text",
    )


def read_yaml_file(path, field):
    """The text of a YAML file, read with a size cap and decoded as UTF-8.

    Raises
    ------
    ScenarioError
        Naming ``field`` when the file cannot be read, is larger than
        :data:`~safeadmit_drake.scenario_domains.MAX_YAML_BYTES` or is not UTF-8.
    """
    try:
        with open(path, "rb") as stream:
            data = stream.read(MAX_YAML_BYTES + 1)
    except OSError as error:
        raise ScenarioError(field, f"cannot read {path}: {error.strerror}") from None
    if len(data) > MAX_YAML_BYTES:
        raise ScenarioError(field, f"{path} is larger than the limit of {MAX_YAML_BYTES} bytes")
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as error:
        raise ScenarioError(field, f"{path} is not UTF-8 text (byte {error.start})") from None


def _is_mapping(text):
    try:
        return isinstance(_load_yaml(text), dict)
    except yaml.YAMLError:
        return True  # malformed YAML: the overlay reports where


def _sets_name(text):
    try:
        data = _load_yaml(text)
    except yaml.YAMLError:
        return False
    return isinstance(data, dict) and "name" in data


def apply_override(scenario, item):
    """Apply one ``path.to.field=value`` string (value parsed as YAML)."""
    path, sep, text = item.partition("=")
    if not sep or not path:
        raise ScenarioError("--set", f"expected path.to.field=value, got {item!r}")
    hint = field_type(scenario, path)
    if hint is str:
        value = text
    else:
        try:
            value = _load_yaml(text)
        except YamlTooLarge as error:
            raise ScenarioError(".".join(filter(None, (path, error.path))), str(error)) from None
        except yaml.YAMLError:
            raise ScenarioError(path, f"malformed value {text!r}") from None
        if typing.get_origin(hint) is list and not isinstance(value, list):
            raise ScenarioError(path, f"expected a list such as [1.0, 0.0], got {text!r}")
        if field_hints(hint) and not isinstance(value, dict):
            raise ScenarioError(path, f"expected a mapping of fields, got {text!r}")
        variants = [arg.__name__ for arg in typing.get_args(hint) if field_hints(arg)]
        if variants and not isinstance(value, dict):
            raise ScenarioError(path, f"expected a tagged mapping such as !{variants[0]} {{}}, got {text!r}")
    keys = path.split(".")
    tags = _union_tags(scenario, keys)
    if typing.get_origin(hint) is typing.Union and text.lstrip().startswith("!"):
        tags[-1] = text.split()[0].split("{")[0]  # the variant the value names
    nested = value
    for depth in reversed(range(len(keys))):
        nested = {keys[depth]: _Tagged(tags[depth], nested) if tags[depth] else nested}
    return _overlay(scenario, yaml.dump(nested, Dumper=_TaggingDumper), path)


class YamlTooLarge(yaml.YAMLError):
    """A YAML document beyond a limit of :func:`check_yaml_size`; ``path`` locates a list too long."""

    def __init__(self, message, path=""):
        super().__init__(message)
        self.path = path


_EVENT_PARSER = getattr(yaml, "CSafeLoader", yaml.SafeLoader)
"""The parser of :func:`check_yaml_size`: libyaml's where PyYAML has it (ten times faster)."""


class _Open:
    """A collection being parsed: its anchor, its size so far (aliases expanded), its items, its key."""

    def __init__(self, anchor, mapping):
        self.anchor, self.mapping, self.size, self.items, self.key = anchor, mapping, 1, 0, None

    def where(self):
        """The path segment of the item being parsed."""
        return f".{self.key}" if self.mapping else f"[{self.items}]"


def check_yaml_size(text, limit=MAX_YAML_NODES, rows=MAX_FORCE_TABLE_ROWS):
    """Refuse YAML ``text`` beyond ``limit`` nodes once its aliases are expanded, or a list beyond ``rows``.

    The count runs on the parser's events, before any node is composed or
    value built: an alias counts as the whole node it repeats, so a file of
    a few kilobytes that nested aliases expand into billions of values is
    refused as soon as the running count passes ``limit``. No scenario field
    holds more than ``rows`` items (a force table's), so a longer list is
    refused too, naming its path. An alias of a collection still open (a
    recursive document) is refused. Malformed text is left to the loader,
    which says where.

    Raises
    ------
    YamlTooLarge
    yaml.composer.ComposerError
        For a recursive alias.
    """
    sizes, stack, total = {}, [], 0  # sizes: anchor -> size of its node (aliases expanded)
    try:
        for event in yaml.parse(text, Loader=_EVENT_PARSER):
            if isinstance(event, (yaml.SequenceStartEvent, yaml.MappingStartEvent)):
                stack.append(_Open(event.anchor, isinstance(event, yaml.MappingStartEvent)))
                total += 1
                continue
            if isinstance(event, yaml.AliasEvent):
                if any(frame.anchor == event.anchor for frame in stack):
                    raise yaml.composer.ComposerError(
                        None, None, f"recursive alias *{event.anchor}", event.start_mark
                    )
                anchor, size = None, sizes.get(event.anchor, 1)
                total += size
            elif isinstance(event, yaml.ScalarEvent):
                anchor, size = event.anchor, 1
                total += 1
            elif isinstance(event, (yaml.SequenceEndEvent, yaml.MappingEndEvent)):
                frame = stack.pop()
                anchor, size = frame.anchor, frame.size
            else:
                continue
            if anchor is not None:
                sizes[anchor] = size
            if stack:
                parent = stack[-1]
                parent.size += size
                if parent.mapping and parent.items % 2 == 0:
                    parent.key = event.value if isinstance(event, yaml.ScalarEvent) else "?"
                parent.items += 1
                if not parent.mapping and parent.items > rows:
                    path = "".join(frame.where() for frame in stack[:-1]).lstrip(".")
                    raise YamlTooLarge(f"a list of more than {rows} rows, the limit", path)
            if total > limit:
                raise YamlTooLarge(
                    f"the YAML document expands to more than {limit} nodes "
                    "(values, lists, mappings; an alias counts as what it repeats), the limit"
                )
    except (YamlTooLarge, yaml.composer.ComposerError):
        raise
    except yaml.YAMLError:
        return


def load_yaml_bounded(text):
    """The data of YAML ``text`` (safe types only), refused beyond the limit of :func:`check_yaml_size`."""
    check_yaml_size(text)
    return yaml.safe_load(text)


class _TagTolerantLoader(yaml.SafeLoader):
    """A YAML loader that reads a tagged mapping (``!UrdfArm {…}``) as a plain mapping."""


_TagTolerantLoader.add_multi_constructor(
    "!", lambda loader, suffix, node: loader.construct_mapping(node, deep=True)
)


def _load_yaml(text):
    """The data of YAML ``text``, with the tags that name a union's variant read through.

    Refused beyond the node limit of :func:`check_yaml_size`.
    """
    check_yaml_size(text)
    return yaml.load(text, Loader=_TagTolerantLoader)


class _Tagged(dict):
    """A mapping written with a YAML tag: the variant of a union field such as ``arm``."""

    def __init__(self, tag, mapping):
        super().__init__(mapping)
        self.tag = tag


class _TaggingDumper(yaml.SafeDumper):
    pass


_TaggingDumper.add_representer(_Tagged, lambda dumper, data: dumper.represent_mapping(data.tag, dict(data)))


def _union_tags(scenario, keys):
    """Per key of a path, the tag of the current variant where the path goes below a union field."""
    tags, node = [], scenario
    for depth, key in enumerate(keys):
        hint = field_hints(type(node))[key]
        node = getattr(node, key)
        below = depth < len(keys) - 1
        tags.append(f"!{type(node).__name__}" if below and typing.get_origin(hint) is typing.Union else None)
    return tags


def field_type(scenario, path):
    """The declared type of the field at ``path``; raises if there is none."""
    node, hint = scenario, None
    walked = []
    for key in path.split("."):
        walked.append(key)
        hints = field_hints(type(node))
        if key not in hints:
            raise ScenarioError(".".join(walked), "unknown field")
        hint = hints[key]
        node = getattr(node, key)
    return hint


def _overlay(scenario, text, field):
    try:
        data = _load_yaml(text)
    except YamlTooLarge as error:
        raise ScenarioError(error.path or field, str(error)) from None
    except yaml.YAMLError as error:
        mark = getattr(error, "problem_mark", None)
        where = f" at line {mark.line + 1}" if mark is not None else ""
        problem = getattr(error, "problem", None) or "cannot parse"
        if isinstance(error, yaml.reader.ReaderError):
            where, problem = f" at character {error.position}", f"{error.reason} (#x{error.character:04x})"
        raise ScenarioError(field, f"malformed YAML{where}: {problem}") from None
    if not isinstance(data, dict):
        got = "an empty document" if data is None else f"a {type(data).__name__}"
        raise ScenarioError(field, f"expected a mapping of scenario fields, got {got}")
    try:
        return yaml_load_typed(schema=Scenario, data=text, defaults=scenario, retain_map_defaults=True)
    except AssertionError:
        raise ScenarioError(field, "expected a mapping of fields") from None
    except (RuntimeError, ValueError, TypeError) as error:
        raise ScenarioError(field, _yaml_message(str(error))) from None


def _yaml_message(text):
    lines = text.strip().splitlines()
    return lines[0].strip() if lines else "invalid value"


def dump_scenario(scenario):
    """The scenario as YAML text (loads back with :func:`yaml_load_typed`)."""
    return yaml_dump_typed(scenario)
