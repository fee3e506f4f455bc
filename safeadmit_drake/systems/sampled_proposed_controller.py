"""The proposed controller of any arm as a sampled system, as a robot's control loop runs it.

The laws of the continuous diagram (:class:`SwitchedReferenceModel`,
:class:`AdaptiveGain`, :class:`TaskSpaceAdmittanceController`) executed once
per sample period, as :class:`SingleLinkProposedController` executes them on
the link, with the computed torque of
:meth:`~safeadmit_drake.task_space.TaskSpaceModel.computed_torque` held
between samples (zero-order hold). Mode switching is evaluated at the
samples, so the reference may pass ``Φ = 0`` by at most one period of
motion before the stiff mode engages (of order ``ḣ T``, 0.1 mm at 0.1 m/s
and 1 kHz); between samples the reference follows its mode exactly
(zero-order-hold discretization of eq.refmodels), so the invariance
argument holds from sample to sample.
"""

import itertools

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.systems.framework import BasicVector, EventStatus, LeafSystem

from safeadmit_drake.laws.adaptive import (
    active_entries,
    adaptation_matrix,
    switched_gain_rates,
)
from safeadmit_drake.laws.admittance import admittance_command, mode_matrix
from safeadmit_drake.laws.invariance import axis_invariance_value
from safeadmit_drake.laws.switching import ReferenceBox, SwitchingLaw
from safeadmit_drake.laws.zero_order_hold import zero_order_hold
from safeadmit_drake.systems.switched_reference_model import SwitchEvent, SwitchLog
from safeadmit_drake.task_space import TaskSpaceModel

_SUCCEEDED = EventStatus.Succeeded()


class SampledProposedController(LeafSystem):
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
    (2m), by :meth:`~safeadmit_drake.task_space.TaskSpaceModel.point_state`,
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
        self._model = task_model
        self._law = SwitchingLaw(switching_law, hysteresis)
        self._xi_d = np.asarray(desired_position, dtype=float)
        m = self._xi_d.size
        self._m = m
        self._admittance = tuple(np.asarray(a, dtype=float) for a in admittance)
        self._period = float(period)
        self._adaptation = adaptation_matrix(adaptation_rate, design.B_a, design.P)
        self._box = ReferenceBox.from_arrays(
            design.bound, design.envelope, stiff_stiffness, self._admittance[0], self._xi_d
        )
        # One sample of eq.refmodels, exact for f held, per mode vector p: (A_d, B_d).
        self._steps = {
            modes: zero_order_hold(mode_matrix(modes, design.A_1, design.A_2), design.B_a, period)
            for modes in itertools.product((1, 2), repeat=m)
        }
        plant = task_model.plant
        n = plant.num_velocities()
        self._q = self.DeclareVectorInputPort("measured_positions", plant.num_positions())
        self._v = self.DeclareVectorInputPort("measured_velocities", n)
        self._force = self.DeclareVectorInputPort("force", m)
        reference = self.DeclareDiscreteState(BasicVector(np.zeros(2 * m)))
        mode = self.DeclareDiscreteState(BasicVector(np.ones(m)))
        estimates = self.DeclareDiscreteState(BasicVector(np.asarray(design.initial_estimates).ravel()))
        torque = self.DeclareDiscreteState(BasicVector(np.zeros(n)))
        phi = self.DeclareDiscreteState(BasicVector(np.zeros(m)))
        self._reference, self._mode, self._estimates, self._torque, self._phi = (
            int(index) for index in (reference, mode, estimates, torque, phi)
        )
        self._log = int(self.DeclareAbstractState(AbstractValue.Make(None)))
        self.DeclarePeriodicUnrestrictedUpdateEvent(period, 0.0, self._update)
        self.DeclareForcedUnrestrictedUpdateEvent(self._update)
        self.DeclareStateOutputPort("actuation", torque)
        self.DeclareStateOutputPort("reference_state", reference)
        self.DeclareStateOutputPort("mode", mode)
        self.DeclareStateOutputPort("invariance_value", phi)
        self.DeclareStateOutputPort("gain_estimates", estimates)
        self.DeclareVectorOutputPort(
            "gain",
            2 * m * m,
            self._calc_gain,
            prerequisites_of_calc={self.discrete_state_ticket(estimates), self.discrete_state_ticket(mode)},
        )
        self.DeclareVectorOutputPort(
            "task_state",
            2 * m,
            self._calc_task_state,
            prerequisites_of_calc={self._q.ticket(), self._v.ticket()},
        )

    def _update(self, context, state):
        """The sample at ``t_k`` (steps 1-4 of the class docstring).

        On entry ``state`` holds a copy of the context's state (Drake's
        contract for an unrestricted update); ``E_r,k``, ``p`` and the gain
        estimates are read from it and overwritten.
        """
        m = self._m
        t = context.get_time()
        kin = self._model.evaluate(np.concatenate([self._q.Eval(context), self._v.Eval(context)]))
        E = np.concatenate([kin.position - self._xi_d, kin.velocity])
        f = self._force.Eval(context)
        discrete = state.get_mutable_discrete_state()
        E_r = discrete.get_vector(self._reference).CopyToVector()
        modes = discrete.get_vector(self._mode).CopyToVector()

        # 1. The switching law of each axis on Φ_max of eq.Phidef (as SwitchedReferenceModel's guards).
        e_r, e_r_dot, force = E_r[:m].tolist(), E_r[m:].tolist(), f.tolist()
        new_modes, phis = [], []
        for i, mode in enumerate(int(p) for p in modes):
            upper, lower = self._box.axis_terms(t, i, e_r[i], e_r_dot[i], force[i])
            phi = axis_invariance_value(upper, lower)
            guard = self._law.guard(mode, upper, lower, phi)
            p = self._law.next_mode(mode, guard)
            if p != mode:
                log = state.get_mutable_abstract_state(self._log)
                log.set_value(SwitchLog(SwitchEvent(t, i, mode, p, phi, guard), log.get_value()))
            new_modes.append(p)
            phis.append(phi)
        p = tuple(new_modes)

        # 2. u_c = K_p E + f (eq:control), u of eq.erroradmittance, τ of eq.controlinput.
        estimates = discrete.get_vector(self._estimates).CopyToVector()
        entries = active_entries(p)
        K = estimates[entries].reshape(m, 2 * m)
        mass, damping, stiffness = self._admittance
        u = admittance_command(E[:m], E[m:], K @ E + f, mass, damping, stiffness)
        discrete.set_value(self._torque, TaskSpaceModel.computed_torque(kin, u, f))
        discrete.set_value(self._phi, phis)

        # 3. E_r,k+1 = A_d E_r,k + B_d f_k (eq.refmodels under mode p, zero-order hold).
        A_d, B_d = self._steps[p]
        discrete.set_value(self._reference, A_d @ E_r + B_d @ f)

        # 4. K̇_p = -Γ B_aᵀ 𝒫 e_a Eᵀ (eq.Kuplaw) on the active rows, e_a = E - E_r,k: one Euler step.
        rates = switched_gain_rates(self._adaptation, E - E_r, E, p)
        discrete.set_value(self._estimates, estimates + self._period * rates.ravel())
        discrete.set_value(self._mode, [float(value) for value in p])
        return _SUCCEEDED

    def _calc_gain(self, context, output):
        discrete = context.get_discrete_state()
        modes = tuple(int(p) for p in discrete.value(self._mode))
        output.SetFromVector(discrete.value(self._estimates)[active_entries(modes)])

    def _calc_task_state(self, context, output):
        position, velocity = self._model.point_state(
            np.concatenate([self._q.Eval(context), self._v.Eval(context)])
        )
        output.SetFromVector(np.concatenate([position - self._xi_d, velocity]))

    def switch_events(self, context):
        """All switch events so far, oldest first."""
        return SwitchLog.events(context.get_abstract_state(self._log).get_value())
