"""A user's own arm from a YAML file alone, its errors, and a singular pose reached at run time."""

import json
import shutil

import numpy as np
import pytest

from safeadmit_drake.cli import main
from safeadmit_drake.models import MODELS_FOLDER
from tests.arm_scenario import arm_scenario


@pytest.fixture
def user_urdf(tmp_path):
    """The package's small spatial arm, copied to a folder of the user's."""
    path = tmp_path / "robots" / "my_arm.urdf"
    path.parent.mkdir()
    shutil.copy(MODELS_FOLDER / "spatial_3dof_arm.urdf", path)
    return path


def test_a_users_urdf_runs_from_a_yaml_file_alone(user_urdf, tmp_path):
    config = tmp_path / "my_arm.yaml"
    config.write_text(arm_scenario(user_urdf))
    out = tmp_path / "run"
    assert main(["run", str(config), "--duration", "14", "--out", str(out)]) == 0
    run = json.loads((out / "summary.json").read_text())["runs"]["proposed"]
    assert run["status"] == "completed" and run["mode_switches"] > 0
    assert run["max_constraint_value"] < 0 and run["max_reference_constraint_value"] < 0
    assert 0 <= run["orientation_drift"] < 0.5 and run["joint_limit_margin"] > 0
    assert 0 < run["torque_limit_fraction"] < 1 and run["torque_limit_margin"] > 0
    assert len(run["max_position"]) == 3


def test_a_run_beyond_an_effort_limit_is_infeasible_naming_the_joint(user_urdf, tmp_path, capsys):
    # Holding the arm against gravity takes 2.48 N m of the shoulder from the first step: give it 2.
    # The plant clamps the shoulder's torque at 2 N m, so the arm sags out of its box.
    shoulder = '<limit lower="-2.0" upper="2.0" effort='
    user_urdf.write_text(user_urdf.read_text().replace(f'{shoulder}"40"', f'{shoulder}"2"'))
    config = tmp_path / "weak.yaml"
    config.write_text(arm_scenario(user_urdf))
    out = tmp_path / "run"
    assert main(["run", str(config), "--duration", "0.5", "--out", str(out)]) == 1
    printed = capsys.readouterr()
    run = json.loads((out / "summary.json").read_text())["runs"]["proposed"]
    assert run["status"] == "completed" and run["max_constraint_value"] > 0.1
    assert run["verdict"] == "infeasible" and run["verdict_basis"] == "limits"  # whatever max h
    (breach,) = run["limit_breaches"]
    assert breach["kind"] == "effort" and breach["joint"] == "shoulder" and breach["time"] == 0.0
    assert abs(breach["value"]) > 2.0 == abs(breach["limit"]) and run["torque_limit_fraction"] > 1
    assert "proposed: infeasible (joint shoulder needs 2.48" in printed.out
    assert "N m at t = 0 s, beyond its effort limit 2 N m" in printed.out
    assert printed.err == "safeadmit: not every run is safe: proposed (infeasible)\n"


@pytest.mark.parametrize(
    "arm, field",
    [
        ({"model": "/nonexistent/my_arm.urdf"}, "arm.model"),
        ({"end_effector_frame": "gripper"}, "arm.end_effector_frame"),
        ({"task_axes": "[x, y, w]"}, "arm.task_axes"),
        ({"task_origin": "[2.0, 0.0, 0.25]"}, "desired_position"),  # ξ_d 2 m away: out of reach
        ({"model": "package://mine/my_arm.urdf", "package_map": "{mine: /nonexistent/folder}"},
         "arm.package_map.mine"),
    ],
)
def test_bad_arm_input_exits_2_naming_the_field(user_urdf, tmp_path, capsys, arm, field):
    config = tmp_path / "bad.yaml"
    config.write_text(arm_scenario(user_urdf, **arm))
    assert main(["run", str(config), "--out", str(tmp_path / "never")]) == 2
    err = capsys.readouterr().err
    assert err.startswith(f"safeadmit: error: {field}: ") and err.count("\n") == 1
    assert "Traceback" not in err


def test_a_singular_configuration_at_run_time_ends_the_run_with_its_time(tmp_path, capsys):
    # Without the safety layer a push of 10 N at 10 N/m stretches the 0.6 m arm straight.
    push = ["--set", "proposed.switching_law=off", "--set", "bound.offset=[0.7, 0.7]"]
    push += ["--set", "force.amplitude=[5, 0]"]
    out = tmp_path / "run"
    assert main(["run", "paper-tracking", "--duration", "14", *push, "--out", str(out)]) == 1
    err = capsys.readouterr().err
    assert "proposed run failed: LinAlgError: singular configuration" in err and "(at t = 11." in err
    assert "Traceback" not in err
    run = json.loads((out / "summary.json").read_text())["runs"]["proposed"]
    assert run["status"] == "failed" and 11 < run["failure_time"] < 12 and run["ise"] is None


def test_a_redundant_arm_stretched_straight_is_stopped_before_its_torque_passes_a_limit(user_urdf, tmp_path):
    # Three joints for the task's x and z: a push of 5 N at 10 N/m carries the reference past the
    # 0.6 m arm's reach. Stopped where σ_min(J) < 0.05 σ_max(J), within 0.5 of its effort limits;
    # with the absolute 1e-3 m/rad alone it ran on 13 ms more and commanded 33 times them.
    config = tmp_path / "stretch.yaml"
    config.write_text(
        f"""arm: !UrdfArm
  model: {user_urdf}
  base_frame: base
  end_effector_frame: tool
  task_origin: [0.35, 0.0, 0.25]
  task_axes: [x, z]
  gravity: [0.0, 0.0, -9.81]
  initial_guess: [0.0, 0.6, -1.2]
desired_position: [0.0, 0.0]
bound: {{offset: [0.5, 0.5], amplitude: [0.0, 0.0], frequency: [0.0, 0.0], phase: [0.0, 0.0]}}
force: {{profile: paper-smooth, amplitude: [5.0, 0.0]}}
proposed: {{switching_law: "off", force_bound: [6.0, 6.0]}}
log_period: 0.0005
"""
    )
    out = tmp_path / "run"
    assert main(["run", str(config), "--duration", "14", "--out", str(out)]) == 1
    run = json.loads((out / "summary.json").read_text())["runs"]["proposed"]
    assert run["status"] == "failed" and 10.5 < run["failure_time"] < 11.5
    assert run["failure"].startswith("LinAlgError: singular configuration: smallest singular value of J")
    assert " is 0.03" in run["failure"] and ", below 0.05 of its largest (0.6" in run["failure"]
    torque = np.load(out / "proposed.npz")["actuation"]
    assert np.all(np.abs(torque) <= 0.5 * np.array([40.0, 40.0, 20.0]))  # the URDF's effort limits


@pytest.mark.parametrize(
    "old, new, words",
    [
        ('<mass value="1.0"/>', '<mass value="-1"/>', ["link 'upper_arm': mass -1 kg"]),
        ('<mass value="1.0"/>', '<mass value="1e12"/>', ["link 'upper_arm': mass 1e+12 kg"]),
        ('<link name="tool"/>', '<link name="tool"/><joint name="loop" type="revolute"><parent link="base"/>'
         '<child link="forearm"/><axis xyz="0 0 1"/></joint>',
         ["closes a kinematic loop", "'loop'", "'yaw'", "'shoulder'", "'elbow'"]),
    ],
)
def test_a_users_urdf_that_fails_a_physical_check_exits_2_naming_the_link_or_joint(
    user_urdf, tmp_path, capsys, old, new, words
):
    user_urdf.write_text(user_urdf.read_text().replace(old, new, 1))
    config = tmp_path / "bad.yaml"
    config.write_text(arm_scenario(user_urdf))
    assert main(["run", str(config), "--out", str(tmp_path / "never")]) == 2
    err = capsys.readouterr().err
    assert err.startswith("safeadmit: error: arm.model: ") and err.count("\n") == 1
    assert all(word in err for word in words)
    assert not (tmp_path / "never").exists()


@pytest.mark.parametrize("command", ["run", "sweep"])
def test_an_arm_without_a_moving_joint_exits_2_before_drake_computes_with_it(tmp_path, capsys, command):
    # Both joints of the two-link arm welded: a run died of SIGFPE, a sweep of BrokenProcessPool.
    args = [command, "paper-tracking", "--set", "arm.fixed_joints=[joint1, joint2]"]
    args += ["--set", "arm.initial_guess=[]"]
    if command == "sweep":
        args += ["--grid", "proposed.force_bound=[1, 1];[2, 2]", "--workers", "2"]
    assert main([*args, "--out", str(tmp_path / "never")]) == 2
    err = capsys.readouterr().err
    assert err.startswith("safeadmit: error: arm.fixed_joints: ") and err.count("\n") == 1
    assert not (tmp_path / "never").exists()


def test_the_single_link_testbed_has_no_model_to_replace(tmp_path, capsys):
    config = tmp_path / "link.yaml"
    config.write_text("arm: !SingleLinkArm {model: /tmp/other.urdf}\ndesired_position: [0.0]\n")
    assert main(["run", str(config), "--out", str(tmp_path / "never")]) == 2
    replaced = ["run", "hardware-single-link", "--set", "arm.model=x.urdf"]
    assert main([*replaced, "--out", str(tmp_path / "never")]) == 2
    err = capsys.readouterr().err
    assert "model" in err and "Traceback" not in err and err.count("\n") == 2
