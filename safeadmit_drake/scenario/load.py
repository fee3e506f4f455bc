"""A scenario from a name, a YAML file or YAML text, with ``--config`` overlays and ``--set`` overrides.

The :class:`~safeadmit_drake.scenario.schema.Scenario` defaults are overlaid with the
named scenario's YAML, then a ``--config`` file, then each ``path=value`` override
(``pydrake.common.yaml.yaml_load_typed``), and the result's fields are checked against their
domains (:func:`~safeadmit_drake.fields.domains.check_domains`). An overlay whose ``arm``
names a ``robot`` of the catalogue fills the arm's fields from its entry first
(:func:`~safeadmit_drake.arms.catalogue.with_robot`).
"""

import copy
import functools
import pathlib
import typing

import yaml
from pydrake.common.yaml import yaml_load_typed

from safeadmit_drake.arms.catalogue import with_robot
from safeadmit_drake.errors import ScenarioError
from safeadmit_drake.fields.domains import (
    check_domains,
    field_hints,
)
from safeadmit_drake.scenario.schema import NAMED_SCENARIO_FOLDER, Scenario, scenario_names
from safeadmit_drake.scenario.yaml_text import (
    Tagged,
    TaggingDumper,
    YamlTooLarge,
    dump_typed,
    load_tagged_yaml,
    read_yaml_file,
)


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
        :data:`~safeadmit_drake.fields.domains.MAX_YAML_BYTES` or expands
        beyond :data:`~safeadmit_drake.fields.domains.MAX_YAML_NODES`.
    """
    name, text, field = _source_text(source)
    scenario = copy.deepcopy(_base_scenario(text, field))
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
    check_domains(scenario)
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


def _is_mapping(text):
    try:
        return isinstance(load_tagged_yaml(text), dict)
    except yaml.YAMLError:
        return True  # malformed YAML: the overlay reports where


def _sets_name(text):
    try:
        data = load_tagged_yaml(text)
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
            value = load_tagged_yaml(text)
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
        nested = {keys[depth]: Tagged(tags[depth], nested) if tags[depth] else nested}
    return _overlay(scenario, yaml.dump(nested, Dumper=TaggingDumper), path)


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


@functools.lru_cache(maxsize=16)
def _base_scenario(text, field):
    """The :class:`Scenario` defaults overlaid with the source's ``text``, read once per text (a campaign's
    worker loads every run's scenario on the same one); callers change a deep copy."""
    return _overlay(Scenario(), text, field)


def _overlay(scenario, text, field):
    try:
        data = load_tagged_yaml(text)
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
    scenario = _with_robot(scenario, data.get("arm"))
    try:
        return yaml_load_typed(schema=Scenario, data=text, defaults=scenario, retain_map_defaults=True)
    except AssertionError:
        raise ScenarioError(field, "expected a mapping of fields") from None
    except (RuntimeError, ValueError, TypeError) as error:
        raise ScenarioError(field, _yaml_message(str(error))) from None


def _with_robot(scenario, arm):
    """``scenario`` with its arm's catalogue fields filled in where the overlay's ``arm`` names a ``robot``.

    The overlay is applied after, so what it gives beside ``robot`` wins.
    """
    if not isinstance(arm, dict) or not isinstance(arm.get("robot"), str) or not arm["robot"]:
        return scenario
    scenario = copy.copy(scenario)
    scenario.arm = with_robot(scenario.arm, arm["robot"])
    return scenario


def _yaml_message(text):
    lines = text.strip().splitlines()
    return lines[0].strip() if lines else "invalid value"


def dump_scenario(scenario):
    """The scenario as YAML text (loads back with :func:`yaml_load_typed`): ``yaml_dump_typed``'s
    text (:func:`~safeadmit_drake.scenario.yaml_text.dump_typed`), which a campaign's and a sweep's
    keys hash."""
    return dump_typed(scenario)
