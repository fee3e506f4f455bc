"""Run a scenario's closed loop in the Drake Simulator and collect its records.

Every logged signal is recorded at the end of every simulator step (Drake's
per-step publish), so the record, and every metric computed from it, is
independent of ``log_period``, and logging adds no step to the
integration. The saved series are that record resampled every
``log_period`` (:func:`resample`). A run that cannot finish (its state or
a signal turns non-finite, it exceeds ``max_steps``, or a system raises)
ends with :attr:`SimulationResult.failure` set, never with numbers that
look like a result.
"""

import dataclasses
import math
import time

import numpy as np
from pydrake.systems.analysis import ApplySimulatorConfig, Simulator
from pydrake.systems.framework import EventStatus

from safeadmit_drake.diagrams.continuous import build_diagram
from safeadmit_drake.errors import ScenarioError
from safeadmit_drake.scenario.check import CheckedScenario, checked_for
from safeadmit_drake.simulation.input_timing import input_schedule
from safeadmit_drake.simulation.metrics import max_constraint, witness_window
from safeadmit_drake.simulation.verdict import assess, failed_run, infeasible, unresolved_peak
from safeadmit_drake.simulation.witness_steps import WitnessStepControl

DRAKE_ASSERTION = "Failure at "
"""How a failed internal check of Drake begins; pydrake raises it as ``SystemExit``."""

PIECEWISE_CONSTANT_SIGNALS = frozenset({"mode", "clip_count"})
"""Signals resampled by their last value rather than linearly."""


@dataclasses.dataclass
class RunFailure:
    """Why a run stopped before its horizon.

    ``field`` names the scenario field whose limit the run reached (as in
    :class:`~safeadmit_drake.errors.ScenarioError`), or is None when the
    run itself failed (a non-finite state, an exception of a system).
    """

    time: float
    reason: str
    field: str = None

    def __str__(self):
        where = f"{self.field}: " if self.field else ""
        return f"{where}{self.reason} (at t = {self.time:.6g} s)"


@dataclasses.dataclass
class SimulationResult:
    """The records of one run.

    ``step_time`` (K,) and ``step_signals[name]`` (K, k) hold every signal at
    every simulator step end; ``time`` (N,) and ``signals`` are the same
    resampled every ``log_period``. Names are those the controller logs
    (``task_state``, ``actuation``, …) plus ``interaction_force`` and
    ``disturbance``. ``sim_time_s`` is the time reached: the horizon, or
    ``failure.time``. ``task_unit`` is the unit of the task axes (m, or
    rad for an angle). ``figures`` are the arm's and the testbed's own
    figures of the run (orientation drift, limit margins, force estimation),
    merged into its summary. ``num_derivative_evaluations`` counts the
    integrator's evaluations of the diagram's time derivatives.
    ``verdict`` is its :class:`~safeadmit_drake.simulation.verdict.Verdict`. ``limit_breaches``
    are the first step ends at which a completed run passed an effort limit and a position limit
    of its arm (:class:`~safeadmit_drake.arms.joint_limits.LimitBreach`; empty within them).
    """

    controller: str
    time: np.ndarray
    signals: dict
    step_time: np.ndarray
    step_signals: dict
    switch_events: list
    wall_time_s: float
    sim_time_s: float
    num_steps: int
    design: object = None
    figures: dict = dataclasses.field(default_factory=dict)
    failure: RunFailure = None
    task_unit: str = "m"
    num_derivative_evaluations: int = 0
    verdict: object = None
    limit_breaches: list = dataclasses.field(default_factory=list)

    @property
    def realtime_factor(self):
        return self.sim_time_s / self.wall_time_s if self.wall_time_s > 0 else float("inf")

    def save_npz(self, path):
        """Write ``time`` and every resampled signal to a compressed ``.npz`` file."""
        with open(path, "wb") as stream:
            np.savez_compressed(stream, time=self.time, **self.signals)


def simulate(scenario, controller="proposed", meshcat=None, push=None):
    """Simulate ``scenario`` with the named controller for ``scenario.duration`` s.

    ``scenario`` is a :class:`~safeadmit_drake.scenario.check.CheckedScenario`, or a
    scenario that :func:`~safeadmit_drake.scenario.check.check_scenario` checks first.
    The Simulator uses ``scenario.simulator`` (Drake's ``SimulatorConfig``).
    The context accuracy, which sets Drake's witness isolation window to
    ``0.01 × accuracy`` seconds, is ``scenario.witness_accuracy``, or the
    integrator's accuracy when that is null. Between steps a
    :class:`~safeadmit_drake.simulation.witness_steps.WitnessStepControl` sizes the
    integrator's steps around the reference's witness crossings. The run
    is advanced through the stretches of
    :func:`~safeadmit_drake.simulation.input_timing.input_schedule`, so that a step
    ends at every break of the inputs, each stretch's steps capped as its
    inputs need (in fixed-step mode the step stays the scenario's). With a
    ``meshcat``, the arm and its safe box are drawn in it while the run goes, and the run is
    published to it as an animation
    (:func:`safeadmit_drake.outputs.recording.save_static_html` saves it). With a ``push``
    (a :class:`~safeadmit_drake.drivers.meshcat_push.MeshcatPush`) the human's force is the one a person
    sets in the browser, and no check run can repeat it.

    The run's :class:`~safeadmit_drake.simulation.verdict.Verdict` is in
    ``result.verdict``: ``infeasible`` when the run passed a limit of its arm
    (``result.limit_breaches``); else, when its max h lies within the error bound of the
    run's settings, or those settings are outside the envelope where one run
    bounds its error, a check run at tighter settings decides it
    (:func:`~safeadmit_drake.simulation.verdict.assess`).

    Raises
    ------
    ScenarioError
        From the design, before anything is simulated. A run that fails
        after it started returns with ``failure`` set instead.
    """
    checked = checked_for(scenario, controller, meshcat=meshcat is not None, push=push is not None)
    scenario = checked.scenario
    result = _simulate_once(checked, controller, meshcat, push)
    peak = max_constraint(result, scenario) if result.failure is None else None
    value = math.nan if peak is None else peak.value
    if not math.isfinite(value):
        result.verdict = failed_run()
        return result
    if result.limit_breaches:
        result.verdict = infeasible(result.limit_breaches, value, result.task_unit)
        return result
    if not peak.settled:
        result.verdict = unresolved_peak(value, result.task_unit)
        return result

    def rerun(check):
        if push is not None:
            return None, "a push from the browser cannot be run again", 0, 0.0
        try:
            checked = _simulate_once(check, controller)
        except ScenarioError as error:  # the check run's steps exceed max_steps
            return None, error, 0, 0.0
        figure = max_constraint(checked, check)[0] if checked.failure is None else math.nan
        failure = checked.failure or (None if math.isfinite(figure) else f"max h is {figure}")
        return (None if failure else figure), failure, checked.num_steps, checked.wall_time_s

    result.verdict = assess(scenario, value, rerun, result.task_unit)
    return result


def _simulate_once(scenario, controller, meshcat=None, push=None):
    """One run of ``scenario`` at its own settings, without a verdict (see :func:`simulate`)."""
    diagram, handles = build_diagram(scenario, controller, meshcat=meshcat, push=push)
    if isinstance(scenario, CheckedScenario):
        scenario = scenario.scenario
    simulator = Simulator(diagram)
    ApplySimulatorConfig(scenario.simulator, simulator)
    context = simulator.get_mutable_context()
    context.SetAccuracy(scenario.witness_accuracy or scenario.simulator.accuracy)
    if handles.view is not None:
        handles.view.start_recording()
    integrator = simulator.get_integrator()
    steps = WitnessStepControl(integrator, witness_window(scenario), _witness_distances(handles))
    guard = _RunGuard(diagram, scenario.max_steps, handles.update_timer, steps)
    simulator.set_monitor(guard)
    failure = None
    load_compiled_laws(diagram, handles)
    start = time.perf_counter()
    try:
        simulator.Initialize()
        for end, input_limit in input_schedule(scenario):
            steps.set_input_limit(input_limit)
            simulator.AdvanceTo(end)
            if guard.failure is not None:
                break
    except Exception as error:  # noqa: BLE001 - any failure of a system ends the run as failed
        failure = RunFailure(context.get_time(), f"{type(error).__name__}: {_first_line(error)}")
    except SystemExit as error:
        if not str(error).startswith(DRAKE_ASSERTION):
            raise
        failure = RunFailure(context.get_time(), f"Drake: {_first_line(error)}")
    wall = time.perf_counter() - start
    failure = guard.failure or failure
    if handles.view is not None:
        handles.view.publish_recording()

    step_time, step_signals = None, {}
    for name, logger in handles.loggers.items():
        log = logger.FindLog(context)
        step_time = log.sample_times().copy()
        step_signals[name] = log.data().T.copy()
    step_signals = handles.arm.with_actual_task_state(step_signals, scenario.desired_position)
    if failure is None:
        failure = _non_finite_signal(step_time, step_signals)
    reached = context.get_time() if failure is None else failure.time
    log_time, signals = resample(step_time, step_signals, scenario.log_period, reached)

    events = []
    reference = handles.controller.reference
    if reference is not None:
        events = reference.switch_events(reference.GetMyContextFromRoot(context))
    testbed = handles.testbed_figures
    figures, breaches = {}, []
    if failure is None:
        figures = {**handles.arm.figures(step_signals), **(testbed(log_time, signals) if testbed else {})}
        breaches = handles.arm.limit_breaches(step_time, step_signals)
    return SimulationResult(
        controller=controller,
        time=log_time,
        signals=signals,
        step_time=step_time,
        step_signals=step_signals,
        switch_events=events,
        wall_time_s=wall,
        sim_time_s=reached,
        num_steps=simulator.get_num_steps_taken(),
        design=handles.controller.design,
        figures=figures,
        failure=failure,
        task_unit=handles.arm.unit,
        num_derivative_evaluations=simulator.get_integrator().get_num_derivative_evaluations(),
        limit_breaches=breaches,
    )


def load_compiled_laws(diagram, handles):
    """One derivative evaluation and the witnesses' distances on a scratch context, before a run.

    A compiled law's machine code is loaded at its first call in a process (numba: about 0.5 s
    for the first law, a few milliseconds for each other); here, so that a run's wall time is its
    simulation's alone, the first run of a process as the others. The scratch context leaves the
    run's own untouched, and the laws are pure. An error here is the run's own at its start,
    which the run meets and records.
    """
    scratch = diagram.CreateDefaultContext()
    distances = _witness_distances(handles)
    try:
        diagram.CalcTimeDerivatives(scratch, diagram.AllocateTimeDerivatives())
        if distances is not None:
            distances(scratch)
    except Exception:  # noqa: BLE001, S110 - the run meets it at its start and records it
        pass
    except SystemExit as error:  # a failed Drake check likewise; any other exit is the caller's
        if not str(error).startswith(DRAKE_ASSERTION):
            raise


class _RunGuard:
    """Simulator monitor: stop a run whose state turns non-finite or that exceeds ``max_steps``.

    ``update_timer``, when given, is called with the root context at every
    call, and so is ``step_control`` (a
    :class:`~safeadmit_drake.simulation.witness_steps.WitnessStepControl`).
    """

    def __init__(self, diagram, max_steps, update_timer=None, step_control=None):
        self._diagram = diagram
        self._max_steps = max_steps
        self._update_timer = update_timer
        self._step_control = step_control
        self._calls = 0
        self.failure = None

    def __call__(self, root_context):
        self._calls += 1  # once at Initialize, then once per step
        if self._update_timer is not None:
            self._update_timer(root_context)
        if self._step_control is not None:
            self._step_control(root_context)
        if self._calls > self._max_steps + 1:
            self.failure = RunFailure(
                root_context.get_time(),
                f"the run took more than {self._max_steps} simulator steps; raise max_steps, "
                "or make the scenario less stiff",
                field="max_steps",
            )
        elif not np.isfinite(root_context.get_continuous_state_vector().CopyToVector()).all():
            self.failure = RunFailure(root_context.get_time(), "the continuous state became non-finite")
        else:
            return EventStatus.Succeeded()
        return EventStatus.ReachedTermination(self._diagram, self.failure.reason)


def _witness_distances(handles):
    """``root_context -> {witness: distance}`` of the controller's reference, if it has witnesses."""
    reference = handles.controller.reference
    if not hasattr(reference, "witness_distances"):
        return None
    return lambda root_context: reference.witness_distances(reference.GetMyContextFromRoot(root_context))


def _non_finite_signal(step_time, step_signals):
    """A :class:`RunFailure` at the first step where a recorded signal is not finite, or None."""
    first, name = math.inf, None
    for signal, values in step_signals.items():
        bad = ~np.all(np.isfinite(values), axis=1)
        if bad.any() and step_time[np.argmax(bad)] < first:
            first, name = float(step_time[np.argmax(bad)]), signal
    if name is None:
        return None
    return RunFailure(first, f"the signal {name} became non-finite")


def resample(step_time, step_signals, period, horizon):
    """The per-step record at ``0, period, 2 period, …`` and ``horizon``.

    Linear between step ends, except :data:`PIECEWISE_CONSTANT_SIGNALS`,
    which take the last value recorded at or before each time.
    """
    count = int(math.floor(horizon / period + 1e-9))
    grid = np.arange(count + 1) * period
    if horizon - grid[-1] > 1e-9 * max(1.0, horizon):
        grid = np.append(grid, horizon)
    # Step ends are increasing; keep the last record of a repeated time.
    keep = np.append(np.diff(step_time) > 0, True)
    t = step_time[keep]
    last = np.clip(np.searchsorted(t, grid, side="right") - 1, 0, t.size - 1)
    signals = {}
    for name, values in step_signals.items():
        values = values[keep]
        if name in PIECEWISE_CONSTANT_SIGNALS:
            signals[name] = values[last]
        else:
            signals[name] = np.column_stack([np.interp(grid, t, column) for column in values.T])
    return grid, signals


def _first_line(error):
    lines = str(error).strip().splitlines()
    return lines[0] if lines else "no message"
