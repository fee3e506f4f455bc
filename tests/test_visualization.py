"""Meshcat view: a recorded run saves a self-contained HTML animation of the arm and its box."""

import base64
import re

import numpy as np
import pytest
from pydrake.geometry import Meshcat, MeshcatParams

from safeadmit_drake.cli import main
from safeadmit_drake.metrics import summarize
from safeadmit_drake.scenarios import load_scenario
from safeadmit_drake.simulate import simulate
from safeadmit_drake.visualization import PUBLISH_PERIOD

EARLY_PUSH = [
    "disturbance.start=0.5",
    "disturbance.end=3.0",
    "disturbance.sine_amplitude=2.0",
    "disturbance.sine_frequency=3.0",
]
"""A strong unmeasured push from t = 0.5 s, so that a short run moves the arm."""


@pytest.fixture(scope="module")
def meshcat():
    return Meshcat(MeshcatParams(host="localhost"))


def _commands(html):
    """The Meshcat commands embedded in a static HTML page, decoded."""
    msgpack = pytest.importorskip("msgpack")
    chunks = re.findall(r"data:application/octet-binary;base64,([A-Za-z0-9+/=]+)", html)
    return [msgpack.unpackb(base64.b64decode(chunk), strict_map_key=False) for chunk in chunks]


def test_record_writes_a_self_contained_animation(tmp_path, capsys):
    path = tmp_path / "run.html"
    args = ["run", "paper-tracking", "--duration", "2", "--out", str(tmp_path / "out"), "--record", str(path)]
    assert main([*args, *(a for item in EARLY_PUSH for a in ("--set", item))]) == 0
    assert f"wrote {path}" in capsys.readouterr().out
    html = path.read_text()
    assert html.lstrip().startswith("<!DOCTYPE html>")
    assert not re.search(r"<script[^>]+src=", html) and not re.search(r"<link[^>]+href=", html)

    commands = _commands(html)
    objects = {c["path"] for c in commands if c["type"] == "set_object"}
    assert {"/safe_box/bound", "/safe_box/reference_limit", "/safe_box/reference"} <= objects
    assert {"/safe_box/smallest", "/safe_box/largest"} <= objects  # k_c1(t) varies
    (animation,) = [c for c in commands if c["type"] == "set_animation"]
    tracks = {(a["path"], t["name"]): t["keys"] for a in animation["animations"] for t in a["clip"]["tracks"]}
    frames = round(2.0 / PUBLISH_PERIOD) + 1
    bound = tracks[("/safe_box/bound", ".scale")]
    assert len(bound) >= frames - 10
    k1 = np.array([key["value"][0] for key in bound])
    times = np.array([key["time"] for key in bound]) * PUBLISH_PERIOD
    np.testing.assert_allclose(k1, 0.25 + 0.01 * np.sin(-0.75 * times), atol=2 * 0.01 * 0.75 * PUBLISH_PERIOD)
    link = np.array([key["value"] for key in tracks[("/drake/visualizer/two_link_arm/link2", ".position")]])
    assert np.ptp(link, axis=0).max() > 1e-3  # the arm moves in the animation


def test_view_changes_the_run_only_within_the_integrator_accuracy(meshcat):
    # The view's periodic publish events end integrator steps, so the step sequence differs;
    # at accuracy 1e-3 the trajectories then agree to about 1e-4 m.
    scenario = load_scenario("paper-tracking", overrides=EARLY_PUSH, duration=3.0)
    plain = summarize(simulate(scenario), scenario)
    viewed = summarize(simulate(scenario, meshcat=meshcat), scenario)
    assert viewed["mode_switches"] == plain["mode_switches"]
    for name in ("max_constraint_value", "max_reference_constraint_value"):
        assert viewed[name] == pytest.approx(plain[name], abs=2e-4), name
    for name in ("ise", "itae", "rms_control"):
        assert viewed[name] == pytest.approx(plain[name], rel=2e-2), name
    assert meshcat.HasPath("/safe_box/bound") and meshcat.HasPath("/drake/visualizer/two_link_arm")


def test_meshcat_needs_a_planar_task(tmp_path, capsys):
    args = ["run", "hardware-single-link", "--record", str(tmp_path / "x.html"), "--out", str(tmp_path)]
    assert main(args) == 2
    assert capsys.readouterr().err.startswith("safeadmit: error: desired_position: the Meshcat view")
