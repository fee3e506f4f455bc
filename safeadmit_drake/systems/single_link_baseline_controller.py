"""A comparison controller on the single link, sampled like the proposed one.

The baselines of the comparison (invariance control, ABLF, PPC) command a
task acceleration ``u`` from the measured state and a reference. On the
link they run as the testbed's loop would: once per sample, from the
encoder and tachometer readings and the force estimate, with the voltage
``V = (J_eq u + B_eq ω - l f̂)/A_m`` (eq.hardwareeq inverted) held in
between.
"""


import numpy as np
from pydrake.systems.framework import BasicVector, EventStatus, LeafSystem

from safeadmit_drake.laws.admittance import admittance_matrices, admittance_reference_acceleration
from safeadmit_drake.laws.computed_voltage import computed_voltage
from safeadmit_drake.laws.soft_clip import soft_clip
from safeadmit_drake.laws.zero_order_hold import zero_order_hold


class SingleLinkBaselineController(LeafSystem):
    """Sampled baseline law ``u`` on the link, with the plain admittance reference.

    At each sample ``t_k``: the admittance reference ``E_m`` of baselines.md
    §0 (``M_a ë_m + D_a ė_m + K_a e_m = f̂``, from ``E_m(0) = 0``) gives
    ``ξ_m = ξ_d + e_m`` and its derivatives, optionally soft-clipped into
    ``clip_bound(t)`` (:func:`~safeadmit_drake.laws.soft_clip.soft_clip`) to
    give the tracked reference ``ξ_r``; ``u = law(t, θ, ω, (ξ_r, ξ̇_r, ξ̈_r),
    f̂)``; ``V`` is the computed voltage of ``u``; ``E_m`` advances to
    ``t_{k+1}`` exactly for ``f̂`` held. After the update the state holds
    ``V_k``, ``u_k``, the tracked reference at ``t_k`` and ``E_m,k+1``. The
    update is also declared as a forced discrete update event, so that a
    harness can execute and time it from outside
    (``CalcForcedDiscreteVariableUpdate``).

    Input ports: ``measured_angle`` θ (m), ``measured_velocity`` ω (m),
    ``force_estimate`` f̂ (m).
    Output ports: ``voltage`` V (m); ``task_command`` u (m);
    ``reference_state`` ``[ξ_r - ξ_d; ξ̇_r]`` (2m); ``admittance_state``
    ``E_m`` (2m).

    Parameters
    ----------
    law : callable
        ``(t, xi, xi_dot, reference, force) -> u``, ``reference`` the tuple
        ``(ξ_r, ξ̇_r, ξ̈_r)``; all arrays (m).
    admittance : tuple of array_like
        ``(M_a, D_a, K_a)`` diagonals of eq.admittance.
    desired_position : array_like, shape (m,)
        ``ξ_d`` (constant).
    link : tuple of float
        The controller's model ``(J_eq, B_eq, A_m, l)``.
    period : float
        Sample period ``T`` (s).
    clip_bound : callable, optional
        ``t -> (c, ċ, c̈)``, the half-widths the reference is clipped into;
        ``None`` tracks ``ξ_m`` itself.
    clip_band : float
        Band ``w`` of the soft clip.
    """

    def __init__(self, law, admittance, desired_position, link, period, clip_bound=None, clip_band=0.0):
        super().__init__()
        self._law = law
        self._mass, self._damping, self._stiffness = (np.asarray(a, dtype=float) for a in admittance)
        self._xi_d = np.asarray(desired_position, dtype=float)
        m = self._xi_d.size
        self._m = m
        self._J, self._B, self._A_m, self._l = (float(v) for v in link)
        self._clip_bound = clip_bound
        self._clip_band = float(clip_band)
        A, B = admittance_matrices(self._mass, self._damping, self._stiffness)
        self._A_d, self._B_d = zero_order_hold(A, B, period)

        self._theta = self.DeclareVectorInputPort("measured_angle", m)
        self._omega = self.DeclareVectorInputPort("measured_velocity", m)
        self._force = self.DeclareVectorInputPort("force_estimate", m)
        self._admittance_state = self.DeclareDiscreteState(BasicVector(np.zeros(2 * m)))
        self._reference = self.DeclareDiscreteState(BasicVector(np.zeros(2 * m)))
        self._command = self.DeclareDiscreteState(BasicVector(np.zeros(m)))
        self._voltage = self.DeclareDiscreteState(BasicVector(np.zeros(m)))
        self.DeclarePeriodicDiscreteUpdateEvent(period, 0.0, self._update)
        self.DeclareForcedDiscreteUpdateEvent(self._update)
        self.DeclareStateOutputPort("voltage", self._voltage)
        self.DeclareStateOutputPort("task_command", self._command)
        self.DeclareStateOutputPort("reference_state", self._reference)
        self.DeclareStateOutputPort("admittance_state", self._admittance_state)

    def _tracked_reference(self, t, E_m, f):
        m = self._m
        e_m, e_m_dot = E_m[:m], E_m[m:]
        accel = admittance_reference_acceleration(e_m, e_m_dot, f, self._mass, self._damping, self._stiffness)
        if self._clip_bound is None:
            return self._xi_d + e_m, e_m_dot, accel
        c, c_dot, c_ddot = self._clip_bound(t)
        return soft_clip(self._xi_d + e_m, e_m_dot, accel, c, c_dot, c_ddot, self._clip_band)

    def _update(self, context, discrete_state):
        t = context.get_time()
        theta = self._theta.Eval(context)
        omega = self._omega.Eval(context)
        f = self._force.Eval(context)
        E_m = context.get_discrete_state(self._admittance_state).get_value()
        reference = self._tracked_reference(t, E_m, f)
        u = np.asarray(self._law(t, theta, omega, reference, f), dtype=float)
        voltage = computed_voltage(u, omega, self._l * f, self._J, self._B, self._A_m)
        discrete_state.get_mutable_vector(self._admittance_state).SetFromVector(
            self._A_d @ E_m + self._B_d @ f
        )
        discrete_state.get_mutable_vector(self._reference).SetFromVector(
            np.concatenate([reference[0] - self._xi_d, reference[1]])
        )
        discrete_state.get_mutable_vector(self._command).SetFromVector(u)
        discrete_state.get_mutable_vector(self._voltage).SetFromVector(voltage)
        return EventStatus.Succeeded()
