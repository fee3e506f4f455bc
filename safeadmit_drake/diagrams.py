"""Diagram builders: an arm, its environment and a controller.

``build_diagram(scenario, controller)`` makes the scenario's arm
(:func:`safeadmit_drake.arms.make_arm`) and builds its loop. A continuous
arm (any URDF arm) is wired here::

    InteractionForce ─f_ext─┬──────────────▶ controller ──τ──▶ MultibodyPlant
    Disturbance ──d──▶ Adder ─▶ EndEffectorForce ───────────────▲   │
                                                                    q, v

with the controller sampled when ``control.sampled`` is true (its
measured joints, observer and timer in :mod:`safeadmit_drake.sampled_arm_diagram`),
and the single-link testbed, whose controller is sampled, in
:mod:`safeadmit_drake.single_link_diagram`. Both log the signals the
controller exposes at every simulator step. Controllers are registered by
name in :data:`safeadmit_drake.controllers.CONTROLLER_NAMES`; each adds its
systems, connects them to the shared ports and returns the ports it wants logged.
"""

from pydrake.multibody.plant import AddMultibodyPlantSceneGraph, MultibodyPlant
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import Adder, LogVectorOutput

from safeadmit_drake.arms import make_arm
from safeadmit_drake.arms.urdf_arm import TASK_FRAME
from safeadmit_drake.controllers import controller_module
from safeadmit_drake.drivers import DrakePlant
from safeadmit_drake.environment import (
    DiagramHandles,
    Environment,
    add_disturbance,
    add_interaction_force,
)
from safeadmit_drake.errors import ScenarioError
from safeadmit_drake.sampled_arm_diagram import (
    add_sampled_arm_environment,
    connect_safety_layer,
    sampled_arm_figures,
    validate_control,
)
from safeadmit_drake.scenario_domains import check_scenario
from safeadmit_drake.single_link_diagram import build_single_link_diagram
from safeadmit_drake.systems.end_effector_force import EndEffectorForce
from safeadmit_drake.systems.meshcat_push_force import MeshcatPushForce
from safeadmit_drake.validation import validate_common
from safeadmit_drake.visualization import add_meshcat_visualization, exclude_self_collisions


def validate_scenario(scenario):
    """Check ``scenario`` for every one of its controllers, building no system.

    The field domains, the arm (its model, frames and initial pose), the
    checks every design shares, then each controller's design.

    Raises
    ------
    ScenarioError
        Naming the field at fault.
    """
    arm = _checked_arm(scenario)
    for name in scenario.controllers:
        controller_adder(name, arm, scenario)
        controller_module(name).design(scenario)


def _checked_arm(scenario):
    """The scenario's arm, after the field domains and before the checks every design shares."""
    check_scenario(scenario)  # field domains first, so the arm is made from finite values
    if not isinstance(scenario.driver, DrakePlant):
        raise ScenarioError(
            "driver", f"this scenario drives a robot (!{type(scenario.driver).__name__}): run it with "
            "`safeadmit drive`, or set driver: !DrakePlant {} to simulate it"
        )
    arm = make_arm(scenario)
    validate_common(scenario)
    validate_control(scenario, arm)
    return arm


def controller_adder(name, arm, scenario):
    """The ``add_sampled``, ``add_sampled_arm`` or ``add_continuous`` of controller ``name`` for ``arm``."""
    module = controller_module(name)
    if not arm.sampled:
        if not scenario.control.sampled:
            return module.add_continuous
        if not hasattr(module, "add_sampled_arm"):
            raise ScenarioError(
                "controllers", f"{name!r} has no sampled version for this arm (control.sampled: true)"
            )
        return module.add_sampled_arm
    if not hasattr(module, "add_sampled"):
        raise ScenarioError("controllers", f"{name!r} has no sampled version for the single link")
    return module.add_sampled


def build_diagram(scenario, controller="proposed", meshcat=None, push=None):
    """Build the closed loop of ``scenario`` with the named controller.

    With a ``meshcat``, the plant gets a SceneGraph and the diagram a
    :class:`~safeadmit_drake.visualization.MeshcatView` of the arm and its
    safe box (``handles.view``). With a ``push`` (a :class:`~safeadmit_drake.meshcat_push.MeshcatPush`,
    a URDF arm only) the human's force is a
    :class:`~safeadmit_drake.systems.meshcat_push_force.MeshcatPushForce` in place of the scenario's.

    Returns
    -------
    diagram : Diagram
    handles : DiagramHandles

    Raises
    ------
    ScenarioError
        Naming the field at fault, before any system is built.
    """
    controller_module(controller)  # an unknown name is the first error
    arm = _checked_arm(scenario)
    add_controller = controller_adder(controller, arm, scenario)
    if arm.sampled:
        if push is not None:
            raise ScenarioError("--push", "pushes the hand of a URDF arm; the single link has its own force")
        return build_single_link_diagram(scenario, controller, arm, add_controller)
    return _build_continuous_diagram(scenario, controller, arm, add_controller, meshcat, push)


def _build_continuous_diagram(scenario, controller, arm, add_controller, meshcat, push=None):
    builder = DiagramBuilder()
    if meshcat is None:
        plant = builder.AddNamedSystem("plant", MultibodyPlant(0.0))
    else:
        plant, scene_graph = AddMultibodyPlantSceneGraph(builder, 0.0)
    arm.add_to(plant)
    plant.Finalize()
    if meshcat is not None:
        exclude_self_collisions(plant, scene_graph)  # an arm does not collide with itself here
    q0 = arm.initial_positions(scenario.desired_position)
    plant.SetDefaultPositions(q0)

    m = len(scenario.desired_position)
    if push is None:
        force = add_interaction_force(builder, scenario.force)
    else:
        force = builder.AddNamedSystem("interaction_force", MeshcatPushForce(push, m))
    disturbance = add_disturbance(builder, scenario.disturbance, m)
    total = builder.AddNamedSystem("total_end_effector_force", Adder(2, m))
    applied = builder.AddNamedSystem("end_effector_force", EndEffectorForce(plant, TASK_FRAME, arm.axes))
    builder.Connect(force.get_output_port(), total.get_input_port(0))
    builder.Connect(disturbance.get_output_port(), total.get_input_port(1))
    builder.Connect(total.get_output_port(), applied.GetInputPort("force"))
    builder.Connect(applied.GetOutputPort("spatial_force"), plant.get_applied_spatial_force_input_port())

    sampled = scenario.control.sampled
    observer = limiter = None
    if sampled:
        env, observer, limiter = add_sampled_arm_environment(builder, scenario, arm, plant, force, q0)
    else:
        env = Environment(
            arm=arm,
            plant_state=plant.get_state_output_port(),
            actuation=plant.get_actuation_input_port(),
            interaction_force=force.get_output_port(),
            initial_positions=q0,
        )
    parts = add_controller(builder, scenario, env)
    observed = connect_safety_layer(builder, scenario, env, observer, limiter, parts) if sampled else {}
    view = None
    if meshcat is not None:
        view = add_meshcat_visualization(builder, scene_graph, scenario, meshcat, parts)
    logged = {
        "interaction_force": force.get_output_port(),
        "disturbance": disturbance.get_output_port(),
        "plant_state": plant.get_state_output_port(),
        **parts.logged,
        **observed,
    }
    loggers = {name: LogVectorOutput(port, builder) for name, port in logged.items()}  # every step
    for name, logger in loggers.items():
        logger.set_name(f"log_{name}")
    diagram = builder.Build()
    diagram.set_name(f"{scenario.name}:{controller}")
    handles = DiagramHandles(plant, parts, loggers, q0, arm, view, observer=observer)
    if sampled:
        handles.update_timer, handles.testbed_figures = sampled_arm_figures(
            parts, scenario.control.period, observer is not None
        )
    return diagram, handles
