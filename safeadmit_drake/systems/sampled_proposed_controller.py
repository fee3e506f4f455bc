"""The proposed controller of any arm as a sampled system, as a robot's control loop runs it.

The laws of the continuous diagram (:class:`SwitchedReferenceModel`,
:class:`AdaptiveGain`, :class:`TaskSpaceAdmittanceController`) executed once
per sample period, as :class:`SingleLinkProposedController` executes them on
the link, with the computed torque of
:meth:`~safeadmit_drake.arms.task_space.TaskSpaceModel.computed_torque` held
between samples (zero-order hold). Mode switching is evaluated at the
samples, so the reference may pass ``Φ = 0`` by at most one period of
motion before the stiff mode engages (of order ``ḣ T``, 0.1 mm at 0.1 m/s
and 1 kHz); between samples the reference follows its mode exactly
(zero-order-hold discretization of eq.refmodels), so the invariance
argument holds from sample to sample.
"""

import itertools
from typing import NamedTuple

import numpy as np
from pydrake.systems.framework import EventStatus

from safeadmit_drake.arms.task_space import TaskSpaceModel
from safeadmit_drake.laws.adaptive import active_entries, adaptation_matrix
from safeadmit_drake.laws.admittance import mode_matrix
from safeadmit_drake.laws.compiled_proposed import LAW_CODES, axis_table, proposed_sample, sample_layout
from safeadmit_drake.laws.switching import SwitchingLaw
from safeadmit_drake.laws.zero_order_hold import zero_order_hold
from safeadmit_drake.systems.sampled_controller import SampledSwitchingController
from safeadmit_drake.systems.switched_reference_model import SwitchEvent

_SUCCEEDED = EventStatus.Succeeded()


class Sample(NamedTuple):
    """What one sample computes: ``τ_k``, ``E_r,k+1``, ``p_k``, the gain estimates, ``Φ_max`` per
    axis and the :class:`SwitchEvent` of each axis whose mode changed."""

    torque: np.ndarray
    reference: np.ndarray
    modes: np.ndarray
    estimates: np.ndarray
    phis: np.ndarray
    switches: tuple


class SampledProposedController(SampledSwitchingController):
    """Switched-reference MRAC admittance controller of an arm, sampled every ``period``.

    At each sample ``t_k``, from the measured ``q_k``, ``v_k`` and force
    ``f_k`` (a force–torque sensor's, or an observer's estimate), with
    ``E_k = [ξ - ξ_d; ξ̇]`` of the controller's model of the arm:

    1. per axis, ``Φ_max`` of the reference ``E_r,k`` against
       ``|ξ_r| ≤ k_c - D̄`` (eq.Phidef) updates the mode ``p_i`` by the
       switching law (:meth:`~safeadmit_drake.laws.switching.SwitchingLaw.next_mode`),
       a change recorded as a :class:`SwitchEvent` at ``t_k``;
    2. ``u_c = K_p E + f`` (eq:control), ``u`` of eq.erroradmittance and the
       computed torque ``τ_k`` (eq.controlinput), held until ``t_{k+1}``;
    3. ``E_r`` advances to ``t_{k+1}`` under mode ``p`` (eq.refmodels, exact
       for ``f`` held);
    4. the active mode's gain rows take one Euler step of eq.Kuplaw.

    The four steps run as one call of compiled code,
    :func:`~safeadmit_drake.laws.compiled_proposed.proposed_sample` (the
    same laws; a redundant arm's torque comes from the torque map of its
    :class:`~safeadmit_drake.arms.task_space.TaskSpaceState`).

    After the update at ``t_k`` the state holds ``τ_k``, ``p_k``, ``Φ_k``
    and ``E_r,k+1``. The update is also declared as a forced unrestricted
    update event, so that a harness can execute and time it from outside
    (``CalcForcedUnrestrictedUpdate``).

    Input ports: ``measured_positions`` q (n), ``measured_velocities`` v
    (n), ``force`` f (m).
    Output ports: ``actuation`` τ (n); ``reference_state`` E_r (2m);
    ``mode`` p (m); ``invariance_value`` Φ_max per axis at the last sample
    (m); ``gain_estimates`` [K_1, K_2] row-major (2·m·2m); ``gain`` the
    applied K row-major (m·2m); ``task_state`` E of the measured state now
    (2m), by :meth:`~safeadmit_drake.arms.task_space.TaskSpaceModel.point_state`,
    which leaves the terms the update computes uncached (logging it at every
    step makes no update cheaper than on a robot).

    Parameters
    ----------
    task_model : TaskSpaceModel
        The controller's model of the arm (its private plant context).
    design : ProposedDesign
        From :func:`safeadmit_drake.controllers.proposed.design`.
    admittance : tuple of array_like
        ``(M_a, D_a, K_a)`` diagonals of eq.admittance.
    desired_position : array_like, shape (m,)
        ``ξ_d`` (constant).
    stiff_stiffness : array_like, shape (m,)
        The stiff mode's stiffness, which sets the braking ``γ`` (eq.A2cond).
    period : float
        Sample period ``T`` (s).
    adaptation_rate : array_like, shape (m,)
        ``Γ``.
    switching_law : {"hysteresis", "literal", "off"}
    hysteresis : float
        ``ε`` of the hysteresis law.
    """

    def __init__(
        self,
        task_model,
        design,
        admittance,
        desired_position,
        stiff_stiffness,
        period,
        adaptation_rate,
        switching_law="hysteresis",
        hysteresis=1e-3,
    ):
        super().__init__()
        self._declare_arm_inputs(task_model, desired_position)
        self._law = SwitchingLaw(switching_law, hysteresis)
        m = self._xi_d.size
        self._m = m
        self._admittance = tuple(np.asarray(a, dtype=float) for a in admittance)
        bound, (mass, damping, stiffness) = design.bound, self._admittance
        # One sample of eq.refmodels, exact for f held, per mode vector p: (A_d, B_d).
        steps = [
            zero_order_hold(mode_matrix(modes, design.A_1, design.A_2), design.B_a, period)
            for modes in itertools.product((1, 2), repeat=m)
        ]
        self._sample_arguments = (
            axis_table(
                m,
                desired_position=self._xi_d,
                mass=mass,
                damping=damping,
                stiffness=stiffness,
                offset=bound.offset,
                amplitude=bound.amplitude,
                frequency=bound.frequency,
                phase=bound.phase,
                stiff_stiffness=stiff_stiffness,
            ),
            float(design.envelope),
            LAW_CODES[self._law.name],
            self._law.hysteresis,
            np.stack([A_d for A_d, _ in steps]),
            np.stack([B_d for _, B_d in steps]),
            adaptation_matrix(adaptation_rate, design.B_a, design.P),
            float(period),
        )
        n = task_model.plant.num_velocities()
        self._torque = self._declare_switched_samples(
            period, m, design.initial_estimates, "actuation", n, 2 * m * m
        )
        self._declare_task_state()
        self._layout = sample_layout(m)
        self._no_torque_map = (np.zeros((n, m)), np.zeros(n))
        self._load_compiled_sample()

    def _load_compiled_sample(self):
        """One :func:`proposed_sample` on the default state, discarded: its machine code is loaded now.

        Loaded (or, the first time on a machine, compiled) at the first call,
        which must not be a robot's first cycle.
        """
        discrete = self.CreateDefaultContext().get_discrete_state()
        model = self._model
        kin = model.evaluate(  # the arrays of a run
            np.concatenate([model.plant.GetPositions(model.context), np.zeros(model.plant.num_velocities())])
        )
        proposed_sample(
            0.0,
            kin.position,
            kin.velocity,
            np.zeros(self._m),
            discrete.value(self._reference),
            discrete.value(self._mode),
            discrete.value(self._estimates),
            *(kin.torque_map or self._no_torque_map),
            kin.jacobian,
            *self._sample_arguments,
        )

    def sample(self, t, kin, f, reference, modes, estimates):
        """Steps 1-4 of the class docstring at ``t_k``, in :func:`proposed_sample`: a :class:`Sample`.

        ``kin`` is the controller's model's
        :class:`~safeadmit_drake.arms.task_space.TaskSpaceState` of ``[q_k; v_k]``, ``f``
        the force ``f_k``; ``reference``, ``modes`` and ``estimates`` are ``E_r,k``, ``p``
        and the gain estimates before the sample. What :meth:`_update` commits, and what a
        driver's cycle (:class:`~safeadmit_drake.diagrams.controller_cycle.ControllerCycle`)
        computes without the Simulator.
        """
        torque_map = kin.torque_map or self._no_torque_map
        out = proposed_sample(
            t,
            kin.position,
            kin.velocity,
            f,
            reference,
            modes,
            estimates,
            *torque_map,
            kin.jacobian,
            *self._sample_arguments,
        )
        layout = self._layout
        new_modes, phis = out[layout["modes"]], out[layout["phis"]]
        switches = ()
        if out[-1]:
            switches = self._switch_events(t, modes.tolist(), new_modes.tolist(), phis.tolist(),
                                           out[layout["guards"]].tolist())
        if kin.torque_map is None:  # the laws' own path (not a redundant arm, or near a singularity)
            torque = TaskSpaceModel.computed_torque(kin, out[layout["command"]], f)
        else:
            torque = out[layout["torque"]]
        return Sample(torque, out[layout["reference"]], new_modes, out[layout["estimates"]], phis, switches)

    def _update(self, context, state):
        """The sample at ``t_k`` (:meth:`sample`), committed to ``state``.

        On entry ``state`` holds a copy of the context's state (Drake's
        contract for an unrestricted update); ``E_r,k``, ``p`` and the gain
        estimates are read from it and overwritten.
        """
        discrete = state.get_mutable_discrete_state()
        sample = self.sample(
            context.get_time(),
            self._model.evaluate(self._measured_state(context)),
            self._force.Eval(context),
            discrete.value(self._reference),
            discrete.value(self._mode),
            discrete.value(self._estimates),
        )
        for event in sample.switches:
            self._record_switch(state, event)
        discrete.set_value(self._torque, sample.torque)
        discrete.set_value(self._reference, sample.reference)
        discrete.set_value(self._mode, sample.modes)
        discrete.set_value(self._estimates, sample.estimates)
        discrete.set_value(self._phi, sample.phis)
        return _SUCCEEDED

    @staticmethod
    def _switch_events(t, modes, new_modes, phis, guards):
        """A :class:`SwitchEvent` at ``t`` for each axis whose mode changed."""
        return tuple(
            SwitchEvent(t, i, int(mode), int(p), phis[i], guards[i])
            for i, (mode, p) in enumerate(zip(modes, new_modes, strict=True))
            if p != mode
        )

    def gain(self, modes, estimates):
        """The applied gain ``K_p`` (row-major) of the modes ``p``: their rows of the estimates."""
        return estimates[active_entries(tuple(int(p) for p in modes))]

    def _calc_gain(self, context, output):
        discrete = context.get_discrete_state()
        output.SetFromVector(self.gain(discrete.value(self._mode), discrete.value(self._estimates)))
