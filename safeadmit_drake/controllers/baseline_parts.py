"""What the three baseline controllers share: their design record and their wiring.

Each baseline's design is a :class:`BaselineDesign`; :func:`connect_continuous`
wires a continuous baseline system to an
:class:`~safeadmit_drake.environment.Environment`, and :func:`add_sampled_baseline`
adds the testbed's 1 kHz :class:`SingleLinkBaselineController` around a law, and
:func:`add_sampled_arm_baseline` a URDF arm's :class:`SampledBaselineController`.
"""

import dataclasses

from safeadmit_drake.environment import ControllerParts
from safeadmit_drake.laws.box_bound import BoxBound
from safeadmit_drake.systems.admittance_reference import admittance_reference
from safeadmit_drake.systems.sampled_baseline_controller import SampledBaselineController
from safeadmit_drake.systems.single_link_baseline_controller import SingleLinkBaselineController

CONTINUOUS_LOGS = ("task_state", "actuation", "task_command", "reference_state", "admittance_state")
"""The ports every continuous baseline logs."""
REFERENCE_LOGS = ("reference_state", "admittance_state")
"""The logs of the admittance reference, from its ``LinearSystem`` when the controller does not track it."""


@dataclasses.dataclass
class BaselineDesign:
    """The validated box and the reference's guaranteed distance from it."""

    bound: BoxBound
    envelope: float


def admittance_arguments(scenario):
    """``M_a, D_a, K_a`` diagonals and ``ξ_d``: the first arguments of a baseline system."""
    adm = scenario.admittance
    return adm.mass, adm.damping, adm.stiffness, scenario.desired_position


def connect_continuous(builder, env, name, controller, design, extra_logs, admittance=None):
    """Add ``controller`` to ``builder``, wire it to ``env`` and log its common and ``extra_logs`` ports.

    A controller that does not integrate the admittance reference itself
    (no ``admittance_state`` output: invariance control) gets an
    :func:`admittance_reference` of the ``admittance`` section (``mass``,
    ``damping``, ``stiffness``) beside it, named ``NAME_admittance_reference``
    and driven by the interaction force, whose ``E_m`` is logged as both
    ``admittance_state`` and ``reference_state``.
    """
    builder.AddNamedSystem(name, controller)
    builder.Connect(env.plant_state, controller.GetInputPort("plant_state"))
    builder.Connect(env.interaction_force, controller.GetInputPort("interaction_force"))
    builder.Connect(controller.GetOutputPort("actuation"), env.actuation)
    if controller.HasOutputPort("admittance_state"):
        logged = {port: controller.GetOutputPort(port) for port in CONTINUOUS_LOGS + extra_logs}
        return ControllerParts(controller=controller, design=design, logged=logged)
    reference = builder.AddNamedSystem(
        f"{name}_admittance_reference",
        admittance_reference(admittance.mass, admittance.damping, admittance.stiffness),
    )
    builder.Connect(env.interaction_force, reference.get_input_port())
    own = [port for port in CONTINUOUS_LOGS + extra_logs if port not in REFERENCE_LOGS]
    logged = {port: controller.GetOutputPort(port) for port in own}
    logged.update(dict.fromkeys(REFERENCE_LOGS, reference.get_output_port()))
    return ControllerParts(controller=controller, design=design, logged=logged)


def add_sampled_baseline(builder, scenario, env, name, design, law, clip_bound=None, clip_band=0.0):
    """The sampled testbed controller running ``law`` (``t, ξ, ξ̇, reference, f -> u``), wired to ``env``."""
    adm = scenario.admittance
    hw = scenario.hardware
    controller = builder.AddNamedSystem(
        f"single_link_{name}_controller",
        SingleLinkBaselineController(
            law,
            (adm.mass, adm.damping, adm.stiffness),
            scenario.desired_position,
            (hw.inertia, hw.damping, hw.torque_constant, hw.link_length),
            1.0 / hw.control_rate,
            clip_bound=clip_bound,
            clip_band=clip_band,
        ),
    )
    builder.Connect(env.measured_angle, controller.GetInputPort("measured_angle"))
    builder.Connect(env.measured_velocity, controller.GetInputPort("measured_velocity"))
    builder.Connect(env.force, controller.GetInputPort("force_estimate"))
    builder.Connect(controller.GetOutputPort("voltage"), env.voltage)
    logged = ("task_command", "reference_state", "admittance_state")
    return ControllerParts(
        controller=controller,
        design=design,
        logged={
            "voltage_command": controller.GetOutputPort("voltage"),
            **{port: controller.GetOutputPort(port) for port in logged},
        },
    )


SAMPLED_ARM_LOGS = ("task_state", "actuation", "reference_state", "task_command", "intervention_count")
"""The ports a sampled arm's baseline logs."""


def add_sampled_arm_baseline(builder, scenario, env, name, design, law):
    """The :class:`SampledBaselineController` of ``law`` on ``env.task_model``, wired to ``env``."""
    controller = builder.AddNamedSystem(
        f"sampled_{name}_controller",
        SampledBaselineController(env.task_model, law, scenario.desired_position, env.period),
    )
    builder.Connect(env.measured_positions, controller.GetInputPort("measured_positions"))
    builder.Connect(env.measured_velocities, controller.GetInputPort("measured_velocities"))
    builder.Connect(env.force, controller.GetInputPort("force"))
    builder.Connect(controller.GetOutputPort("actuation"), env.actuation)
    logged = {port: controller.GetOutputPort(port) for port in SAMPLED_ARM_LOGS}
    return ControllerParts(controller=controller, design=design, logged=logged)
