"""Builders of the three comparison controllers, registered in ``diagrams``.

Each ``add_*_controller(builder, scenario, env)`` validates its section of
the scenario, adds one controller system connected to the shared ports of
:class:`~safeadmit_drake.environment.Environment`, with its own task model
of the arm, and returns the :class:`~safeadmit_drake.environment.ControllerParts`
it wants logged.
"""

from safeadmit_drake.baseline_design import design_ablf, design_invariance, design_ppc
from safeadmit_drake.environment import ControllerParts
from safeadmit_drake.systems.ablf_controller import AblfController
from safeadmit_drake.systems.invariance_controller import InvarianceController
from safeadmit_drake.systems.ppc_controller import PpcController

_COMMON_LOGS = ("task_state", "actuation", "task_command", "reference_state", "admittance_state")


def add_invariance_controller(builder, scenario, env):
    """Invariance control of the plant input (:class:`InvarianceController`)."""
    design = design_invariance(scenario)
    cfg = scenario.invariance
    controller = InvarianceController(
        env.arm.task_model(env.initial_positions),
        *_admittance(scenario),
        design.bound,
        gamma=cfg.gamma,
        pull_back=cfg.pull_back,
        margin=cfg.margin,
        sample_period=cfg.sample_period,
        blend_band=cfg.blend_band if cfg.blended else None,
    )
    return _connect(builder, env, "invariance_controller", controller, design, ("invariance_value",))


def add_ablf_controller(builder, scenario, env):
    """Asymmetric-BLF backstepping on a clipped reference (:class:`AblfController`)."""
    design = design_ablf(scenario)
    cfg = scenario.ablf
    controller = AblfController(
        env.arm.task_model(env.initial_positions),
        *_admittance(scenario),
        design.bound,
        kappa1=cfg.kappa1,
        kappa2=cfg.kappa2,
        beta=cfg.beta,
        margin=cfg.margin,
        band=cfg.band,
        clip=cfg.clip,
    )
    return _connect(builder, env, "ablf_controller", controller, design, ("barrier_argument", "clip_count"))


def add_ppc_controller(builder, scenario, env):
    """Prescribed-performance funnel control (:class:`PpcController`)."""
    design = design_ppc(scenario)
    cfg = scenario.ppc
    controller = PpcController(
        env.arm.task_model(env.initial_positions),
        *_admittance(scenario),
        design.bound,
        rho_initial=cfg.rho_initial,
        rho_final=cfg.rho_final,
        decay_rate=cfg.decay_rate,
        k1=cfg.k1,
        k2=cfg.k2,
        reference=cfg.reference,
        margin=cfg.margin,
        band=cfg.band,
        clip=cfg.clip,
    )
    return _connect(
        builder, env, "ppc_controller", controller, design, ("normalized_error", "funnel", "clip_count")
    )


def _admittance(scenario):
    adm = scenario.admittance
    return adm.mass, adm.damping, adm.stiffness, scenario.desired_position


def _connect(builder, env, name, controller, design, extra_logs):
    builder.AddNamedSystem(name, controller)
    builder.Connect(env.plant_state, controller.GetInputPort("plant_state"))
    builder.Connect(env.interaction_force, controller.GetInputPort("interaction_force"))
    builder.Connect(controller.GetOutputPort("actuation"), env.actuation)
    return ControllerParts(
        systems={"controller": controller, "design": design},
        logged={port: controller.GetOutputPort(port) for port in _COMMON_LOGS + extra_logs},
    )
