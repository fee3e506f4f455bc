"""Diagram builders: an arm, its environment and a controller.

``build_diagram(scenario, controller)`` makes the scenario's arm
(:func:`safeadmit_drake.arms.make_arm`) and builds its loop. A continuous
arm (any URDF arm) is wired here::

    InteractionForce ─f_ext─┬──────────────▶ controller ──τ──▶ MultibodyPlant
    Disturbance ──d──▶ Adder ─▶ EndEffectorForce ───────────────▲   │
                                                                    q, v
and the single-link testbed, whose controller is sampled, in
:mod:`safeadmit_drake.single_link_diagram`. Both log the signals the
controller exposes at every simulator step. Controllers are registered by
name in :data:`CONTROLLER_BUILDERS`; each adds its systems, connects them
to the shared ports and returns the ports it wants logged.
"""

from pydrake.multibody.plant import AddMultibodyPlantSceneGraph, MultibodyPlant
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import Adder, LogVectorOutput

from safeadmit_drake.arms import make_arm
from safeadmit_drake.arms.urdf_arm import TASK_FRAME
from safeadmit_drake.baseline_diagrams import (
    add_ablf_controller,
    add_invariance_controller,
    add_ppc_controller,
)
from safeadmit_drake.design import design_proposed, validate_common
from safeadmit_drake.environment import (
    ControllerParts,
    DiagramHandles,
    Environment,
    add_disturbance,
    add_interaction_force,
)
from safeadmit_drake.errors import ScenarioError
from safeadmit_drake.scenario_domains import check_scenario
from safeadmit_drake.single_link_diagram import SINGLE_LINK_CONTROLLER_BUILDERS, build_single_link_diagram
from safeadmit_drake.systems.adaptive_gain import AdaptiveGain
from safeadmit_drake.systems.end_effector_force import EndEffectorForce
from safeadmit_drake.systems.switched_reference_model import SwitchedReferenceModel
from safeadmit_drake.systems.task_space_admittance_controller import (
    TaskSpaceAdmittanceController,
)
from safeadmit_drake.visualization import add_meshcat_visualization


def add_proposed_controller(builder, scenario, env):
    """The paper's controller: SwitchedReferenceModel + AdaptiveGain + admittance law."""
    design = design_proposed(scenario)
    cfg = scenario.proposed
    adm = scenario.admittance
    reference = builder.AddNamedSystem(
        "switched_reference_model",
        SwitchedReferenceModel(
            compliant=(cfg.compliant.stiffness, cfg.compliant.damping),
            stiff=(cfg.stiff.stiffness, cfg.stiff.damping),
            virtual_mass=adm.mass,
            desired_position=scenario.desired_position,
            bound=design.bound,
            envelope=design.envelope,
            switching_law=cfg.switching_law,
            hysteresis=cfg.hysteresis,
        ),
    )
    gain = builder.AddNamedSystem(
        "adaptive_gain",
        AdaptiveGain(design.initial_estimates, cfg.adaptation_rate, design.B_a, design.P),
    )
    controller = builder.AddNamedSystem(
        "task_space_admittance_controller",
        TaskSpaceAdmittanceController(
            env.arm.task_model(env.initial_positions), adm.mass, adm.damping, adm.stiffness,
            scenario.desired_position,
        ),
    )
    builder.Connect(env.interaction_force, reference.GetInputPort("interaction_force"))
    builder.Connect(env.interaction_force, controller.GetInputPort("interaction_force"))
    builder.Connect(env.plant_state, controller.GetInputPort("plant_state"))
    builder.Connect(controller.GetOutputPort("task_state"), gain.GetInputPort("task_state"))
    builder.Connect(reference.GetOutputPort("reference_state"), gain.GetInputPort("reference_state"))
    builder.Connect(reference.GetOutputPort("mode"), gain.GetInputPort("mode"))
    builder.Connect(gain.GetOutputPort("gain"), controller.GetInputPort("gain"))
    builder.Connect(controller.GetOutputPort("actuation"), env.actuation)
    # Logged: what the metrics and figures use. The diagnostic ports `task_command` and
    # `invariance_value` are left out: each would cost a Python evaluation per log sample.
    return ControllerParts(
        systems={"reference": reference, "gain": gain, "controller": controller, "design": design},
        logged={
            "task_state": controller.GetOutputPort("task_state"),
            "actuation": controller.GetOutputPort("actuation"),
            "reference_state": reference.GetOutputPort("reference_state"),
            "mode": reference.GetOutputPort("mode"),
            "gain": gain.GetOutputPort("gain"),
        },
    )


CONTROLLER_BUILDERS = {
    "proposed": add_proposed_controller,
    "invariance": add_invariance_controller,
    "ablf": add_ablf_controller,
    "ppc": add_ppc_controller,
}
"""Controller name -> ``add(builder, scenario, env) -> ControllerParts``."""


def build_diagram(scenario, controller="proposed", meshcat=None):
    """Build the closed loop of ``scenario`` with the named controller.

    With a ``meshcat``, the plant gets a SceneGraph and the diagram a
    :class:`~safeadmit_drake.visualization.MeshcatView` of the arm and its
    safe box (``handles.view``).

    Returns
    -------
    diagram : Diagram
    handles : DiagramHandles

    Raises
    ------
    ScenarioError
        Naming the field at fault, before any system is built.
    """
    check_scenario(scenario)  # field domains first, so the arm is made from finite values
    arm = make_arm(scenario)
    validate_common(scenario)
    builders = SINGLE_LINK_CONTROLLER_BUILDERS if arm.sampled else CONTROLLER_BUILDERS
    if controller not in builders:
        raise ScenarioError(
            "controllers", f"unknown controller {controller!r}; known: {sorted(builders)}"
        )
    if arm.sampled:
        return build_single_link_diagram(scenario, controller, arm)
    return _build_continuous_diagram(scenario, controller, arm, meshcat)


def _build_continuous_diagram(scenario, controller, arm, meshcat):
    builder = DiagramBuilder()
    if meshcat is None:
        plant = builder.AddNamedSystem("plant", MultibodyPlant(0.0))
    else:
        plant, scene_graph = AddMultibodyPlantSceneGraph(builder, 0.0)
    arm.add_to(plant)
    plant.Finalize()
    q0 = arm.initial_positions(scenario.desired_position)
    plant.SetDefaultPositions(q0)

    m = len(scenario.desired_position)
    force = add_interaction_force(builder, scenario.force)
    disturbance = add_disturbance(builder, scenario.disturbance, m)
    total = builder.AddNamedSystem("total_end_effector_force", Adder(2, m))
    applied = builder.AddNamedSystem("end_effector_force", EndEffectorForce(plant, TASK_FRAME, arm.axes))
    builder.Connect(force.get_output_port(), total.get_input_port(0))
    builder.Connect(disturbance.get_output_port(), total.get_input_port(1))
    builder.Connect(total.get_output_port(), applied.GetInputPort("force"))
    builder.Connect(applied.GetOutputPort("spatial_force"), plant.get_applied_spatial_force_input_port())

    env = Environment(
        arm=arm,
        plant_state=plant.get_state_output_port(),
        actuation=plant.get_actuation_input_port(),
        interaction_force=force.get_output_port(),
        initial_positions=q0,
    )
    parts = CONTROLLER_BUILDERS[controller](builder, scenario, env)
    view = None
    if meshcat is not None:
        view = add_meshcat_visualization(builder, scene_graph, scenario, meshcat, parts)
    logged = {
        "interaction_force": force.get_output_port(),
        "disturbance": disturbance.get_output_port(),
        "plant_state": plant.get_state_output_port(),
        **parts.logged,
    }
    loggers = {name: LogVectorOutput(port, builder) for name, port in logged.items()}  # every step
    for name, logger in loggers.items():
        logger.set_name(f"log_{name}")
    diagram = builder.Build()
    diagram.set_name(f"{scenario.name}:{controller}")
    return diagram, DiagramHandles(plant, parts, loggers, q0, arm, view)
