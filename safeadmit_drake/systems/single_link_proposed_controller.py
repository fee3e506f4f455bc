"""The proposed controller of the single-link experiment, as a sampled system.

The same laws as the continuous diagram (SwitchedReferenceModel,
AdaptiveGain, the admittance law), executed once per sample period as the
testbed's real-time loop does. Mode switching is evaluated at the samples:
the continuous design locates the instant Φ crosses zero with a witness
function, but a sampled controller can only act at its samples, so the
reference may pass ``Φ = 0`` by at most one period of motion before mode 2
engages (of order ``ḣ T``, 0.3 mm for 0.3 rad/s at 1 kHz, well inside
``D̄``). Between samples the reference follows the stiff or compliant mode
exactly (zero-order-hold discretization), so the invariance argument of
the continuous design holds from sample to sample.
"""

import itertools

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.systems.framework import BasicVector, EventStatus, LeafSystem

from safeadmit_drake.laws.adaptive import active_gain, adaptation_matrix, switched_gain_rates
from safeadmit_drake.laws.admittance import admittance_command, mode_matrix
from safeadmit_drake.laws.computed_voltage import computed_voltage
from safeadmit_drake.laws.invariance import axis_invariance_value
from safeadmit_drake.laws.switching import ReferenceBox, SwitchingLaw
from safeadmit_drake.laws.zero_order_hold import zero_order_hold
from safeadmit_drake.systems.switched_reference_model import SwitchEvent, SwitchLog


class SingleLinkProposedController(LeafSystem):
    """Switched-reference MRAC admittance controller of the link, sampled every ``period``.

    At each sample ``t_k``, from the measured ``θ_k``, ``ω_k`` and force
    ``f̂_k`` (the observer's estimate):

    1. ``Φ_max`` of the reference ``E_r,k`` against ``|θ_r| ≤ k_c - D̄``
       (eq.Phidef with the stiff mode's braking ``γ``) updates the mode
       ``p`` by the switching law
       (:meth:`~safeadmit_drake.laws.switching.SwitchingLaw.next_mode`:
       ``hysteresis``, ``literal`` or ``off``, as in
       :class:`SwitchedReferenceModel`); a change is recorded as a
       :class:`SwitchEvent` at ``t_k``;
    2. ``u_c = K_p E + f̂`` (eq:control), ``u`` of eq.erroradmittance and
       ``V = (J_eq u + B_eq ω - l f̂)/A_m`` (eq.hardwareeq inverted), held
       until ``t_{k+1}``;
    3. ``E_r`` advances to ``t_{k+1}`` under mode ``p`` (eq.refmodels,
       exact for ``f̂`` held);
    4. the active mode's gain estimate takes one Euler step of eq.Kuplaw.

    After the update at ``t_k`` the state holds ``V_k``, ``p_k``, ``Φ_k`` and
    ``E_r,k+1``. The update is also declared as a forced unrestricted
    update event, so that a harness can execute and time it from outside
    (``CalcForcedUnrestrictedUpdate``) without the system keeping any
    record of its own.

    Input ports: ``measured_angle`` θ (m), ``measured_velocity`` ω (m),
    ``force_estimate`` f̂ (m).
    Output ports: ``voltage`` V (m); ``reference_state`` E_r (2m); ``mode``
    p (m); ``invariance_value`` Φ_max at the last sample (m);
    ``gain_estimates`` [K_1, K_2] row-major (2·m·2m); ``gain`` the active
    K_p row-major (m·2m).

    Parameters
    ----------
    design : ProposedDesign
        Reference modes ``A_1``, ``A_2``, ``B_a``, ``P``, envelope ``D̄``,
        bound, initial gain estimates (from :func:`safeadmit_drake.controllers.proposed.design`).
    admittance : tuple of array_like
        ``(M_a, D_a, K_a)`` diagonals of eq.admittance.
    desired_position : array_like, shape (m,)
        ``θ_d`` (constant).
    link : tuple of float
        The controller's model ``(J_eq, B_eq, A_m, l)``.
    period : float
        Sample period ``T`` (s).
    adaptation_rate : array_like, shape (m,)
        Diagonal of ``Γ``.
    switching_law : {"hysteresis", "literal", "off"}
    hysteresis : float
        ``ε`` of the hysteresis law.
    """

    def __init__(
        self,
        design,
        admittance,
        desired_position,
        link,
        period,
        adaptation_rate,
        switching_law="hysteresis",
        hysteresis=1e-3,
    ):
        super().__init__()
        self._law = SwitchingLaw(switching_law, hysteresis)
        self._xi_d = np.asarray(desired_position, dtype=float)
        m = self._xi_d.size
        self._m = m
        self._mass, self._adm_damping, self._adm_stiffness = (np.asarray(a, dtype=float) for a in admittance)
        self._J, self._B, self._A_m, self._l = (float(v) for v in link)
        self._period = float(period)
        self._adaptation = adaptation_matrix(adaptation_rate, design.B_a, design.P)
        self._shape = design.initial_estimates.shape
        self._box = ReferenceBox.from_arrays(
            design.bound, design.envelope, -np.diag(design.A_2[m:, :m]), self._mass, self._xi_d
        )
        # One sample of eq.refmodels, exact for f held, for every mode vector p (2^m of them).
        self._steps = {
            mode: zero_order_hold(mode_matrix(mode, design.A_1, design.A_2), design.B_a, self._period)
            for mode in itertools.product((1, 2), repeat=m)
        }

        self._theta = self.DeclareVectorInputPort("measured_angle", m)
        self._omega = self.DeclareVectorInputPort("measured_velocity", m)
        self._force = self.DeclareVectorInputPort("force_estimate", m)
        self._reference = self.DeclareDiscreteState(BasicVector(np.zeros(2 * m)))
        self._mode = self.DeclareDiscreteState(BasicVector(np.ones(m)))
        self._estimates = self.DeclareDiscreteState(BasicVector(design.initial_estimates.ravel()))
        self._voltage = self.DeclareDiscreteState(BasicVector(np.zeros(m)))
        self._phi = self.DeclareDiscreteState(BasicVector(np.zeros(m)))
        self._log = self.DeclareAbstractState(AbstractValue.Make(None))
        self.DeclarePeriodicUnrestrictedUpdateEvent(self._period, 0.0, self._update)
        self.DeclareForcedUnrestrictedUpdateEvent(self._update)
        self.DeclareStateOutputPort("voltage", self._voltage)
        self.DeclareStateOutputPort("reference_state", self._reference)
        self.DeclareStateOutputPort("mode", self._mode)
        self.DeclareStateOutputPort("invariance_value", self._phi)
        self.DeclareStateOutputPort("gain_estimates", self._estimates)
        self.DeclareVectorOutputPort(
            "gain",
            m * 2 * m,
            self._calc_gain,
            prerequisites_of_calc={
                self.discrete_state_ticket(self._estimates),
                self.discrete_state_ticket(self._mode),
            },
        )

    def _update(self, context, state):
        t = context.get_time()
        m = self._m
        theta = self._theta.Eval(context)
        omega = self._omega.Eval(context)
        f = self._force.Eval(context)
        E_r = context.get_discrete_state(self._reference).get_value()
        mode = [int(p) for p in context.get_discrete_state(self._mode).get_value().tolist()]
        estimates = context.get_discrete_state(self._estimates).get_value().reshape(self._shape)

        log = state.get_mutable_abstract_state(int(self._log))
        reference, forces = E_r.tolist(), f.tolist()
        phis, new_mode = [], []
        for i in range(m):
            terms = self._box.axis_terms(t, i, reference[i], reference[m + i], forces[i])
            phi = axis_invariance_value(*terms)
            guard = self._law.guard(mode[i], *terms, phi=phi)
            p = self._law.next_mode(mode[i], guard)
            if p != mode[i]:
                log.set_value(SwitchLog(SwitchEvent(t, i, mode[i], p, phi, guard), log.get_value()))
            phis.append(phi)
            new_mode.append(p)

        E = np.concatenate([theta - self._xi_d, omega])
        K = active_gain(estimates, new_mode)
        u_c = K @ E + f
        u = admittance_command(E[:m], E[m:], u_c, self._mass, self._adm_damping, self._adm_stiffness)
        voltage = computed_voltage(u, omega, self._l * f, self._J, self._B, self._A_m)

        # One Euler step of eq.Kuplaw.
        estimates = estimates + self._period * switched_gain_rates(self._adaptation, E - E_r, E, new_mode)

        A_d, B_d = self._steps[tuple(new_mode)]
        next_E_r = A_d @ E_r + B_d @ f

        discrete = state.get_mutable_discrete_state()
        discrete.get_mutable_vector(self._reference).SetFromVector(next_E_r)
        discrete.get_mutable_vector(self._mode).SetFromVector(np.array(new_mode, dtype=float))
        discrete.get_mutable_vector(self._estimates).SetFromVector(estimates.ravel())
        discrete.get_mutable_vector(self._voltage).SetFromVector(voltage)
        discrete.get_mutable_vector(self._phi).SetFromVector(phis)
        return EventStatus.Succeeded()

    def _calc_gain(self, context, output):
        estimates = context.get_discrete_state(self._estimates).get_value().reshape(self._shape)
        mode = context.get_discrete_state(self._mode).get_value()
        output.SetFromVector(active_gain(estimates, mode).ravel())

    def switch_events(self, context):
        """All switch events so far, oldest first."""
        return SwitchLog.events(context.get_abstract_state(int(self._log)).get_value())
