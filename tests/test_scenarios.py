import dataclasses

import numpy as np
import pytest
import yaml
from pydrake.common.yaml import yaml_dump_typed, yaml_load_typed

from safeadmit_drake.errors import ScenarioError
from safeadmit_drake.scenario.load import dump_scenario, load_scenario
from safeadmit_drake.scenario.schema import Scenario, scenario_names
from safeadmit_drake.scenario.yaml_text import dump_typed


def test_paper_tracking_is_the_papers_main_simulation():
    s = load_scenario("paper-tracking")
    assert s.duration == 30.0
    assert s.desired_position == [0.1, 0.2]
    assert (s.bound.offset, s.bound.amplitude, s.bound.frequency) == ([0.25, 0.35], [0.01, 0.0], [-0.75, 0.0])
    assert s.force.amplitude == [1.0, 0.0] and s.disturbance.enabled
    assert s.proposed.switching_law == "hysteresis" and s.proposed.gain_init == "nominal"
    assert "paper-tracking" in scenario_names()


@pytest.mark.parametrize(
    "override, path, value",
    [
        ("duration=5", ("duration",), 5.0),
        ("force.profile=paper-literal", ("force", "profile"), "paper-literal"),
        ("force.amplitude=[2, 0.5]", ("force", "amplitude"), [2.0, 0.5]),
        ("disturbance.enabled=false", ("disturbance", "enabled"), False),
        ("proposed.switching_law=off", ("proposed", "switching_law"), "off"),
        ("proposed.hysteresis=0.004", ("proposed", "hysteresis"), 0.004),
        ("proposed.gain_init=zero", ("proposed", "gain_init"), "zero"),
        ("proposed.stiff.stiffness=[50, 50]", ("proposed", "stiff", "stiffness"), [50.0, 50.0]),
        ("simulator.accuracy=1e-5", ("simulator", "accuracy"), 1e-5),
    ],
)
def test_overrides_set_the_named_field_and_keep_the_rest(override, path, value):
    s = load_scenario("paper-tracking", overrides=[override])
    node = s
    for key in path:
        node = getattr(node, key)
    assert node == value
    assert s.proposed.stiff.damping == [50.0, 50.0]  # a sibling default survives


@pytest.mark.parametrize(
    "override, field, message",
    [
        ("force.amplitud=1", "force.amplitud", "unknown field"),
        ("nonsense=1", "nonsense", "unknown field"),
        ("simulator.foo=1", "simulator.foo", "unknown field"),
        ("duration=abc", "duration", "convert"),
        ("proposed.hysteresis=[1, 2]", "proposed.hysteresis", "float"),
        ("disturbance.enabled=3", "disturbance.enabled", "bool"),
        ("force.amplitude=abc", "force.amplitude", "expected a list"),
        ("force.amplitude=[1,", "force.amplitude", "malformed"),
        ("proposed.stiff=1", "proposed.stiff", "mapping"),
        ("no_equals_sign", "--set", "path.to.field=value, got 'no_equals_sign'"),
        ("=1", "--set", "path.to.field=value, got '=1'"),
    ],
)
def test_bad_overrides_name_the_field(override, field, message):
    with pytest.raises(ScenarioError, match=message) as info:
        load_scenario("paper-tracking", overrides=[override])
    assert info.value.field == field


def test_config_file_overlay_and_its_errors(tmp_path):
    good = tmp_path / "good.yaml"
    good.write_text("duration: 4.0\nproposed: {hysteresis: 0.002}\n")
    s = load_scenario("paper-tracking", config_file=str(good))
    assert (s.duration, s.proposed.hysteresis, s.proposed.switching_law) == (4.0, 0.002, "hysteresis")
    for text, message in [("duration: [1\n", "malformed YAML at line"), ("durration: 3\n", "durration")]:
        bad = tmp_path / "bad.yaml"
        bad.write_text(text)
        with pytest.raises(ScenarioError, match=message) as info:
            load_scenario("paper-tracking", config_file=str(bad))
        assert info.value.field == "--config"
    with pytest.raises(ScenarioError, match="cannot read"):
        load_scenario("paper-tracking", config_file=str(tmp_path / "missing.yaml"))


def test_unknown_scenario():
    with pytest.raises(ScenarioError, match="unknown scenario 'paper-trekking'"):
        load_scenario("paper-trekking")


def test_dump_round_trips():
    s = load_scenario("paper-tracking", overrides=["force.amplitude=[3, 1]", "simulator.accuracy=1e-5"])
    text = dump_scenario(s)
    again = yaml_load_typed(schema=Scenario, data=text)
    assert again.force == s.force and again.simulator.accuracy == 1e-5
    assert dump_scenario(again) == text


@pytest.mark.parametrize("name", scenario_names())
def test_the_libyaml_text_of_a_scenario_is_drakes_own(name):
    # A campaign's and a sweep's keys hash this text: it must not change with the emitter.
    scenario = load_scenario(name)
    scenario.description = "ξ in ‖k_c‖: a \"quoted\", 'long' description # not a comment " * 4
    scenario.force.values = [[0.1 * k + 1e-17, -3e300, float("inf")] for k in range(40)]
    scenario.force.times = [k / 3 for k in range(40)]
    for data in (scenario, scenario.arm, scenario.force):
        assert dump_typed(data) == yaml_dump_typed(data)


PRINTABLE = [chr(c) for c in range(32, 127)] + [" "] * 40 + ["#: ", "'", '"', "- ", ": ", "? ", "&", "*"] * 3
ANY = [chr(c) for c in range(1, 128)] + list("ξ‖é😀\u00a0\u2028\ufeff\x85") + [" "] * 40


@pytest.mark.parametrize("alphabet", [PRINTABLE, ANY], ids=["printable-ascii", "any"])
def test_the_libyaml_text_of_any_name_and_description_is_drakes_own(alphabet):
    rng = np.random.default_rng(len(alphabet))
    scenario = load_scenario("paper-tracking")
    for _ in range(200):
        scenario.description = "".join(rng.choice(alphabet, size=rng.integers(0, 300)))
        scenario.name = "".join(rng.choice(alphabet, size=rng.integers(0, 30)))
        assert dump_typed(scenario) == yaml_dump_typed(scenario)


@dataclasses.dataclass
class _Either:
    value: str | float = "text"


@pytest.mark.parametrize("value", ["text", 1.5])
def test_a_scalar_of_a_unions_later_variant_keeps_drakes_tag(value):
    assert dump_typed(_Either(value)) == yaml_dump_typed(_Either(value))
    assert ("!!float" in dump_typed(_Either(value))) == isinstance(value, float)


def test_without_libyaml_the_text_is_drakes_own(monkeypatch):
    scenario = load_scenario("paper-tracking")
    monkeypatch.delattr(yaml, "CSafeDumper")
    assert dump_typed(scenario) == yaml_dump_typed(scenario)


def test_a_scenario_loads_from_a_name_a_file_or_text(tmp_path):
    named = load_scenario("paper-comparison")
    mine = tmp_path / "my-box.yaml"
    mine.write_text("bound: {offset: [0.35, 0.35], amplitude: [0.0, 0.0]}\ncontrollers: [ablf]\n")
    from_file = load_scenario(str(mine), overrides=["duration=5"])
    assert (from_file.name, from_file.controllers, from_file.duration) == ("my-box", ["ablf"], 5.0)
    assert from_file.bound == named.bound
    from_text = load_scenario("name: inline\nbound: {offset: [0.3, 0.3]}\n")
    assert from_text.name == "inline" and from_text.bound.offset == [0.3, 0.3]
    assert load_scenario("duration: 7").name == "custom"


def test_a_config_text_overlays_like_a_config_file(tmp_path):
    text = "proposed: {hysteresis: 0.002}\nduration: 4.0\n"
    path = tmp_path / "config.yaml"
    path.write_text(text)
    from_text = load_scenario("paper-tracking", config_text=text, overrides=["duration=3"])
    from_file = load_scenario("paper-tracking", config_file=path, overrides=["duration=3"])
    assert dump_scenario(from_text) == dump_scenario(from_file)
    assert (from_text.proposed.hysteresis, from_text.duration) == (0.002, 3.0)


@pytest.mark.parametrize(
    "source, message",
    [("missing.yaml", "cannot read missing.yaml"), ("paper-trekking", "unknown scenario 'paper-trekking'")],
)
def test_an_unknown_or_unreadable_source_names_the_scenario(source, message):
    with pytest.raises(ScenarioError, match=message) as info:
        load_scenario(source)
    assert info.value.field == "scenario"


def test_the_named_scenarios_ship_as_yaml_files():
    from safeadmit_drake.scenario.schema import NAMED_SCENARIO_FOLDER

    assert scenario_names() == sorted(p.stem for p in NAMED_SCENARIO_FOLDER.glob("*.yaml"))
    assert {"paper-tracking", "paper-comparison", "paper-comparison-tight", "hardware-single-link"} <= set(
        scenario_names()
    )


def test_aliases_that_expand_past_the_node_limit_are_refused_early(tmp_path):
    import time

    from safeadmit_drake.fields.domains import MAX_YAML_NODES

    # Nine levels of ten aliases: 10⁹ numbers in 600 bytes; refused after ~2·10⁶ counted nodes.
    text = "".join(
        [f"a0: &a0 [{', '.join(['1.0'] * 10)}]\n"]
        + [f"a{k}: &a{k} [{', '.join([f'*a{k - 1}'] * 10)}]\n" for k in range(1, 9)]
        + ["force: {profile: table, values: [*a8]}\n"]
    )
    path = tmp_path / "bomb.yaml"
    path.write_text(text)
    started = time.perf_counter()
    with pytest.raises(ScenarioError, match=f"more than {MAX_YAML_NODES} nodes") as info:
        load_scenario("paper-tracking", config_file=path)
    assert time.perf_counter() - started < 5.0
    assert info.value.field == "--config"
    with pytest.raises(ScenarioError, match=f"more than {MAX_YAML_NODES} nodes") as info:
        load_scenario("paper-tracking", config_text=text)  # a sweep point's copy of the file
    assert info.value.field == "--config"
    with pytest.raises(ScenarioError, match=f"more than {MAX_YAML_NODES} nodes") as info:
        load_scenario(str(path))
    assert info.value.field == str(path)


def test_the_node_count_expands_aliases_and_refuses_recursion():
    import yaml

    from safeadmit_drake.scenario.yaml_text import YamlTooLarge, check_yaml_size

    text = "a: &x [1, 2, 3]\nb: [*x, *x]\n"  # 1 mapping, 2 keys, a: 4 nodes, b: 1 + 2 × 4 = 9
    check_yaml_size(text, limit=16)
    with pytest.raises(YamlTooLarge, match="more than 15 nodes"):
        check_yaml_size(text, limit=15)
    with pytest.raises(yaml.YAMLError, match="recursive alias"):
        check_yaml_size("a: &x [1, *x]\n")


@pytest.mark.parametrize(
    "content, message",
    [
        (b"", "expected a mapping of scenario fields, got an empty document"),
        (b"# only a comment\n", "got an empty document"),
        (b"[1, 2]\n", "got a list"),
        (b"duration: 3\xff\n", "is not UTF-8 text"),
        (b"\x7fELF\x02\x01\x01\x00\x00\x00\x00\x00", "special characters are not allowed"),
    ],
)
def test_an_empty_binary_or_non_mapping_file_is_refused_naming_it(tmp_path, content, message):
    path = tmp_path / "bad.yaml"
    path.write_bytes(content)
    with pytest.raises(ScenarioError, match=message) as info:
        load_scenario("paper-tracking", config_file=path)
    assert info.value.field == "--config"
    with pytest.raises(ScenarioError, match=message) as info:
        load_scenario(str(path))
    assert info.value.field in (str(path), "scenario")  # unreadable as text: the read names it "scenario"
    assert str(path) in str(info.value)


def test_a_config_file_is_read_with_a_size_cap(tmp_path, monkeypatch):
    from safeadmit_drake.scenario import yaml_text

    monkeypatch.setattr(yaml_text, "MAX_YAML_BYTES", 1000)
    path = tmp_path / "big.yaml"
    path.write_text("duration: 3.0\n" + "# padding\n" * 100)
    with pytest.raises(ScenarioError, match="larger than the limit of 1000 bytes") as info:
        load_scenario("paper-tracking", config_file=path)
    assert info.value.field == "--config"
    with pytest.raises(ScenarioError, match="larger than the limit") as info:
        load_scenario("paper-tracking", config_file="/dev/zero")
    assert info.value.field == "--config"


def test_a_force_table_beyond_its_row_limit_is_refused(monkeypatch):
    from safeadmit_drake.fields import domains as scenario_domains

    monkeypatch.setattr(scenario_domains, "MAX_FORCE_TABLE_ROWS", 3)
    rows = "[" + ", ".join(["[0, 0]"] * 4) + "]"
    times = "[" + ", ".join(str(k) for k in range(4)) + "]"
    for path, value in [("force.values", rows), ("force.times", times)]:
        with pytest.raises(ScenarioError, match="4 rows exceed the limit of 3") as info:
            load_scenario("paper-tracking", overrides=["force.profile=table", f"{path}={value}"])
        assert info.value.field == path


def test_a_list_beyond_the_row_limit_is_refused_while_parsing_naming_its_path():
    import time

    from safeadmit_drake.fields.domains import MAX_FORCE_TABLE_ROWS
    from safeadmit_drake.scenario.yaml_text import YamlTooLarge, check_yaml_size

    with pytest.raises(YamlTooLarge, match="more than 3 rows") as info:
        check_yaml_size("a: {b: [[1, 2, 3], [4, [5, 6, 7, 8]]]}\n", rows=3)
    assert info.value.path == "a.b[1][1]"
    check_yaml_size("a: {b: [[1, 2, 3], [4, [5, 6, 7]]]}\n", rows=3)
    # A table one row too long: refused by the parse alone, before PyYAML builds 10⁵ values (~10 s).
    text = f"force: {{profile: table, times: [{', '.join(['0'] * (MAX_FORCE_TABLE_ROWS + 1))}]}}\n"
    started = time.perf_counter()
    with pytest.raises(ScenarioError, match=f"a list of more than {MAX_FORCE_TABLE_ROWS} rows") as info:
        load_scenario("paper-tracking", config_text=text)
    assert time.perf_counter() - started < 5.0
    assert info.value.field == "force.times"
