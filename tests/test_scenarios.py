import pytest
from pydrake.common.yaml import yaml_load_typed

from safeadmit_drake.errors import ScenarioError
from safeadmit_drake.scenarios import Scenario, dump_scenario, load_scenario, scenario_names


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
    from safeadmit_drake.scenarios import NAMED_SCENARIO_FOLDER

    assert scenario_names() == sorted(p.stem for p in NAMED_SCENARIO_FOLDER.glob("*.yaml"))
    assert {"paper-tracking", "paper-comparison", "paper-comparison-tight", "hardware-single-link"} <= set(
        scenario_names()
    )
