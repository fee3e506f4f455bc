"""What a controller is built into: the shared ports, the sources, the parts it returns.

A diagram builder makes the arm's side of the loop (the plant, the human
force and the disturbance, and for a sampled testbed its sensors and
amplifier), hands the controller builder an :class:`Environment`, a
:class:`SampledEnvironment` (the single link) or a :class:`SampledArmEnvironment`
(a URDF arm, sampled) of ports, and gets back :class:`ControllerParts`.
"""

import dataclasses

import numpy as np
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import ConstantVectorSource

from safeadmit_drake.systems.disturbance import Disturbance
from safeadmit_drake.systems.interaction_force import InteractionForce


@dataclasses.dataclass
class Environment:
    """Ports of a continuous arm every controller connects to, and the arm for private plants.

    ``arm`` makes the controller's own plant and task model
    (:meth:`~safeadmit_drake.arms.UrdfArmModel.task_model`);
    ``initial_positions`` are the arm's joint positions at t = 0.
    """

    arm: object
    plant_state: object
    actuation: object
    interaction_force: object
    initial_positions: np.ndarray


@dataclasses.dataclass
class SampledEnvironment:
    """Ports of the single-link testbed a sampled controller connects to."""

    measured_angle: object
    measured_velocity: object
    force: object
    voltage: object


@dataclasses.dataclass
class SampledArmEnvironment:
    """Ports of a URDF arm a sampled controller connects to (``control.sampled``), and its model.

    ``measured_positions`` and ``measured_velocities`` are the joints' q and
    v, ``force`` the force the controller reads (a sensor's, or the momentum
    observer's estimate), ``actuation`` the plant's torque input.
    ``task_model`` is the controller's model of the arm, shared with the
    observer so that the terms of one sample are computed once;
    ``period`` the sample period (s).
    """

    arm: object
    task_model: object
    measured_positions: object
    measured_velocities: object
    force: object
    actuation: object
    initial_positions: np.ndarray
    period: float


@dataclasses.dataclass
class ControllerParts:
    """What a controller builder returns: its main system, its design and the ports to log.

    ``controller`` drives the arm; ``reference``, when there is one, is the
    system whose ``switch_events(context)`` are the run's mode switches.
    ``logged`` maps signal names to output ports and must contain
    ``task_state`` (E = [ξ - ξ_d; ξ̇]) and ``actuation``; ``reference_state``
    is logged when present.
    """

    controller: object
    design: object
    logged: dict
    reference: object = None


@dataclasses.dataclass
class DiagramHandles:
    """The built diagram's parts, for simulation and inspection.

    ``observer`` is the force observer of a sampled loop (the single-link
    testbed's, or a sampled arm's momentum observer);
    ``testbed_figures(log_time, log_signals) -> dict`` the sampled loop's
    figures of a run; ``update_timer(root_context)``, called after every
    simulator step, times its sampled controller's update from outside.
    """

    plant: object
    controller: ControllerParts
    loggers: dict
    initial_positions: np.ndarray
    arm: object
    view: object = None
    observer: object = None
    testbed_figures: object = None
    update_timer: object = None


def add_interaction_force(builder, force):
    """The scenario's :class:`InteractionForce` source."""
    if force.profile == "table":
        system = InteractionForce.from_table(force.times, force.values)
    elif force.profile == "bumps":
        system = InteractionForce.from_bumps(force.bumps)
    else:
        system = InteractionForce(force.amplitude, force.profile)
    return builder.AddNamedSystem("interaction_force", system)


def add_disturbance(builder, dist, size):
    """The scenario's :class:`Disturbance`, or a zero source when disabled."""
    if not dist.enabled:
        return builder.AddNamedSystem("disturbance", ConstantVectorSource(np.zeros(size)))
    return builder.AddNamedSystem(
        "disturbance",
        Disturbance(
            dist.gain,
            sine_amplitude=dist.sine_amplitude,
            sine_frequency=dist.sine_frequency,
            random_amplitude=dist.random_amplitude,
            start=dist.start,
            end=dist.end,
            sample_rate=dist.sample_rate,
            seed=dist.seed,
            hold=dist.hold,
        ),
    )


class ForceSchedule:
    """The scenario's interaction force and disturbance as functions of time, outside a loop.

    The same systems as in a run's diagram (:func:`add_interaction_force`,
    :func:`add_disturbance`), in a diagram of their own advanced to each time asked:
    what a robot's stand-in applies and a driver logs. :meth:`at` takes times in
    increasing order.
    """

    def __init__(self, scenario):
        m = len(scenario.desired_position)
        builder = DiagramBuilder()
        force = add_interaction_force(builder, scenario.force)
        disturbance = add_disturbance(builder, scenario.disturbance, m)
        builder.ExportOutput(force.get_output_port(), "interaction_force")
        builder.ExportOutput(disturbance.get_output_port(), "disturbance")
        diagram = builder.Build()
        self._simulator = Simulator(diagram)
        self._simulator.Initialize()
        self._context = self._simulator.get_mutable_context()
        self._ports = diagram.get_output_port(0), diagram.get_output_port(1)

    def at(self, t):
        """``(interaction force, disturbance)`` at time ``t`` (task axes, N)."""
        if t > self._context.get_time():
            self._simulator.AdvanceTo(t)
        return tuple(port.Eval(self._context).copy() for port in self._ports)
