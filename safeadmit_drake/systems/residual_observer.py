"""Sampled momentum residual observer of the external joint torque (eq.hardwareeq)."""

import numpy as np
from pydrake.systems.framework import BasicVector, EventStatus, LeafSystem

from safeadmit_drake.laws.residual_observer import packed_residual_update


class ResidualObserver(LeafSystem):
    """Estimate ``τ̂_ext = r`` and ``f̂_ext = r / l`` from voltage and measured velocity.

    Runs :func:`~safeadmit_drake.laws.residual_observer.residual_update`
    (compiled: :func:`~safeadmit_drake.laws.residual_observer.packed_residual_update`)
    every ``period``: at sample ``t_k`` it commits ``z_k`` (``r_k = K_O z_k``)
    and ``ω_k``. The output is that law evaluated from the last committed
    sample to the current time and inputs, so at ``t_k`` it is already
    ``r_k`` before the commit: a controller sampled at the same instants
    reads the estimate of the same sample, without a one-period delay. The
    commit is an unrestricted update: Drake applies those before the
    discrete updates of the same instant, and evaluates simultaneous ones
    on the same context, so the commit sees the voltage of the elapsed
    interval whether the controller updates by an unrestricted or a
    discrete event (a discrete commit would see the voltage an
    unrestricted controller has just replaced). The residual starts at
    zero from the velocity measured at the initial time.

    Input ports: ``measured_velocity`` ω (n); ``voltage`` V (n), the
    voltage applied (held) since the last sample.
    Output ports: ``torque_estimate`` r (n); ``force_estimate`` r/l (n).
    State (discrete): ``z``, ``ω`` and the time of the last sample.

    Parameters
    ----------
    inertia, damping, torque_constant : float or array_like
        The observer's model ``J_eq``, ``B_eq``, ``A_m`` of eq.hardwareeq.
    link_length : float or array_like
        ``l`` in ``τ_ext = f_ext l``.
    observer_gain : float or array_like
        ``K_O`` (1/s); ``0 < K_O · period < 1``.
    period : float
        Sample period ``T`` (s).
    size : int
        Number of joints.
    """

    def __init__(self, inertia, damping, torque_constant, link_length, observer_gain, period, size=1):
        super().__init__()
        joints = (size,)
        self._J, self._B, self._A_m, self._l, self._K_O = (
            np.ascontiguousarray(np.broadcast_to(np.asarray(value, dtype=float), joints))
            for value in (inertia, damping, torque_constant, link_length, observer_gain)
        )
        if not np.all((self._K_O > 0) & (self._K_O * period < 1)):
            raise ValueError("observer_gain must satisfy 0 < K_O · period < 1")
        self._n = size
        self._velocity = self.DeclareVectorInputPort("measured_velocity", size)
        self._voltage = self.DeclareVectorInputPort("voltage", size)
        self._state = self.DeclareDiscreteState(BasicVector(np.zeros(2 * size + 1)))
        self.DeclareInitializationDiscreteUpdateEvent(self._initialize)
        self.DeclarePeriodicUnrestrictedUpdateEvent(period, 0.0, self._commit)
        self.DeclareVectorOutputPort("torque_estimate", size, self._calc_torque_estimate)
        self.DeclareVectorOutputPort("force_estimate", size, self._calc_force_estimate)

    def _current_z(self, context):
        return packed_residual_update(
            context.get_discrete_state(self._state).get_value(),
            self._velocity.Eval(context),
            self._A_m * self._voltage.Eval(context),
            context.get_time(),
            self._J,
            self._B,
            self._K_O,
        )

    def _initialize(self, context, discrete_state):
        omega = self._velocity.Eval(context)
        discrete_state.set_value(np.concatenate([np.zeros(self._n), omega, [context.get_time()]]))
        return EventStatus.Succeeded()

    def _commit(self, context, state):
        z = self._current_z(context)
        omega = self._velocity.Eval(context)
        state.get_mutable_discrete_state(self._state).SetFromVector(
            np.concatenate([z, omega, [context.get_time()]])
        )
        return EventStatus.Succeeded()

    def _calc_torque_estimate(self, context, output):
        output.SetFromVector(self._K_O * self._current_z(context))

    def _calc_force_estimate(self, context, output):
        output.SetFromVector(self._K_O * self._current_z(context) / self._l)
