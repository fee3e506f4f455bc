"""YAML text read within bounds: a file's size, a document's nodes with its aliases expanded, a list's rows;
the tagged mappings of a union field (``arm: !UrdfArm {…}``) read and written; a typed object's text
(:func:`dump_typed`) written by libyaml."""

import yaml
from pydrake.common import yaml as drake_yaml

from safeadmit_drake.errors import ScenarioError
from safeadmit_drake.fields.domains import (
    MAX_FORCE_TABLE_ROWS,
    MAX_YAML_BYTES,
    MAX_YAML_NODES,
)


def read_yaml_file(path, field):
    """The text of a YAML file, read with a size cap and decoded as UTF-8.

    Raises
    ------
    ScenarioError
        Naming ``field`` when the file cannot be read, is larger than
        :data:`~safeadmit_drake.fields.domains.MAX_YAML_BYTES` or is not UTF-8.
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
    return _load(text, _EVENT_PARSER, yaml.SafeLoader)


def _load(text, fast, plain):
    """``text`` loaded by the ``fast`` loader (libyaml's parser), or where it fails by the ``plain`` one.

    The pure-Python parser is ten times slower but its errors are the ones a user is told
    (the same loader, so the same data, where both read the text).
    """
    try:
        return yaml.load(text, Loader=fast)
    except yaml.YAMLError:
        return yaml.load(text, Loader=plain)


def _read_tags_through(loader_class):
    """``loader_class`` reading a tagged mapping (``!UrdfArm {…}``) as a plain mapping."""
    loader = type(f"TagTolerant{loader_class.__name__}", (loader_class,), {})
    loader.add_multi_constructor("!", lambda loader, suffix, node: loader.construct_mapping(node, deep=True))
    return loader


_FAST_TAG_TOLERANT = _read_tags_through(_EVENT_PARSER)
_TAG_TOLERANT = _read_tags_through(yaml.SafeLoader)


def load_tagged_yaml(text):
    """The data of YAML ``text``, with the tags that name a union's variant read through.

    Refused beyond the node limit of :func:`check_yaml_size`.
    """
    check_yaml_size(text)
    return _load(text, _FAST_TAG_TOLERANT, _TAG_TOLERANT)


class Tagged(dict):
    """A mapping written with a YAML tag: the variant of a union field such as ``arm``."""

    def __init__(self, tag, mapping):
        super().__init__(mapping)
        self.tag = tag


class TaggingDumper(yaml.SafeDumper):
    pass


TaggingDumper.add_representer(Tagged, lambda dumper, data: dumper.represent_mapping(data.tag, dict(data)))


class _DrakeScalarTag(Exception):
    """A scalar of a union's later variant, which Drake's own emitter tags (``!!float 1.0``)."""


class _LibyamlFlowDumper(getattr(yaml, "CSafeDumper", yaml.SafeDumper)):
    """Drake's "drake flow" style (pydrake's ``_DrakeFlowSchemaDumper``) on libyaml's emitter:
    a mapping on one line only when empty, a sequence on one line when its items are scalars, a
    dict's ``_tag`` as the mapping's tag."""

    def represent_mapping(self, tag, mapping, flow_style=None):
        node = super().represent_mapping(tag, mapping, flow_style)
        node.flow_style = len(node.value) == 0
        return node

    def represent_tagged_dict(self, data):
        if "_tag" in data:
            data = dict(data)
            return self.represent_mapping(data.pop("_tag"), data)
        return self.represent_dict(data)

    def refuse_explicit_scalar(self, data):
        raise _DrakeScalarTag


_LibyamlFlowDumper.add_representer(dict, _LibyamlFlowDumper.represent_tagged_dict)
_LibyamlFlowDumper.add_representer(
    drake_yaml._SchemaDumper.ExplicitScalar, _LibyamlFlowDumper.refuse_explicit_scalar
)


def dump_typed(data):
    """``pydrake.common.yaml.yaml_dump_typed(data)``, the same text, emitted by libyaml (ten times faster).

    Where PyYAML has no libyaml, for a scalar of a union's later variant (which Drake's emitter
    tags with its own prefix) and for text beyond printable ASCII (whose escapes the two
    emitters fold into lines differently), Drake's function writes it.
    """
    if not hasattr(yaml, "CSafeDumper"):
        return drake_yaml.yaml_dump_typed(data)
    root = drake_yaml._yaml_dump_typed_item(obj=data, schema=type(data))
    if not _ascii_only(root):
        return drake_yaml.yaml_dump_typed(data)
    try:
        return yaml.dump(root, Dumper=_LibyamlFlowDumper, default_flow_style=None, sort_keys=False)
    except _DrakeScalarTag:
        return drake_yaml.yaml_dump_typed(data)


def _ascii_only(node):
    """Whether every string of a tree of lists, dicts and scalars (keys too) is printable ASCII."""
    if isinstance(node, str):
        return node.isascii() and node.isprintable()
    if isinstance(node, dict):
        return all(_ascii_only(key) and _ascii_only(value) for key, value in node.items())
    if isinstance(node, list):
        return all(map(_ascii_only, node))
    return True
