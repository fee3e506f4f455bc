"""Campaigns as typed configuration: the named ones load, bad ones are refused naming the field."""

import pytest

from safeadmit_drake.errors import ScenarioError
from safeadmit_drake.verify.campaign import campaign_names, load_campaign

BROKEN = [
    "disturbance-above-bound",
    "force-above-bound",
    "gain-init-zero",
    "large-model-mismatch",
    "switching-off",
]


def test_the_named_campaigns_are_within_assumptions_and_one_per_broken_assumption():
    assert campaign_names() == sorted(["within-assumptions", *BROKEN])


def test_within_assumptions_stays_inside_the_papers_bounds():
    c = load_campaign("within-assumptions")
    assert c.force.peak.high <= 1.0  # |f_i| <= f̄_i
    assert c.disturbance.amplitude.high <= 1.0  # ||d|| <= D
    assert -1 < c.desired.low < c.desired.high < 1  # ξ_d in the shrunken set
    assert c.overrides == []


@pytest.mark.parametrize(
    "name, broken",
    [
        ("force-above-bound", lambda c: c.force.peak.low > 1.0),
        ("disturbance-above-bound", lambda c: c.disturbance.amplitude.low > 1.0),
        ("gain-init-zero", lambda c: c.overrides == ["proposed.gain_init=zero"]),
        ("switching-off", lambda c: c.overrides == ["proposed.switching_law=off"]),
        ("large-model-mismatch", lambda c: c.model_error.mass_scale.low <= 0.5),
    ],
)
def test_each_broken_campaign_breaks_its_assumption(name, broken):
    assert broken(load_campaign(name))


def _write(tmp_path, text):
    path = tmp_path / "campaign.yaml"
    path.write_text(text)
    return path


@pytest.mark.parametrize(
    "text, field, words",
    [
        ("horizon: 5\nforce: {pek: {low: 0, high: 1}}\n", "campaign.force.pek", "unknown field"),
        ("wobble: 1\n", "campaign.wobble", "unknown field"),
        ("force: {peak: {low: 1.0, high: 0.5}}\n", "campaign.force.peak", "inverted range"),
        ("bound: {offset_scale: {low: 1.0, high: 1.0}}\n", "campaign.bound.offset_scale", "empty range"),
        ("desired: {low: -1.5, high: 0.5}\n", "campaign.desired", "must lie in"),
        (
            "disturbance: {noise_share: {low: 0.0, high: 2.0}}\n",
            "campaign.disturbance.noise_share",
            "must lie in",
        ),
        ("horizon: 0\n", "campaign.horizon", "must be in"),
        ("force: {bumps: 0}\n", "campaign.force.bumps", "must be an integer"),
        ("overrides: [nonsense]\n", "campaign.overrides", "path.to.field=value"),
    ],
)
def test_a_bad_campaign_names_its_field(tmp_path, text, field, words):
    with pytest.raises(ScenarioError) as error:
        load_campaign(_write(tmp_path, text))
    assert error.value.field == field
    assert words in error.value.message


def test_an_unknown_campaign_names_the_option():
    with pytest.raises(ScenarioError) as error:
        load_campaign("no-such-campaign")
    assert error.value.field == "--campaign"
    assert "within-assumptions" in error.value.message


def test_a_null_range_keeps_the_base_value(tmp_path):
    c = load_campaign(_write(tmp_path, "model_error: {mass_scale: null}\n"))
    assert c.model_error.mass_scale is None
    assert c.model_error.inertia_scale is not None
