"""``safeadmit drive`` on the stand-in: the loop in robot time, the watchdog's faults, a push from Meshcat."""

import importlib.metadata
import importlib.util
import json
import os
import pathlib
import re
import select
import signal
import socket
import subprocess
import sys
import time

import numpy as np
import pytest
from process_tree import naming, still_running

from safeadmit_drake.cli import main
from safeadmit_drake.scenario.load import dump_scenario, load_scenario
from safeadmit_drake.simulation.metrics import summarize
from safeadmit_drake.systems.sampled_proposed_controller import SampledProposedController

if importlib.util.find_spec("pylibfranka") is None or importlib.util.find_spec("franky_sim") is None:
    pytest.skip("needs the franka extra (pylibfranka, franky-sim)", allow_module_level=True)

from safeadmit_drake.drivers.franka import LOST_CONNECTION, ROBOT_TIME_GAP, STALLED, FrankaDriver  # noqa: E402
from safeadmit_drake.drivers.stand_in import (  # noqa: E402
    COMMAND_PORT,
    AddressInUse,
    StandIn,
    gravity_phantom_force,
)
from safeadmit_drake.simulation.simulate import simulate  # noqa: E402

PERIOD = 1e-3
PUSH = [[0.35, 0.15, 0.2, 4.0, 3.0, 0.0]]
"""A push of 4 N along x and 3 N along y, from 0.05 s to 0.65 s (raised-cosine flanks)."""
PUSHED = ["driver=!FrankaArm {}", "force.profile=bumps", f"force.bumps={PUSH}", "disturbance.enabled=false"]
FAULT_AT = 0.2
"""The robot time (s) at which each fault is injected."""
SAMPLED = ["control.sampled=true", "control.force_input=observer", "safety.enabled=true"]
"""What a drive needs of a scenario that is simulated otherwise (panda-box, docs/examples/ur5.yaml); the
arm is refused before the safety layer's sizes are checked."""
AT_REST = "the safety monitor faults with the arm at rest at its initial pose"
UR5 = str(pathlib.Path(__file__).parents[1] / "docs" / "examples" / "ur5.yaml")
try:
    HAS_ROBOTS = bool(importlib.metadata.distribution("example-robot-data"))
except importlib.metadata.PackageNotFoundError:
    HAS_ROBOTS = False


def _drive(tmp_path, scenario, faults=None, push=None, view=None):
    """The result of driving ``scenario`` on a stand-in (with ``faults``), the stand-in's process."""
    driver = FrankaDriver(scenario)
    path = tmp_path / "scenario.yaml"
    path.write_text(dump_scenario(scenario))
    with StandIn(path, driver.built.initial_positions, faults=faults) as stand:
        scenario.driver.hostname = stand.hostname
        driver.stand_in = stand
        driver.push = None if push is None else (lambda: push(stand, driver))
        driver.view = view
        return driver.run(), stand.process


def test_the_stand_in_runs_the_controller_once_per_packet_and_keeps_the_pushed_hand_in_its_box(tmp_path):
    scenario = load_scenario("fr3-box", overrides=PUSHED, duration=1.0)
    scheduling = os.sched_getscheduler(0), os.sched_getparam(0)
    result, process = _drive(tmp_path, scenario)
    assert process.poll() is not None  # stopped at the end
    # libfranka made this thread SCHED_FIFO for the motion where it could; the driver restores it.
    assert (os.sched_getscheduler(0), os.sched_getparam(0)) == scheduling
    assert result.failure is None
    # One cycle per packet, 1 ms of robot time each, whatever the wall time of a cycle.
    np.testing.assert_allclose(result.step_time, np.arange(1001) * PERIOD, rtol=0, atol=1e-12)
    summary = summarize(result, scenario)
    assert summary["status"] == "completed" and summary["verdict"] == "safe"
    assert summary["max_constraint_value"] < 0
    assert summary["driver_cycles"] == 1001
    E = result.step_signals["task_state"]
    assert E[-1, 0] > 5e-3 and E[-1, 1] > 5e-3  # pushed along +x and +y: the hand moved
    # The torque sent meets the FR3's rate limit at every packet (τ̇_max T = 1 N m); the record at
    # a packet is the torque held up to it, the first one's precedes the first update.
    applied = result.step_signals["actuation"][1:]
    assert np.max(np.abs(np.diff(applied, axis=0))) <= 1000.0 * PERIOD + 1e-9
    # The observer sees the push on the stand-in. Its estimate's peak is above the push's, by at
    # most 3/4 of it here (measured: 1.5): MuJoCo's joints have rotor inertia (armature, 0.074 to
    # 0.195 kg m²) that the controller's model lacks, so the torque that accelerates it is read
    # as more push while the hand speeds up; after the push it returns toward the standing phantom
    # force of the two gravity models (below 0.4 N, benchmarks/bench_drive.py), less the rotor
    # inertia's share of the arm's braking, read as a pull: within 15 % of the push at the end
    # (measured 0.41 N on x in one CI run, below 0.4 N in others).
    estimate, force = result.step_signals["force_estimate"], result.step_signals["interaction_force"]
    assert np.max(force[:, 0]) == pytest.approx(4.0)
    assert 4.0 <= np.max(estimate[:, 0]) <= 1.75 * 4.0
    assert np.all(np.abs(estimate[-1]) < 0.15 * 4.0)


def _nan_torque_from(monkeypatch, after):
    sample = SampledProposedController.sample

    def faulty(self, t, *arguments):
        result = sample(self, t, *arguments)
        return result._replace(torque=np.full(7, np.nan)) if t >= after - 1e-9 else result

    monkeypatch.setattr(SampledProposedController, "sample", faulty)


def _kill_at(stand, driver):
    if driver.cycles == round(FAULT_AT / PERIOD):  # at the cycle of t = FAULT_AT
        os.kill(stand.pid, signal.SIGKILL)
        stand.process.wait()  # dead before this cycle's command is sent
    return np.zeros(3)


def _stall_at(stand, driver):
    if driver.cycles == round(FAULT_AT / PERIOD):
        time.sleep(0.08)
    return np.zeros(3)


@pytest.mark.parametrize(
    "fault, faults, push, message, detected",
    [
        ("a lost packet", {"skip_state_at": FAULT_AT}, None, ROBOT_TIME_GAP, FAULT_AT + 2 * PERIOD),
        ("a robot gone silent", {"silent_at": FAULT_AT}, None, LOST_CONNECTION, FAULT_AT),
        ("a killed stand-in", None, _kill_at, LOST_CONNECTION, FAULT_AT),
        ("a stalled controller", None, _stall_at, STALLED, FAULT_AT),
        ("a NaN torque", None, None, "safety_monitor: the commanded torque of joint 0 is nan",
         FAULT_AT + PERIOD),
    ],
)
def test_each_fault_ends_the_motion_within_one_cycle_with_its_message_and_the_log_kept(
    tmp_path, monkeypatch, fault, faults, push, message, detected
):
    if fault == "a NaN torque":
        _nan_torque_from(monkeypatch, FAULT_AT)
    # The stall (80 ms) against a 50 ms limit; the other faults with a limit no loaded machine's
    # cycle reaches, so killing and reaping the stand-in is never taken for a stall.
    limit = 0.05 if fault == "a stalled controller" else 1.0
    scenario = load_scenario("fr3-box", overrides=[*PUSHED, f"driver.max_cycle_time={limit}"], duration=1.0)
    result, _ = _drive(tmp_path, scenario, faults, push)
    assert result.failure is not None and message in result.failure.reason
    assert result.failure.reason.startswith("safety_monitor:" if fault == "a NaN torque" else "watchdog:")
    # Found at the first packet that shows it: the one after a lost packet, the next sample
    # for a torque the monitor checks once it was held; the cycle of the fault otherwise.
    assert result.failure.time == pytest.approx(detected, abs=1e-9)
    # The log runs up to the last cycle before the motion was ended.
    assert result.step_time[-1] == pytest.approx(FAULT_AT, abs=1e-9)
    assert result.step_signals["task_state"].shape[0] == result.step_time.size
    summary = summarize(result, scenario)
    assert summary["status"] == "failed" and summary["verdict"] == "inconclusive"


def test_drive_writes_the_runs_files_and_exits_1_when_the_motion_is_ended(tmp_path, monkeypatch, capsys):
    _nan_torque_from(monkeypatch, 0.1)
    out = tmp_path / "out"
    address = "127.61.62.63"
    argv = ["drive", "fr3-box", "--stand-in", "--robot", address, "--duration", "0.3", "--out", str(out)]
    status = main(argv)
    captured = capsys.readouterr()
    assert status == 1
    assert f"franky-sim's FR3 at {address} " in captured.out
    assert "the motion was ended: safety_monitor: the commanded torque of joint 0 is nan" in captured.err
    pid = int(re.search(r"\(process (\d+)\)", captured.out).group(1))
    with pytest.raises(ProcessLookupError):
        os.kill(pid, 0)  # the stand-in was stopped
    run = json.loads((out / "summary.json").read_text())["runs"]["proposed"]
    assert run["status"] == "failed" and run["failure_time"] == pytest.approx(0.101)
    with np.load(out / "proposed.npz") as log:
        assert log["time"][-1] == pytest.approx(0.101) and log["task_state"].shape[1] == 6


@pytest.mark.parametrize(
    "argv, field",
    [
        (["drive", "fr3-box", "--robot", "10.11.12.13"], "driver.max_cycle_time"),
        (["drive", "fr3-box", "--robot", "10.11.12.13", "--set", "driver.max_cycle_time=0.0009", "--push",
          "meshcat"], "--push"),
        (["drive", "fr3-box", "--stand-in", "--set", "safety.enabled=false"], "safety.enabled"),
        (["drive", "fr3-box", "--stand-in", "--robot", "10.11.12.13"], "--robot"),
        (["run", "fr3-box", "--set", "driver=!FrankaArm {hostname: 127.0.0.1}"], "driver"),
    ],
)
def test_the_watchdog_and_the_safety_layer_cannot_be_loosened_on_a_real_robot(argv, field, tmp_path, capsys):
    assert main([*argv, "--out", str(tmp_path / "out")]) == 2
    assert capsys.readouterr().err.startswith(f"safeadmit: error: {field}:")
    assert not (tmp_path / "out").exists()  # refused before any folder or robot is touched


def _sets(overrides):
    return [arg for value in overrides for arg in ("--set", value)]


@pytest.mark.parametrize(
    "argv, message",
    [
        (["fr3-box", "--set", "driver=!DrakePlant {}"],
         "driver: `safeadmit drive` drives a Franka arm (!FrankaArm), not !DrakePlant"),
        (["fr3-box", "--set", "safety.joint_margin=3"],
         f"safety.joint_margin: {AT_REST}: joint 3 is at"),
        (["fr3-box", "--set", f"safety.torque_limit={[0.01] * 7}"],
         f"safety.torque_limit: {AT_REST}: the commanded torque of joint 1 is "),
        (["fr3-box", "--duration", "0.0001"],
         "duration: a drive lasts at least one period of the FR3 (0.001 s)"),
        (["panda-box", *_sets(SAMPLED)], "arm: a Franka driver moves the FR3's 7 joints ['fr3_joint1', "),
        pytest.param([UR5, *_sets(SAMPLED)], "arm: a Franka driver moves the FR3's 7 joints",
                     marks=pytest.mark.skipif(not HAS_ROBOTS, reason="needs the robots extra")),
    ],
    ids=["a-drake-plant", "a-joint-margin-wider-than-q0s-room", "a-torque-limit-below-gravity", "no-period",
         "the-panda", "the-ur5"],
)
def test_the_driver_refuses_what_it_cannot_drive_before_anything_moves(argv, message, tmp_path, capsys):
    out = tmp_path / "out"
    assert main(["drive", *argv, "--stand-in", "--out", str(out)]) == 2
    captured = capsys.readouterr()
    assert captured.err.startswith(f"safeadmit: error: {message}") and captured.err.count("\n") == 1
    assert "stand-in:" not in captured.out and not out.exists()  # no stand-in started, no folder made


def test_the_ur5_at_a_running_stand_in_is_refused_as_the_wrong_arm(tmp_path, capsys):
    if not HAS_ROBOTS:
        pytest.skip("needs the robots extra (example-robot-data)")
    scenario = load_scenario("fr3-box", overrides=["driver=!FrankaArm {}"])
    path = tmp_path / "scenario.yaml"
    path.write_text(dump_scenario(scenario))
    with StandIn(path, FrankaDriver(scenario).built.initial_positions) as stand:
        argv = ["drive", UR5, "--robot", stand.hostname, *_sets(SAMPLED), "--out", str(tmp_path / "out")]
        assert main(argv) == 2
    err = capsys.readouterr().err
    assert err.startswith("safeadmit: error: arm: a Franka driver moves the FR3's 7 joints")
    assert err.endswith("this arm has 6: ['shoulder_pan_joint', 'shoulder_lift_joint', 'elbow_joint', "
                        "'wrist_1_joint', 'wrist_2_joint', 'wrist_3_joint']\n")


def test_a_stand_in_address_in_use_is_refused_naming_robot_and_the_stand_in_says_so_itself(tmp_path, capsys):
    address = "127.71.72.73"
    scenario = load_scenario("fr3-box", overrides=["driver=!FrankaArm {}"])
    path = tmp_path / "scenario.yaml"
    path.write_text(dump_scenario(scenario))
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as taken:
        taken.bind((address, COMMAND_PORT))
        taken.listen()
        argv = ["drive", "fr3-box", "--stand-in", "--robot", address, "--out", str(tmp_path / "out")]
        assert main(argv) == 2
        assert capsys.readouterr().err == (
            f"safeadmit: error: --robot: {address} is in use: a robot or stand-in listens on its port "
            f"{COMMAND_PORT}; give another loopback address, or leave --robot out\n"
        )
        assert not (tmp_path / "out").exists()
        # Taken between that check and the stand-in's start: the stand-in reports it and exits 2.
        stand = StandIn(path, FrankaDriver(scenario).built.initial_positions, hostnames=[address])
        with pytest.raises(AddressInUse, match=re.escape(address)):
            stand.__enter__()
        assert stand.process.returncode == 2


@pytest.mark.parametrize(
    "overrides, verdict, status",
    [
        ([], "safe", 0),
        # 8 N along x for 0.6 s on the compliant mode alone carries the hand through the x wall; the
        # monitor's box margin of 1 m lets the motion complete.
        (["force.bumps=[[0.35, 0.15, 0.2, 8.0, 0.0, 0.0]]", "proposed.switching_law=off",
          "safety.box_margin=1"], "unsafe", 1),
    ],
    ids=["safe", "unsafe"],
)
def test_a_completed_drive_exits_0_only_when_its_verdict_is_safe(overrides, verdict, status, tmp_path,
                                                                  capsys):
    out = tmp_path / "out"
    argv = ["drive", "fr3-box", "--stand-in", "--duration", "1", "--out", str(out), *_sets(PUSHED[1:]),
            *_sets(overrides)]
    assert main(argv) == status
    run = json.loads((out / "summary.json").read_text())["runs"]["proposed"]
    assert run["status"] == "completed" and run["verdict"] == verdict
    assert f"proposed: {verdict} (max h = " in capsys.readouterr().out


def _start_drive(tmp_path, *extra):
    """``safeadmit drive fr3-box --stand-in`` in a session of its own, as a terminal starts it; its
    temporary folders (the stand-in's) in ``tmp_path / "tmp"``."""
    temporary = tmp_path / "tmp"
    temporary.mkdir()
    command = ["drive", "fr3-box", "--stand-in", "--out", str(tmp_path / "out"), *extra]
    return subprocess.Popen(
        [sys.executable, "-m", "safeadmit_drake.cli", *command],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, start_new_session=True,
        env={**os.environ, "TMPDIR": str(temporary)},
    )


def _line_starting(process, start, timeout=120):
    """Read the process's output (unbuffered, so that ``select`` sees all of it) up to its line that
    starts with ``start``; the text read."""
    text, deadline = "", time.monotonic() + timeout
    while not re.search(rf"^{re.escape(start)}", text, re.MULTILINE):
        assert select.select([process.stdout], [], [], max(0.0, deadline - time.monotonic()))[0], text
        chunk = os.read(process.stdout.fileno(), 4096).decode()
        assert chunk, process.stderr.read()
        text += chunk
    return text


def _signal(process, signum):
    """Ctrl-C as a terminal sends it, to the process group; another signal to the process."""
    (os.killpg if signum == signal.SIGINT else os.kill)(process.pid, signum)


def _nothing_left(tmp_path, stand_in=None):
    assert still_running([stand_in] if stand_in else [], timeout=5.0) == []
    assert naming(str(tmp_path)) == []
    assert list((tmp_path / "tmp").iterdir()) == []  # the stand-in's folder removed


@pytest.mark.parametrize("signum", [signal.SIGINT, signal.SIGTERM, signal.SIGHUP], ids=lambda s: s.name)
def test_a_signal_during_the_motion_ends_it_keeps_its_log_and_stops_the_stand_in(signum, tmp_path):
    process = _start_drive(tmp_path, "--duration", "5")
    stand_in = int(re.search(r"\(process (\d+)\)", _line_starting(process, "driving ")).group(1))
    time.sleep(0.5)
    _signal(process, signum)
    assert process.wait(timeout=60) == 128 + signum
    out, name = tmp_path / "out", signal.Signals(signum).name
    err = process.stderr.read()
    assert re.fullmatch(
        rf"safeadmit: interrupted by {name}: the motion was ended at t = [0-9.]+ s of robot time; its log "
        rf"is in {re.escape(str(out))}/summary.json \(verdict inconclusive\)\n", err
    ), err
    run = json.loads((out / "summary.json").read_text())["runs"]["proposed"]
    assert run["status"] == "failed"
    assert run["failure"].startswith(f"interrupted ({name}); the motion was ended")
    assert 0 < run["failure_time"] < 5
    with np.load(out / "proposed.npz") as log:
        assert log["time"][-1] == pytest.approx(run["failure_time"])
    _nothing_left(tmp_path, stand_in)


def test_ctrl_c_while_the_stand_in_starts_stops_it_and_writes_no_run(tmp_path):
    process = _start_drive(tmp_path, "--duration", "5")
    deadline = time.monotonic() + 120
    while not (starting := naming("safeadmit_drake.drivers.stand_in " + str(tmp_path))):
        assert process.poll() is None and time.monotonic() < deadline, process.stderr.read()
        time.sleep(0.01)
    _signal(process, signal.SIGINT)
    assert process.wait(timeout=60) == 130
    out = tmp_path / "out"
    err = process.stderr.read()
    assert err == "safeadmit: interrupted by SIGINT before the motion started; nothing moved\n"
    assert "stand-in:" not in process.stdout.read()
    assert not (out / "summary.json").exists() and not (out / "proposed.npz").exists()
    _nothing_left(tmp_path, starting[0])
    # The folder is the tool's own: the next drive into it is not refused.
    assert main(["drive", "fr3-box", "--stand-in", "--duration", "0.01", "--out", str(out)]) == 0


def test_a_slider_moved_in_the_browser_pushes_the_stand_ins_arm(tmp_path):
    pytest.importorskip("msgpack")
    from pydrake.geometry import Meshcat, MeshcatParams

    from safeadmit_drake.drivers.meshcat_push import MeshcatPush
    from tests.meshcat_browser import MeshcatBrowser, wait_until

    meshcat = Meshcat(MeshcatParams(host="localhost"))
    push = MeshcatPush(meshcat, ["x", "y", "z"])
    browser = MeshcatBrowser(meshcat.web_url())
    try:
        browser.set_slider("push x (N)", 3.0)
        assert wait_until(lambda: meshcat.GetSliderValue("push x (N)") == 3.0)
    finally:
        browser.close()
    unpushed = ["driver=!FrankaArm {}", "force.amplitude=[0, 0, 0]", "disturbance.enabled=false"]
    scenario = load_scenario("fr3-box", overrides=unpushed, duration=0.5)
    drawn = []
    result, _ = _drive(tmp_path, scenario, push=lambda stand, driver: push(),
                       view=lambda t, q: drawn.append(t))
    assert result.failure is None
    assert len(drawn) == result.step_time.size  # the view is offered every packet
    np.testing.assert_array_equal(result.step_signals["interaction_force"][-1], [3.0, 0.0, 0.0])
    E = result.step_signals["task_state"]
    # 3 N on the admittance (M_a 1 kg, D_a 15 N s/m, K_a 10 N/m) carries the reference 78 mm in 0.5 s;
    # the standing phantom force of the two gravity models alone (0.10 N along x) less than 3 mm.
    assert E[-1, 0] > 0.03


def test_no_motion_starts_with_the_robot_away_from_the_scenarios_initial_pose(tmp_path, capsys):
    # The stand-in starts at q0 and holds it within about 1e-4 rad, beyond a tolerance of 1e-9 rad.
    argv = ["drive", "fr3-box", "--stand-in", "--set", "driver.start_tolerance=1e-9",
            "--duration", "0.1", "--out", str(tmp_path / "out")]
    assert main(argv) == 2
    assert capsys.readouterr().err.startswith("safeadmit: error: driver.start_tolerance: the robot stands ")


def test_drake_and_the_stand_in_give_the_same_verdict_and_the_hand_within_the_gravity_models_offset(tmp_path):
    push = [[0.75, 0.25, 0.9, 1.6, 1.2, 0.0]]  # toward the x and y walls, 0.05 s to 1.45 s (test_fr3_box)
    overrides = ["force.profile=bumps", f"force.bumps={push}"]
    drake_scenario = load_scenario("fr3-box", overrides=overrides, duration=1.5)
    run = simulate(drake_scenario)
    drake = summarize(run, drake_scenario)
    scenario = load_scenario("fr3-box", overrides=["driver=!FrankaArm {}", *overrides], duration=1.5)
    result, _ = _drive(tmp_path, scenario)
    stand_in = summarize(result, scenario)
    assert drake["verdict"] == stand_in["verdict"] == "safe"
    # Tolerance: the stand-in's arm is left with g_pin − g_mujoco by its gravity compensation, a
    # standing phantom force the admittance follows to |f̂| / K_a (10, 24, 30 mm) at most; twice
    # that for the rotor inertia the controller's model lacks (docs/architecture.md, "Drivers").
    # Measured: (9.6, 17.2, 21.0) mm; max h −0.0366 m in Drake, −0.0200 m on the stand-in.
    phantom = gravity_phantom_force(FrankaDriver(scenario).built)
    tolerance = 2 * np.abs(phantom) / np.asarray(scenario.admittance.stiffness)
    xi = np.column_stack([
        np.interp(run.step_time, result.step_time, result.step_signals["task_state"][:, i]) for i in range(3)
    ])
    difference = np.max(np.abs(xi - run.step_signals["task_state"][:, :3]), axis=0)
    assert np.all(difference <= tolerance), (difference, tolerance)
    assert abs(drake["max_constraint_value"] - stand_in["max_constraint_value"]) <= np.max(tolerance)
