"""The compiled rigid-body terms of an arm equal its plant's own, and the task model uses them."""

import numpy as np
import pytest
from pydrake.math import RigidTransform, RollPitchYaw
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import (
    FixedOffsetFrame,
    JacobianWrtVariable,
    PrismaticJoint,
    RevoluteJoint,
    RotationalInertia,
    SpatialInertia,
    UnitInertia,
)

from safeadmit_drake.arms import ModelError
from safeadmit_drake.arms.factory import make_arm
from safeadmit_drake.arms.plant_parts import apply_model_error
from safeadmit_drake.arms.rigid_body_terms import RigidBodyTerms
from safeadmit_drake.arms.urdf_arm import TASK_FRAME
from safeadmit_drake.scenario.load import load_scenario

TOLERANCE = 1e-12
"""Relative to each term's largest entry: the plant's algorithms and these are each a few dozen
double-precision operations deep (measured agreement 1.4e-15)."""

ARMS = ["paper-tracking", "arm-box", "panda-box", "fr3-box"]


def _plant_terms(plant, context, frame, q, v):
    """The plant's own functions, in the order of :func:`tree_terms`'s results."""
    plant.SetPositions(context, q)
    plant.SetVelocities(context, v)
    world, kV, origin = plant.world_frame(), JacobianWrtVariable.kV, np.zeros(3)
    return (
        plant.CalcRelativeTransform(context, world, frame).GetAsMatrix4(),
        plant.CalcJacobianSpatialVelocity(context, kV, frame, origin, world, world),
        plant.CalcBiasSpatialAcceleration(context, kV, frame, origin, world, world).get_coeffs(),
        plant.CalcMassMatrix(context),
        plant.CalcBiasTerm(context),
        plant.CalcGravityGeneralizedForces(context),
    )


def _assert_same_terms(terms, plant, context, frame, seed=0):
    rng = np.random.default_rng(seed)
    n = plant.num_velocities()
    for _ in range(10):
        q, v = rng.uniform(-2.0, 2.0, n), rng.uniform(-3.0, 3.0, n)
        ours = terms(q, v)
        theirs = _plant_terms(plant, context, frame, q, v)
        for name, a, b in zip(("X_WE", "J", "bias", "M", "Cv", "tau_g"), ours, theirs, strict=True):
            scale = max(1.0, float(np.max(np.abs(b))))
            np.testing.assert_allclose(a, b, rtol=0.0, atol=TOLERANCE * scale, err_msg=name)


def _arm(name, model_error=False):
    scenario = load_scenario(name)
    arm = make_arm(scenario)
    if model_error:
        links = len(arm.link_names)
        scenario.arm.model_error = ModelError(
            mass_scale=[1.1] * links, inertia_scale=[1.2] * links, length_scale=[0.97] * links
        )
        arm = make_arm(scenario)
    return arm


@pytest.mark.parametrize("model_error", [False, True], ids=["exact", "model-error"])
@pytest.mark.parametrize("name", ARMS)
def test_the_terms_of_each_named_arm_are_its_plants(name, model_error):
    model = _arm(name, model_error).task_model(np.zeros(len(_arm(name).joint_names)))
    terms = RigidBodyTerms.of_plant(model.plant, model.context, model.frame)
    assert terms is not None
    _assert_same_terms(terms, model.plant, model.context, model.frame)


def test_a_model_error_changes_the_terms_as_it_changes_the_plants():
    exact, scaled = (_arm("panda-box", error).task_model(np.zeros(7)) for error in (False, True))
    x = np.r_[np.linspace(-1.0, 1.0, 7), np.linspace(0.5, -0.5, 7)]
    assert not np.allclose(exact.evaluate(x).mass_matrix, scaled.evaluate(x).mass_matrix, rtol=1e-3)


def _body(plant, name, mass, com, moments):
    inertia = RotationalInertia(*moments, 0.001, -0.002, 0.0005)
    return plant.AddRigidBody(name, SpatialInertia.MakeFromCentralInertia(mass, com, inertia))


def _offset(plant, name, frame, rpy, xyz):
    return plant.AddFrame(FixedOffsetFrame(name, frame, RigidTransform(RollPitchYaw(*rpy), xyz)))


def _prismatic_arm(gravity_on=True):
    """A revolute joint, a prismatic one at a tilted offset, a tool welded on, rotors with gears."""
    plant = MultibodyPlant(0.0)
    base = _body(plant, "base", 2.0, [0.1, 0.02, -0.03], (0.05, 0.04, 0.03))
    slider = _body(plant, "slider", 0.7, [0.0, 0.05, 0.1], (0.02, 0.03, 0.025))
    tool = _body(plant, "tool", 0.3, [0.01, 0.0, 0.02], (0.01, 0.012, 0.011))
    on_world = _offset(plant, "on_world", plant.world_frame(), (0.3, -0.2, 0.5), [0.2, -0.1, 0.4])
    turn = plant.AddJoint(RevoluteJoint("turn", on_world, base.body_frame(), [0.0, 0.6, 0.8]))
    on_base = _offset(plant, "on_base", base.body_frame(), (0.1, 0.4, -0.3), [0.3, 0.0, 0.05])
    on_slider = _offset(plant, "on_slider", slider.body_frame(), (0.0, 0.0, 0.0), [0.0, 0.1, 0.0])
    slide = plant.AddJoint(PrismaticJoint("slide", on_base, on_slider, [1.0, 0.0, 0.0]))
    welded = RigidTransform(RollPitchYaw(0.2, 0.0, 0.1), [0.0, 0.0, 0.2])
    plant.WeldFrames(slider.body_frame(), tool.body_frame(), welded)
    _offset(plant, TASK_FRAME, tool.body_frame(), (0.0, 0.0, 0.0), [0.05, 0.0, 0.1])
    for joint, rotor, gear in ((turn, 0.01, 30.0), (slide, 0.002, 12.0)):
        actuator = plant.AddJointActuator(f"{joint.name()}_motor", joint)
        actuator.set_default_rotor_inertia(rotor)
        actuator.set_default_gear_ratio(gear)
    plant.gravity_field().set_enabled(plant.GetModelInstanceByName("DefaultModelInstance"), gravity_on)
    plant.Finalize()
    return plant


@pytest.mark.parametrize("gravity_on", [True, False])
def test_prismatic_joints_welds_offsets_rotors_and_gravity_are_the_plants(gravity_on):
    plant = _prismatic_arm(gravity_on)
    context = plant.CreateDefaultContext()
    frame = plant.GetFrameByName(TASK_FRAME)
    terms = RigidBodyTerms.of_plant(plant, context, frame)
    _assert_same_terms(terms, plant, context, frame, seed=3)
    assert np.any(terms(np.zeros(2), np.zeros(2))[-1]) == gravity_on


def test_a_floating_body_has_no_compiled_terms():
    plant = MultibodyPlant(0.0)
    body = plant.AddRigidBody("free", SpatialInertia(1.0, [0.0, 0.0, 0.0], UnitInertia(0.1, 0.1, 0.1)))
    plant.Finalize()  # a floating (quaternion) joint
    assert RigidBodyTerms.of_plant(plant, plant.CreateDefaultContext(), body.body_frame()) is None


@pytest.mark.parametrize("name", ["paper-tracking", "panda-box"])
def test_the_task_model_gives_the_same_state_with_the_compiled_terms_as_with_the_plants(name):
    arm = _arm(name, model_error=True)
    q0 = np.linspace(-0.4, 0.6, len(arm.joint_names))
    compiled, plain = arm.task_model(q0), arm.task_model(q0)
    plain._terms = None  # the plant's functions
    plain._last = (None, None)
    rng = np.random.default_rng(5)
    for x in (np.r_[q0, np.zeros_like(q0)], *(rng.uniform(-1.0, 1.0, 2 * q0.size) for _ in range(5))):
        ours, theirs = compiled.evaluate(x), plain.evaluate(x)
        for field in ("position", "velocity", "jacobian", "bias_acceleration", "mass_matrix", "bias_force",
                      "gravity_force", "posture_acceleration", "orientation_jacobian", "orientation_rhs"):
            a, b = getattr(ours, field), getattr(theirs, field)
            assert (a is None) == (b is None), field
            if a is not None:
                np.testing.assert_allclose(a, b, rtol=0.0, atol=TOLERANCE * max(1.0, np.max(np.abs(b))),
                                           err_msg=field)


def test_a_redundant_models_error_is_in_its_first_state():
    # The model's first evaluation, at its nominal posture at rest (where a run starts), has the
    # error: the plant's gravity with the error applied, not the arm's.
    q0 = np.linspace(-0.4, 0.6, 7)
    arm = _arm("panda-box", model_error=True)
    model = arm.task_model(q0)
    plant = arm.make_plant()
    context = plant.CreateDefaultContext()
    exact = _plant_terms(plant, context, plant.GetFrameByName(TASK_FRAME), q0, np.zeros(7))[-1]
    apply_model_error(plant, context, arm.config.model_error)
    wanted = _plant_terms(plant, context, plant.GetFrameByName(TASK_FRAME), q0, np.zeros(7))[-1]
    got = model.evaluate(np.r_[q0, np.zeros(7)]).gravity_force
    np.testing.assert_allclose(got, wanted, rtol=0.0, atol=TOLERANCE * np.max(np.abs(wanted)))
    assert not np.allclose(got, exact, rtol=1e-3)
