"""A URDF arm's sampled controller with its observer and safety layer, and no plant: what a driver runs.

The same systems :func:`~safeadmit_drake.diagrams.continuous.build_diagram` wires around the plant
(:func:`~safeadmit_drake.diagrams.sampled_arm.add_sampled_arm_loop`), between exported ports::

    measured_positions ─q─┬────────────────────▶ controller ─τ_k─▶ TorqueLimiter ─τ̄_k─▶ actuation
    measured_velocities ─v┴▶ MomentumObserver ─f̂─▲                       │
                                  ▲ τ̄ ─────────────────────────────────────┘
                                        SafetyMonitor ◀─ τ_k, q, E

A driver advances the diagram's context once per robot packet (:class:`ControllerLoop`).
"""

import dataclasses

import numpy as np
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import PassThrough

from safeadmit_drake.diagrams.sampled_arm import add_sampled_arm_loop, connect_safety_layer
from safeadmit_drake.scenario.check import checked_for


@dataclasses.dataclass
class ControllerDiagram:
    """The built controller diagram and its parts.

    ``logged`` maps the signals a run logs (``task_state``, ``actuation`` (τ̄, applied),
    ``commanded_torque``, ``reference_state``, ``force_estimate``, …) to the diagram's output
    ports; ``parts`` is the controller's :class:`~safeadmit_drake.controllers.ports.ControllerParts`;
    ``task_model`` the controller's model of the arm (its gravity torque is what a Franka
    arm adds to a command itself); ``desired_position`` ``ξ_d`` and ``period`` ``T`` the
    scenario's.
    """

    diagram: object
    parts: object
    arm: object
    task_model: object
    initial_positions: np.ndarray
    logged: dict
    desired_position: np.ndarray
    period: float


def build_controller_diagram(scenario, controller="proposed"):
    """The sampled controller of a URDF arm, its momentum observer and its safety layer.

    ``scenario`` is a :class:`~safeadmit_drake.scenario.check.CheckedScenario` checked for a
    drive, or a scenario that :func:`~safeadmit_drake.scenario.check.check_scenario` checks so
    first (a URDF arm, ``control.sampled``, the observer's estimate, ``safety.enabled``).

    Input ports: ``measured_positions`` q (n), ``measured_velocities`` v (n). Output ports:
    ``actuation`` τ̄ (n), the limited joint torque, gravity included; and one per signal of
    :attr:`ControllerDiagram.logged`.

    Raises
    ------
    ScenarioError
        Naming the field at fault, before any system is built.
    """
    checked = checked_for(scenario, controller, drive=True)
    scenario, arm = checked.scenario, checked.arm
    q0 = arm.initial_positions(scenario.desired_position)
    n = arm.num_positions
    builder = DiagramBuilder()
    positions = builder.AddNamedSystem("measured_positions", PassThrough(n))
    velocities = builder.AddNamedSystem("measured_velocities", PassThrough(n))
    actuation = builder.AddNamedSystem("actuation", PassThrough(n))
    builder.ExportInput(positions.get_input_port(), "measured_positions")
    builder.ExportInput(velocities.get_input_port(), "measured_velocities")
    env, observer, limiter = add_sampled_arm_loop(
        builder, scenario, arm, positions.get_output_port(), velocities.get_output_port(), None,
        actuation.get_input_port(), q0,
    )
    parts = checked.builders[controller](builder, scenario, env, checked.designs[controller])
    logged = {**parts.logged, **connect_safety_layer(builder, scenario, env, observer, limiter, parts)}
    builder.ExportOutput(actuation.get_output_port(), "actuation")
    for name, port in logged.items():
        builder.ExportOutput(port, f"log_{name}")
    diagram = builder.Build()
    diagram.set_name(f"{scenario.name}:{controller}:driver")
    ports = {name: diagram.GetOutputPort(f"log_{name}") for name in logged}
    return ControllerDiagram(
        diagram, parts, arm, env.task_model, q0, ports, np.asarray(scenario.desired_position, dtype=float),
        float(scenario.control.period),
    )


class ControllerLoop:
    """The controller diagram's context advanced one robot packet at a time, in robot time.

    :meth:`step` at ``t_k`` sets the inputs to the packet's ``q_k``, ``v_k``, advances the
    context to ``t_k`` (the :class:`SafetyMonitor` checks the command of the last period and
    ``q_k``, as in Drake, and raises ``RuntimeError`` on a fault), records every logged signal,
    then executes the updates due at ``t_k`` (observer, controller, limiter) and returns the
    torque ``τ̄_k`` to apply until the next packet. The first call initializes the context at
    ``t_0``. The definition of a cycle, which
    :class:`~safeadmit_drake.diagrams.controller_cycle.ControllerCycle` computes faster.
    """

    def __init__(self, built):
        self.built = built
        self._simulator = Simulator(built.diagram)
        self._context = self._simulator.get_mutable_context()
        diagram = built.diagram
        self._q = diagram.GetInputPort("measured_positions")
        self._v = diagram.GetInputPort("measured_velocities")
        self._actuation = diagram.GetOutputPort("actuation")
        self._logged = list(built.logged.items())
        self._records = []
        self._started = False
        plant = built.task_model.plant
        self._plant, self._plant_context = plant, plant.CreateDefaultContext()
        self.gravity_torque = None

    def step(self, t, q, v):
        """``τ̄_k`` for the packet at robot time ``t``; sets :attr:`gravity_torque` ``g(q_k)``.

        The stages in order: :meth:`set_inputs`, :meth:`advance`, :meth:`record`,
        :meth:`update`, :meth:`actuation`, :meth:`gravity` (a benchmark times them one by one).
        """
        self.set_inputs(q, v)
        self.advance(t)
        self.record()
        self.update()
        tau = self.actuation()
        self.gravity_torque = self.gravity(q)
        return tau

    def set_inputs(self, q, v):
        """The packet's ``q_k``, ``v_k`` fixed on the input ports."""
        self._q.FixValue(self._context, q)
        self._v.FixValue(self._context, v)

    def advance(self, t):
        """The context to ``t_k`` (initialized there at the first packet): the monitor's check."""
        if not self._started:
            self._context.SetTime(t)
            self._simulator.Initialize()
            self._started = True
        else:
            self._simulator.AdvanceTo(t)

    def record(self):
        """Every logged signal at ``t_k``, before the updates."""
        self._records.append({name: port.Eval(self._context).copy() for name, port in self._logged})

    def update(self):
        """The updates due at ``t_k``: the observer's, the controller's and the limiter's."""
        self._simulator.AdvancePendingEvents()

    def actuation(self):
        """``τ̄_k``, the limited torque to apply until the next packet."""
        return self._actuation.Eval(self._context).copy()

    def gravity(self, q):
        """``g(q)`` of the controller's model, the holding torque a Franka arm adds to a command."""
        self._plant.SetPositions(self._plant_context, q)
        return -self._plant.CalcGravityGeneralizedForces(self._plant_context)

    def signals(self):
        """The signals of each cycle at ``t_k`` before its updates, ``{name: (cycles, size) array}``."""
        return {name: np.array([record[name] for record in self._records]) for name, _ in self._logged}

    def switch_events(self):
        """The controller's mode switches so far."""
        reference = self.built.parts.reference
        if reference is None:
            return []
        return reference.switch_events(reference.GetMyContextFromRoot(self._context))
