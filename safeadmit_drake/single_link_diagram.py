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
from safeadmit_drake.environment import (
    DiagramHandles,
    SampledEnvironment,
    add_disturbance,
    add_interaction_force,
)
from safeadmit_drake.errors import ScenarioError
from safeadmit_drake.hardware_metrics import hardware_summary
from safeadmit_drake.systems.encoder import Encoder
from safeadmit_drake.systems.residual_observer import ResidualObserver
from safeadmit_drake.systems.tachometer import Tachometer
from safeadmit_drake.validation import validate_common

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


def build_single_link_diagram(scenario, controller, arm, add_controller):
    """Build the single-link closed loop of ``scenario`` with the named controller.

    ``arm`` is the scenario's :class:`~safeadmit_drake.arms.SingleLinkArmModel`;
    ``add_controller(builder, scenario, env)`` the controller's ``add_sampled``.

    Returns
    -------
    diagram : Diagram
    handles : DiagramHandles
        ``handles.observer`` is the residual observer, and
        ``handles.testbed_figures(log_time, log_signals) -> dict`` gives
        :func:`hardware_summary` of the series resampled every ``log_period``.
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
    parts = add_controller(builder, scenario, env)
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

    def testbed_figures(log_time, log_signals):
        core = parts.controller
        steps = core.step_times() if hasattr(core, "step_times") else []
        force, estimate = log_signals["interaction_force"], log_signals["force_estimate"]
        return hardware_summary(log_time, force, estimate, steps, period)

    return diagram, DiagramHandles(
        plant, parts, loggers, q0, arm, observer=observer, testbed_figures=testbed_figures
    )
