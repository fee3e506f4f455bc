"""A URDF arm's sampled controller (``control.sampled``): its environment, observer and timer.

:func:`~safeadmit_drake.diagrams.build_diagram` wires a sampled arm as its
continuous one, with the controller between the plant's state and its
actuation replaced by::

    MultibodyPlant ─[q; v]─▶ Demultiplexer ─q, v─┬──────────────────▶ controller (every T) ─τ (held)─▶ plant
                                                 └▶ MomentumObserver ─f̂─▲   │
                                                       ▲ τ ────────────────────┘

The controller reads the human's force (``control.force_input: sensor``)
or the observer's estimate (``observer``); both share the controller's
model of the arm. Its real-time cost is timed from outside it by an
:class:`~safeadmit_drake.single_link_diagram.UpdateTimer`, as on the single
link, and includes the observer's estimate when there is one (the
controller's update evaluates it).
"""

import numpy as np
from pydrake.systems.primitives import Demultiplexer

from safeadmit_drake.environment import SampledArmEnvironment
from safeadmit_drake.errors import ScenarioError
from safeadmit_drake.hardware_metrics import force_estimate_summary, update_time_summary
from safeadmit_drake.single_link_diagram import TIMED_UPDATE_PERIOD, UpdateTimer
from safeadmit_drake.systems.momentum_observer import MomentumObserver

FORCE_INPUTS = ("sensor", "observer")
"""The values of ``control.force_input``."""


def validate_control(scenario, arm):
    """Check the ``control`` section against the arm and the run's limits.

    Raises
    ------
    ScenarioError
        Naming the ``control`` field at fault.
    """
    control = scenario.control
    if control.force_input not in FORCE_INPUTS:
        raise ScenarioError(
            "control.force_input", f"expected one of {list(FORCE_INPUTS)}, got {control.force_input!r}"
        )
    if arm.sampled:
        if control.sampled:
            raise ScenarioError(
                "control.sampled", "this arm's controller is always sampled, at hardware.control_rate"
            )
        return
    if not control.sampled:
        if control.force_input == "observer":
            raise ScenarioError(
                "control.force_input", "the momentum observer runs with the sampled controller: "
                "set control.sampled: true"
            )
        return
    if control.force_input == "observer" and control.observer_gain * control.period >= 1.0:
        raise ScenarioError(
            "control.observer_gain",
            f"the sampled observer needs K_O < 1/period ({1.0 / control.period:g}), "
            f"got {control.observer_gain:g}",
        )
    updates = scenario.duration / control.period
    if updates > scenario.max_steps:
        raise ScenarioError(
            "control.period",
            f"duration / period = {updates:.4g} controller updates exceeds max_steps = {scenario.max_steps}",
        )


def add_sampled_arm_environment(builder, scenario, arm, plant, force, initial_positions):
    """The :class:`SampledArmEnvironment` of ``plant``, and its observer (None with a sensor).

    ``force`` is the scenario's interaction force source. Connect the
    observer's ``actuation`` input to the controller's torque with
    :func:`connect_observer` once the controller is added.
    """
    control = scenario.control
    joints = builder.AddNamedSystem(
        "joint_state", Demultiplexer([plant.num_positions(), plant.num_velocities()])
    )
    builder.Connect(plant.get_state_output_port(), joints.get_input_port())
    model = arm.task_model(initial_positions)
    observer, feedback = None, force.get_output_port()
    if control.force_input == "observer":
        observer = builder.AddNamedSystem(
            "momentum_observer", MomentumObserver(model, control.observer_gain, control.period)
        )
        builder.Connect(joints.get_output_port(0), observer.GetInputPort("measured_positions"))
        builder.Connect(joints.get_output_port(1), observer.GetInputPort("measured_velocities"))
        feedback = observer.GetOutputPort("force_estimate")
    env = SampledArmEnvironment(
        arm=arm,
        task_model=model,
        measured_positions=joints.get_output_port(0),
        measured_velocities=joints.get_output_port(1),
        force=feedback,
        actuation=plant.get_actuation_input_port(),
        initial_positions=initial_positions,
        period=control.period,
    )
    return env, observer


def connect_observer(builder, observer, parts):
    """Feed the controller's held torque to ``observer``; the signals to log besides the controller's."""
    if observer is None:
        return {}
    builder.Connect(parts.logged["actuation"], observer.GetInputPort("actuation"))
    return {"force_estimate": observer.GetOutputPort("sampled_force_estimate")}


def sampled_arm_figures(parts, period, observed):
    """``(update_timer, figures)``: the timer of the controller's update and the loop's figures.

    ``figures(log_time, log_signals)`` gives :func:`update_time_summary`
    (wall and CPU times) and, when ``observed``, :func:`force_estimate_summary` of the logged
    ``force_estimate`` against the ``interaction_force``.
    """
    stride = max(1, int(round(TIMED_UPDATE_PERIOD / period)))
    timer = UpdateTimer(parts.controller, period, unrestricted=True, stride=stride, cpu_time=True)

    def figures(log_time, log_signals):
        updates = int(np.ceil(log_time[-1] / period - 1e-9))  # at 0, T, 2T, … before the horizon
        summary = {}
        if observed:
            force, estimate = log_signals["interaction_force"], log_signals["force_estimate"]
            summary.update(force_estimate_summary(log_time, force, estimate))
        summary.update(update_time_summary(timer.step_times, period, updates, timer.cpu_step_times))
        return summary

    return timer, figures
