"""The controller diagram's cycle at a robot packet, computed by its systems without the Simulator.

:class:`~safeadmit_drake.diagrams.controller_only.ControllerLoop` advances the controller
diagram's context with Drake's :class:`Simulator`: at each packet it fixes the inputs, dispatches
the monitor's publish, evaluates the logged ports and the updates of the observer, the controller
and the limiter, each through its ports and the context's caches. :class:`ControllerCycle`
computes the same cycle from the same systems' own laws, in the order Drake executes them,
on plain arrays: one evaluation of the controller's model of the arm
(:meth:`~safeadmit_drake.arms.task_space.TaskSpaceModel.evaluate`) serves the monitor, the
observer, the controller and the robot's gravity torque, and the logged signals are written
into arrays allocated before the motion. At the packet ``t_k``, from the state the last
cycle left:

1. the :class:`~safeadmit_drake.systems.safety_monitor.SafetyMonitor` checks the command
   ``τ_k-1`` held over the last period, ``q_k`` and ``E_k`` (:meth:`SafetyMonitor.fault_at`);
2. the signals of ``t_k`` before the updates are logged;
3. the :class:`~safeadmit_drake.systems.momentum_observer.MomentumObserver` estimates ``f̂_k``
   under the torque applied over the last period, ``τ̄_k-1``
   (:meth:`MomentumObserver.estimate`), the controller samples with it
   (:meth:`SampledProposedController.sample`), and the
   :class:`~safeadmit_drake.systems.torque_limiter.TorqueLimiter` commits ``τ̄_k-1``, all
   from the state before any update (Drake's rule for unrestricted updates);
4. ``τ̄_k`` is the new command limited (:meth:`TorqueLimiter.limited`).

The diagram stays the definition of what a cycle computes: ``tests/test_controller_cycle.py``
steps both on the same packets and finds the same torques, cycle by cycle.
"""

import numpy as np

from safeadmit_drake.systems.sampled_baseline_controller import SampledBaselineController
from safeadmit_drake.systems.sampled_proposed_controller import SampledProposedController

_SYSTEMS = ("momentum_observer", "torque_limiter", "safety_monitor")


def _proposed_sample(controller, t, kin, f, state):
    """:meth:`SampledProposedController.sample` on the cycle's ``state`` (its state ports' values)."""
    sample = controller.sample(t, kin, f, state["reference_state"], state["mode"], state["gain_estimates"])
    new = {"reference_state": sample.reference, "mode": sample.modes, "gain_estimates": sample.estimates,
           "actuation": sample.torque}
    return new, sample.switches


def _baseline_sample(controller, t, kin, f, state):
    """:meth:`SampledBaselineController.sample` on the cycle's ``state``: no switches."""
    torque, u, reference, count = controller.sample(
        t, kin, f, state["reference_state"], state["intervention_count"]
    )
    new = {"reference_state": reference, "task_command": u, "intervention_count": count, "actuation": torque}
    return new, ()


_SAMPLES = {
    SampledProposedController: (("reference_state", "mode", "gain_estimates", "actuation"), _proposed_sample),
    SampledBaselineController: (
        ("reference_state", "task_command", "intervention_count", "actuation"), _baseline_sample
    ),
}
"""Per sampled controller: the output ports of its state (``actuation`` its held ``τ_k``), and its sample."""


def supports(built):
    """Whether :class:`ControllerCycle` computes ``built``'s cycle: a sampled controller (the proposed
    one or a baseline) with the observer's estimate and the safety layer, as ``safeadmit drive`` runs.

    Any other goes through :class:`~safeadmit_drake.diagrams.controller_only.ControllerLoop`.
    """
    diagram = built.diagram
    systems = all(diagram.HasSubsystemNamed(name) for name in _SYSTEMS)
    return type(built.parts.controller) in _SAMPLES and systems


class ControllerCycle:
    """The cycle of a :class:`~safeadmit_drake.diagrams.controller_only.ControllerDiagram` on arrays.

    Parameters
    ----------
    built : ControllerDiagram
        From :func:`~safeadmit_drake.diagrams.controller_only.build_controller_diagram`, for
        which :func:`supports` holds.
    capacity : int
        The most cycles to log (``⌈duration / period⌉ + 1`` for a motion); the log's arrays
        are allocated now.

    Raises
    ------
    ValueError
        When :func:`supports` does not hold.
    """

    def __init__(self, built, capacity):
        if not supports(built):
            raise ValueError(
                f"{built.diagram.get_name()}: the fast cycle computes a sampled controller with the "
                "observer and the safety layer; drive this one with ControllerLoop"
            )
        self.built = built
        diagram = built.diagram
        self._controller = controller = built.parts.controller
        self._observer, self._limiter, self._monitor = (diagram.GetSubsystemByName(name) for name in _SYSTEMS)
        self._model = built.task_model
        self._xi_d = np.asarray(built.desired_position, dtype=float)
        context = diagram.CreateDefaultContext()  # the initial state, from the systems' declarations
        own = controller.GetMyContextFromRoot(context)
        ports, self._sample = _SAMPLES[type(controller)]
        self._state = {name: controller.GetOutputPort(name).Eval(own).copy() for name in ports}
        self._previous = self._limiter.previous(self._limiter.GetMyContextFromRoot(context)).copy()
        self._f_last = self._observer.GetOutputPort("sampled_force_estimate").Eval(
            self._observer.GetMyContextFromRoot(context)
        ).copy()
        self._memory = None
        self._switches = []
        self._kin = self._task_state = self._applied = self._f = None
        self.gravity_torque = None
        m = self._xi_d.size
        sizes = {name: value.size for name, value in self._state.items() if name != "actuation"}
        n = self._held.size
        sizes.update(task_state=2 * m, actuation=n, commanded_torque=n, force_estimate=m)
        unknown = set(built.logged) - set(sizes) - {"gain"}
        if unknown:
            raise ValueError(f"the fast cycle does not log {sorted(unknown)}")
        self._log = {name: np.empty((capacity, size)) for name, size in sizes.items()}
        self.count = 0

    def step(self, t, q, v):
        """``τ̄_k``, the limited torque (gravity included) for the packet ``q_k``, ``v_k`` at robot time ``t``.

        The parts of the cycle in order: :meth:`measure`, :meth:`check`, :meth:`record`,
        :meth:`estimate`, :meth:`sample`, :meth:`limit` (a benchmark times them one by one).
        Also sets :attr:`gravity_torque` ``g(q_k)``, the holding torque ``−τ_g`` that a Franka
        arm adds to a command itself.

        Raises
        ------
        RuntimeError
            ``safety_monitor: …`` on a fault of the monitor, as the Simulator does.
        IndexError
            Beyond the capacity.
        """
        self.measure(t, q, v)
        self.check(t, q)
        self.record()
        self.estimate(t)
        self.sample(t)
        return self.limit()

    def measure(self, t, q, v):
        """The model's terms of ``[q_k; v_k]`` (one evaluation for every part), ``E_k`` and ``g(q_k)``."""
        kin = self._kin = self._model.evaluate(np.concatenate([q, v]))
        self._task_state = np.concatenate([kin.position - self._xi_d, kin.velocity])
        self.gravity_torque = -kin.gravity_force
        if self._memory is None:  # the observer's initialization, at the first packet
            self._memory = self._observer.initial_memory(kin, t)
        self._applied = self._limiter.limited(self._held, self._previous)  # τ̄_k-1, the limiter's output

    def check(self, t, q):
        """The monitor's checks of ``τ_k-1``, ``q_k`` and ``E_k``: raises ``RuntimeError`` on a fault."""
        fault = self._monitor.fault_at(t, self._held, q, self._task_state)
        if fault is not None:
            raise RuntimeError(f"{self._monitor.get_name()}: {fault}")

    def record(self):
        """The signals of ``t_k`` before the updates, into the log's next row."""
        k, log = self.count, self._log
        for name, value in self._state.items():
            log["commanded_torque" if name == "actuation" else name][k] = value
        log["task_state"][k] = self._task_state
        log["actuation"][k] = self._applied
        log["force_estimate"][k] = self._f_last
        self.count = k + 1

    def estimate(self, t):
        """The observer's ``f̂_k`` under ``τ̄_k-1``, and its commit."""
        _, self._f, self._memory = self._observer.estimate(self._memory, self._kin, self._applied, t)

    def sample(self, t):
        """The controller's sample with ``f̂_k``, and its commit: ``τ_k``, ``E_r,k+1``, all its state."""
        self._state, switches = self._sample(self._controller, t, self._kin, self._f, self._state)
        self._f_last = self._f
        self._switches.extend(switches)

    @property
    def _held(self):
        """``τ_k-1``, the controller's held torque."""
        return self._state["actuation"]

    def limit(self):
        """The limiter's commit of ``τ̄_k-1`` (from the second sample on, as its update) and ``τ̄_k``."""
        if self.count > 1:  # not the first sample
            self._previous = self._applied
        return self._limiter.limited(self._held, self._previous)

    def signals(self):
        """The logged signals of the cycles so far, ``{name: (cycles, size) array}``.

        The applied gain ``gain`` is the estimates' rows of each cycle's modes
        (:meth:`SampledProposedController.gain`), taken from the logged estimates now rather
        than in the cycle.
        """
        log = {name: values[: self.count] for name, values in self._log.items()}
        if "gain" in self.built.logged:
            gain, modes, estimates = self._controller.gain, log["mode"], log["gain_estimates"]
            log["gain"] = np.array([gain(p, K) for p, K in zip(modes, estimates, strict=True)])
        return {name: log[name] for name in self.built.logged}

    def switch_events(self):
        """The controller's mode switches so far."""
        return list(self._switches)
