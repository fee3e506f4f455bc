"""Run a scenario's closed loop in the Drake Simulator and collect the logs."""

import dataclasses
import time

import numpy as np
from pydrake.systems.analysis import ApplySimulatorConfig, Simulator
from pydrake.systems.framework import EventStatus

from safeadmit_drake.diagrams import build_diagram


@dataclasses.dataclass
class SimulationResult:
    """Logged signals of one run.

    ``signals[name]`` is an array ``(N, k)`` sampled at ``time`` (N,); names
    are those the controller logs (``task_state``, ``actuation``, …) plus
    ``interaction_force`` and ``disturbance``.
    """

    controller: str
    time: np.ndarray
    signals: dict
    switch_events: list
    wall_time_s: float
    sim_time_s: float
    num_steps: int
    design: object = None
    extra: dict = dataclasses.field(default_factory=dict)
    control_total_variation: float = None

    @property
    def realtime_factor(self):
        return self.sim_time_s / self.wall_time_s if self.wall_time_s > 0 else float("inf")

    def save_npz(self, path):
        """Write ``time`` and every signal to a compressed ``.npz`` file."""
        np.savez_compressed(path, time=self.time, **self.signals)


def simulate(scenario, controller="proposed", meshcat=None):
    """Simulate ``scenario`` with the named controller for ``scenario.duration`` s.

    The Simulator uses ``scenario.simulator`` (Drake's ``SimulatorConfig``).
    The context accuracy, which sets Drake's witness isolation window to
    ``0.01 × accuracy`` seconds, is ``scenario.witness_accuracy``, or the
    integrator's accuracy when that is null. With a ``meshcat``, the arm and its safe box are drawn in
    it while the run goes, and the run is published to it as an animation
    (:func:`safeadmit_drake.visualization.save_static_html` saves it).
    """
    diagram, handles = build_diagram(scenario, controller, meshcat=meshcat)
    simulator = Simulator(diagram)
    ApplySimulatorConfig(scenario.simulator, simulator)
    context = simulator.get_mutable_context()
    context.SetAccuracy(scenario.witness_accuracy or scenario.simulator.accuracy)
    if handles.view is not None:
        handles.view.start_recording()
    variation = _StepVariation(handles.controller.logged["actuation"])
    simulator.set_monitor(variation)
    start = time.perf_counter()
    simulator.Initialize()
    simulator.AdvanceTo(scenario.duration)
    wall = time.perf_counter() - start
    if handles.view is not None:
        handles.view.publish_recording()

    signals = {}
    times = None
    for name, logger in handles.loggers.items():
        log = logger.FindLog(context)
        if times is None:
            times = log.sample_times().copy()
        signals[name] = log.data().T.copy()

    events = []
    reference = handles.controller.systems.get("reference")
    if reference is not None and hasattr(reference, "switch_events"):
        events = reference.switch_events(reference.GetMyContextFromRoot(context))
    return SimulationResult(
        controller=controller,
        time=times,
        signals=signals,
        switch_events=events,
        wall_time_s=wall,
        sim_time_s=scenario.duration,
        num_steps=simulator.get_num_steps_taken(),
        design=handles.controller.systems.get("design"),
        extra=_extra(handles, context),
        control_total_variation=variation.total,
    )


class _StepVariation:
    """Simulator monitor: ``Σ ‖τ_{k+1} - τ_k‖₁`` of an output over every simulator step.

    Unlike a sum over the log samples, it does not alias a control that
    chatters faster than the log. The value it evaluates at a step's end is
    the one the next step's first stage reuses from the cache.
    """

    def __init__(self, port):
        self._port = port
        self._system = port.get_system()
        self._last = None
        self.total = 0.0

    def __call__(self, root_context):
        value = self._port.Eval(self._system.GetMyContextFromRoot(root_context))
        if self._last is not None:
            self.total += float(np.sum(np.abs(value - self._last)))
        self._last = value
        return EventStatus.Succeeded()


def _extra(handles, context):
    """Controller-specific figures: ``systems["extra"](root_context) -> dict``, if provided."""
    extra = handles.controller.systems.get("extra")
    return extra(context) if extra is not None else {}
