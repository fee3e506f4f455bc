"""The single-link experiment in simulation: sampled controller, noisy sensors, estimated force.

``build_single_link_diagram(scenario, controller)`` wires::

    InteractionForce ─f─▶ Adder ─▶ Gain(l) ─τ_ext──────────────▶ MultibodyPlant ─[θ; ω]─┐
    Disturbance ──d──────▲                                         ▲ (single link)         │
                                                  Gain(A_m) ◀─ Saturation(±V_max) ◀─V─┐    │
                                                                   │ applied V         │    │
    Encoder ◀─θ─┬─ Demultiplexer ◀─────────────────────────────────┼───────────────────┼────┘
    Tachometer ◀─ω┘                                                ▼                   │
        θ_m, ω_m ───────────────────────▶ ResidualObserver ─f̂─▶ controller (1 kHz) ────┘

The plant is continuous; the controller and observer update every
``1/hardware.control_rate`` s, the voltage is held in between. The
controller receives the observer's ``f̂`` (or the true force, when
``hardware.force_feedback`` is ``true``). Logged: ``task_state`` (the true
``[θ - θ_d; ω]``), ``actuation`` (the applied voltage), ``interaction_force``
(true ``f_ext``), ``force_estimate``, ``disturbance``, ``measured_angle``,
``measured_velocity`` and the controller's own signals.
"""

import numpy as np
from pydrake.multibody.plant import MultibodyPlant
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import (
    Adder,
    ConstantVectorSource,
    Demultiplexer,
    Gain,
    LogVectorOutput,
    Saturation,
)

from safeadmit_drake.arms.single_link_arm import LINK_LENGTH, TORQUE_CONSTANT
from safeadmit_drake.baseline_design import design_ablf, design_invariance, design_ppc
from safeadmit_drake.design import design_proposed, validate_common
from safeadmit_drake.environment import (
    ControllerParts,
    DiagramHandles,
    SampledEnvironment,
    add_disturbance,
    add_interaction_force,
)
from safeadmit_drake.errors import ScenarioError
from safeadmit_drake.hardware_metrics import hardware_summary
from safeadmit_drake.laws.ablf import ablf_command
from safeadmit_drake.laws.admittance import admittance_command
from safeadmit_drake.laws.invariance_control import invariance_command
from safeadmit_drake.laws.ppc import performance_function, ppc_command
from safeadmit_drake.systems.encoder import Encoder
from safeadmit_drake.systems.residual_observer import ResidualObserver
from safeadmit_drake.systems.single_link_baseline_controller import SingleLinkBaselineController
from safeadmit_drake.systems.single_link_proposed_controller import SingleLinkProposedController
from safeadmit_drake.systems.tachometer import Tachometer

FORCE_FEEDBACK = ("estimate", "true")


def validate_hardware(scenario):
    """Check the ``hardware`` section; returns it.

    Raises
    ------
    ScenarioError
        Naming the offending field.
    """
    validate_common(scenario)
    hw = scenario.hardware
    if hw.observer_gain >= hw.control_rate:
        raise ScenarioError(
            "hardware.observer_gain",
            f"the sampled observer needs K_O < control_rate ({hw.control_rate:g}), got {hw.observer_gain:g}",
        )
    if hw.force_feedback not in FORCE_FEEDBACK:
        raise ScenarioError(
            "hardware.force_feedback", f"expected one of {list(FORCE_FEEDBACK)}, got {hw.force_feedback!r}"
        )
    return hw


def add_single_link_proposed_controller(builder, scenario, env):
    """The paper's controller on the link, sampled at ``hardware.control_rate``."""
    design = design_proposed(scenario)
    cfg = scenario.proposed
    adm = scenario.admittance
    hw = scenario.hardware
    controller = builder.AddNamedSystem(
        "single_link_proposed_controller",
        SingleLinkProposedController(
            design,
            (adm.mass, adm.damping, adm.stiffness),
            scenario.desired_position,
            (hw.inertia, hw.damping, hw.torque_constant, hw.link_length),
            1.0 / hw.control_rate,
            cfg.adaptation_rate,
            switching_law=cfg.switching_law,
            hysteresis=cfg.hysteresis,
        ),
    )
    builder.Connect(env.measured_angle, controller.GetInputPort("measured_angle"))
    builder.Connect(env.measured_velocity, controller.GetInputPort("measured_velocity"))
    builder.Connect(env.force, controller.GetInputPort("force_estimate"))
    builder.Connect(controller.GetOutputPort("voltage"), env.voltage)
    return ControllerParts(
        systems={"reference": controller, "controller": controller, "design": design},
        logged={
            "voltage_command": controller.GetOutputPort("voltage"),
            "reference_state": controller.GetOutputPort("reference_state"),
            "mode": controller.GetOutputPort("mode"),
            "invariance_value": controller.GetOutputPort("invariance_value"),
            "gain": controller.GetOutputPort("gain"),
        },
    )


def add_single_link_invariance_controller(builder, scenario, env):
    """Invariance control of ``u`` on the link, sampled at ``hardware.control_rate``.

    ``invariance.sample_period`` does not apply: the law runs at the
    controller rate, as on the testbed.
    """
    design = design_invariance(scenario)
    cfg = scenario.invariance
    adm = scenario.admittance
    xi_d = np.asarray(scenario.desired_position, dtype=float)
    blend_band = cfg.blend_band if cfg.blended else None

    def law(t, xi, xi_dot, reference, force):
        u_nom = admittance_command(xi - xi_d, xi_dot, force, adm.mass, adm.damping, adm.stiffness)
        k, k_dot, k_ddot = design.bound.evaluate(t)
        return invariance_command(
            u_nom, xi, xi_dot, k - cfg.margin, k_dot, k_ddot, cfg.gamma, cfg.pull_back, blend_band
        ).u

    return _add_baseline(builder, scenario, env, "invariance", design, law)


def add_single_link_ablf_controller(builder, scenario, env):
    """ABLF backstepping on the soft-clipped admittance reference, on the link."""
    design = design_ablf(scenario)
    cfg = scenario.ablf

    def clip_bound(t):
        k, k_dot, k_ddot = design.bound.evaluate(t)
        return k - cfg.margin, k_dot, k_ddot

    def law(t, xi, xi_dot, reference, force):
        k, k_dot, k_ddot = design.bound.evaluate(t)
        return ablf_command(
            xi, xi_dot, *reference, k, k_dot, k_ddot, cfg.kappa1, cfg.kappa2, cfg.beta, cfg.clip
        ).u

    return _add_baseline(builder, scenario, env, "ablf", design, law, clip_bound, cfg.band)


def add_single_link_ppc_controller(builder, scenario, env):
    """Prescribed-performance funnel control on the link."""
    design = design_ppc(scenario)
    cfg = scenario.ppc
    funnel = (cfg.rho_initial, cfg.rho_final, cfg.decay_rate)
    clip_bound = None
    if cfg.reference == "clipped":

        def clip_bound(t):
            k, k_dot, k_ddot = design.bound.evaluate(t)
            rho, rho_dot, rho_ddot = performance_function(t, *funnel)
            return k - rho - cfg.margin, k_dot - rho_dot, k_ddot - rho_ddot

    def law(t, xi, xi_dot, reference, force):
        xi_r, xi_r_dot, xi_r_ddot = reference
        rho = performance_function(t, *funnel)
        return ppc_command(xi - xi_r, xi_dot - xi_r_dot, xi_r_ddot, *rho, cfg.k1, cfg.k2, cfg.clip).u

    return _add_baseline(builder, scenario, env, "ppc", design, law, clip_bound, cfg.band)


def _add_baseline(builder, scenario, env, name, design, law, clip_bound=None, clip_band=0.0):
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
        systems={"controller": controller, "design": design},
        logged={
            "voltage_command": controller.GetOutputPort("voltage"),
            **{port: controller.GetOutputPort(port) for port in logged},
        },
    )


SINGLE_LINK_CONTROLLER_BUILDERS = {
    "proposed": add_single_link_proposed_controller,
    "invariance": add_single_link_invariance_controller,
    "ablf": add_single_link_ablf_controller,
    "ppc": add_single_link_ppc_controller,
}
"""Controller name -> ``add(builder, scenario, env: SampledEnvironment) -> ControllerParts``."""


def build_single_link_diagram(scenario, controller, arm):
    """Build the single-link closed loop of ``scenario`` with the named controller.

    ``arm`` is the scenario's :class:`~safeadmit_drake.arms.SingleLinkArmModel`;
    ``controller`` a name in :data:`SINGLE_LINK_CONTROLLER_BUILDERS`.

    Returns
    -------
    diagram : Diagram
    handles : DiagramHandles
        ``handles.controller.systems`` also holds the ``observer`` and an
        ``extra(log_time, log_signals) -> dict`` giving :func:`hardware_summary` of the
        series resampled every ``log_period``.
    """
    hw = validate_hardware(scenario)
    period = 1.0 / hw.control_rate
    builder = DiagramBuilder()
    plant = builder.AddNamedSystem("plant", MultibodyPlant(0.0))
    arm.add_to(plant)
    plant.Finalize()
    q0 = np.asarray(scenario.desired_position, dtype=float)
    plant.SetDefaultPositions(q0)

    force = add_interaction_force(builder, scenario.force)
    disturbance = add_disturbance(builder, scenario.disturbance, 1)
    tip_force = builder.AddNamedSystem("tip_force", Adder(2, 1))
    tip_torque = builder.AddNamedSystem("tip_torque", Gain(LINK_LENGTH, 1))
    builder.Connect(force.get_output_port(), tip_force.get_input_port(0))
    builder.Connect(disturbance.get_output_port(), tip_force.get_input_port(1))
    builder.Connect(tip_force.get_output_port(), tip_torque.get_input_port())
    builder.Connect(tip_torque.get_output_port(), plant.get_applied_generalized_force_input_port())

    amplifier = builder.AddNamedSystem("amplifier", Saturation([-hw.voltage_limit], [hw.voltage_limit]))
    motor = builder.AddNamedSystem("motor", Gain(TORQUE_CONSTANT, 1))
    builder.Connect(amplifier.get_output_port(), motor.get_input_port())
    builder.Connect(motor.get_output_port(), plant.get_actuation_input_port())

    joint = builder.AddNamedSystem("joint_state", Demultiplexer(2, 1))
    builder.Connect(plant.get_state_output_port(), joint.get_input_port())
    encoder = builder.AddNamedSystem("encoder", Encoder(hw.encoder_counts))
    tachometer = builder.AddNamedSystem(
        "tachometer", Tachometer(hw.tachometer_noise, hw.control_rate, seed=hw.noise_seed)
    )
    builder.Connect(joint.get_output_port(0), encoder.GetInputPort("angle"))
    builder.Connect(joint.get_output_port(1), tachometer.GetInputPort("angular_velocity"))

    observer = builder.AddNamedSystem(
        "residual_observer",
        ResidualObserver(
            hw.inertia, hw.damping, hw.torque_constant, hw.link_length, hw.observer_gain, period
        ),
    )
    builder.Connect(tachometer.GetOutputPort("measured_velocity"), observer.GetInputPort("measured_velocity"))
    builder.Connect(amplifier.get_output_port(), observer.GetInputPort("voltage"))

    offset = builder.AddNamedSystem("desired_state", ConstantVectorSource([-q0[0], 0.0]))
    task_state = builder.AddNamedSystem("task_state", Adder(2, 2))
    builder.Connect(plant.get_state_output_port(), task_state.get_input_port(0))
    builder.Connect(offset.get_output_port(), task_state.get_input_port(1))

    feedback = (
        observer.GetOutputPort("force_estimate")
        if hw.force_feedback == "estimate"
        else force.get_output_port()
    )
    env = SampledEnvironment(
        measured_angle=encoder.GetOutputPort("measured_angle"),
        measured_velocity=tachometer.GetOutputPort("measured_velocity"),
        force=feedback,
        voltage=amplifier.get_input_port(),
    )
    parts = SINGLE_LINK_CONTROLLER_BUILDERS[controller](builder, scenario, env)
    parts.logged.update(task_state=task_state.get_output_port(), actuation=amplifier.get_output_port())
    logged = {
        **parts.logged,
        "interaction_force": force.get_output_port(),
        "force_estimate": observer.GetOutputPort("force_estimate"),
        "disturbance": disturbance.get_output_port(),
        "measured_angle": encoder.GetOutputPort("measured_angle"),
        "measured_velocity": tachometer.GetOutputPort("measured_velocity"),
    }
    loggers = {name: LogVectorOutput(port, builder) for name, port in logged.items()}  # every step
    for name, logger in loggers.items():
        logger.set_name(f"log_{name}")
    diagram = builder.Build()
    diagram.set_name(f"{scenario.name}:{controller}")

    def extra(log_time, log_signals):
        core = parts.systems.get("controller")
        steps = core.step_times() if hasattr(core, "step_times") else []
        force, estimate = log_signals["interaction_force"], log_signals["force_estimate"]
        return hardware_summary(log_time, force, estimate, steps, period)

    parts.systems.update(observer=observer, encoder=encoder, tachometer=tachometer, extra=extra)
    return diagram, DiagramHandles(plant, parts, loggers, q0, arm)
