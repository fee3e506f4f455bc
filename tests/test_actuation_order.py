"""Each joint's torque on its own actuator, in whatever order a URDF declares joints and transmissions."""

import json
from xml.etree import ElementTree

import numpy as np
import pytest

from safeadmit_drake.arms import UrdfArm, UrdfArmModel
from safeadmit_drake.arms.plant_parts import actuation_from_joint_torques, joint_actuators
from safeadmit_drake.cli import main
from safeadmit_drake.models import MODELS_FOLDER
from tests.arm_scenario import arm_scenario

SPATIAL = (MODELS_FOLDER / "spatial_3dof_arm.urdf").read_text()
FIGURES = (
    "max_constraint_value", "mode_switches", "ise", "max_control", "max_tracking_deviation",
    "torque_limit_fraction", "joint_limit_margin", "orientation_drift",
)


def _declared(text, order, transmissions=None):
    """The URDF ``text`` with its joints and transmissions in ``order`` (1: as written, -1: reversed),
    keeping the transmissions of the joints in ``transmissions`` alone (None: all)."""
    root = ElementTree.fromstring(text)
    for tag in ("joint", "transmission"):
        elements = root.findall(tag)
        for element in elements:
            root.remove(element)
        for element in elements[::order]:
            joint = element.find("joint")
            if tag == "transmission" and transmissions is not None and joint.get("name") not in transmissions:
                continue
            root.append(element)
    return ElementTree.tostring(root, encoding="unicode")


def _arm(tmp_path, name, text):
    path = tmp_path / f"{name}.urdf"
    path.write_text(text)
    return UrdfArm(
        model=str(path), base_frame="base", end_effector_frame="tool", task_origin=[0.35, 0.0, 0.25],
        task_axes=["x", "y", "z"], gravity=[0.0, 0.0, -9.81], initial_guess=[0.0, 0.6, -1.2],
    )


@pytest.mark.parametrize(
    "order, transmissions", [(1, None), (-1, None), (-1, ("shoulder",)), (-1, ())]
)
def test_each_joints_torque_goes_to_its_own_actuator_with_its_own_limit(tmp_path, order, transmissions):
    arm = UrdfArmModel(_arm(tmp_path, "arm", _declared(SPATIAL, order, transmissions)), 3)
    plant = arm.make_plant()
    actuators = joint_actuators(plant)
    names = [actuator.joint().name() for actuator in actuators]
    assert names == ["yaw", "shoulder", "elbow"]
    np.testing.assert_array_equal(arm.effort_limits, [40.0, 40.0, 20.0])  # yaw, shoulder, elbow
    tau = np.array([1.0, 2.0, 3.0])
    P = actuation_from_joint_torques(plant)
    u = tau if P is None else P @ tau
    assert (P is None) == (order == 1 and transmissions is None)
    np.testing.assert_array_equal(plant.MakeActuationMatrix() @ u, tau)  # a permutation: exact


def test_an_arm_declared_tip_first_runs_as_the_same_arm_declared_base_first(tmp_path):
    runs = {}
    for name, order in (("in_order", 1), ("reversed", -1)):
        config = tmp_path / f"{name}.yaml"
        config.write_text(arm_scenario(_arm(tmp_path, name, _declared(SPATIAL, order)).model))
        assert main(["run", str(config), "--duration", "14", "--out", str(tmp_path / name)]) == 0
        runs[name] = json.loads((tmp_path / name / "summary.json").read_text())["runs"]["proposed"]
    assert runs["in_order"]["mode_switches"] >= 1  # the push reaches a wall by 14 s
    # One plant, its bodies indexed in another order: the same tree, the same arithmetic, so the
    # same run to the last bit; a torque on the wrong joint moves every figure by far more.
    for figure in FIGURES:
        assert runs["reversed"][figure] == runs["in_order"][figure], figure
