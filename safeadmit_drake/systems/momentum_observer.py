"""Sampled momentum residual observer of an arm's external torque and task-space force."""

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.systems.framework import BasicVector, EventStatus, LeafSystem, ValueProducer

from safeadmit_drake.laws.momentum_observer import packed_residual_update, task_force_estimate

_SUCCEEDED = EventStatus.Succeeded()


class MomentumObserver(LeafSystem):
    """``τ̂_ext = r`` and ``f̂ = J̄ᵀ r`` from measured joint positions and velocities and the held torque.

    Runs :func:`~safeadmit_drake.laws.momentum_observer.momentum_residual_update`
    (compiled: :func:`~safeadmit_drake.laws.momentum_observer.packed_residual_update`)
    every ``period`` on a model of the arm (a :class:`~safeadmit_drake.arms.task_space.TaskSpaceModel`
    on its own plant context: ``M(q)``, ``h = C(q, v) v - τ_g(q) + D v`` with the joints'
    damping, and ``J`` through ``MultibodyPlant``); ``f̂`` is
    :func:`~safeadmit_drake.laws.momentum_observer.task_force_estimate`. At
    sample ``t_k`` it commits ``z_k`` (``r_k = K_O z_k``) with ``v_k``,
    ``M_k``, ``h_k`` and ``t_k`` (one packed state) and ``f̂_k``. The outputs ``torque_estimate`` and
    ``force_estimate`` are the law evaluated from the last commit to the
    current time and inputs, so at ``t_k`` they are already ``r_k`` and
    ``f̂_k`` before the commit: a controller sampled at the same instants
    reads the estimate of the same sample, without a one-period delay (as
    :class:`~safeadmit_drake.systems.residual_observer.ResidualObserver`,
    whose commit is unrestricted for the same reason). ``sampled_force_estimate``
    is ``f̂_k`` as committed, a state that costs nothing to log. The
    residual starts at zero from the state measured at the initial time.

    Input ports: ``measured_positions`` q (n), ``measured_velocities`` v
    (n), ``actuation`` τ (n), the torque applied (held) since the last sample.
    Output ports: ``torque_estimate`` r (n); ``force_estimate`` f̂ (m);
    ``sampled_force_estimate`` f̂_k (m).

    Parameters
    ----------
    task_model : TaskSpaceModel
        The observer's model of the arm (the controller's, when shared: its
        terms of one state are computed once for both).
    observer_gain : float
        ``K_O`` (1/s); ``0 < K_O · period < 1``.
    period : float
        Sample period ``T`` (s).

    Raises
    ------
    ValueError
        When ``K_O · period`` is not in (0, 1).
    """

    def __init__(self, task_model, observer_gain, period):
        super().__init__()
        self._model = task_model
        self._K_O = float(observer_gain)
        if not 0.0 < self._K_O * period < 1.0:
            raise ValueError("observer_gain must satisfy 0 < K_O · period < 1")
        n = task_model.plant.num_velocities()
        m = len(task_model.axes)
        self._n = n
        self._redundant = m < n
        self._q = self.DeclareVectorInputPort("measured_positions", task_model.plant.num_positions())
        self._v = self.DeclareVectorInputPort("measured_velocities", n)
        self._tau = self.DeclareVectorInputPort("actuation", n)
        # [z, v, M (row-major), h, t] of the last sample committed (packed_residual_update's memory).
        self._memory = int(self.DeclareDiscreteState(4 * n + n * n + 1 - n))
        committed = self.DeclareDiscreteState(BasicVector(np.zeros(m)))
        self._f_last = int(committed)
        self.DeclareInitializationDiscreteUpdateEvent(self._initialize)
        self.DeclarePeriodicUnrestrictedUpdateEvent(period, 0.0, self._commit)
        self._estimate = self.DeclareCacheEntry(
            description="momentum_residual",
            value_producer=ValueProducer(allocate=AbstractValue.Make(None).Clone, calc=self._calc_estimate),
            prerequisites_of_calc={self.all_sources_ticket()},
        )
        self.DeclareVectorOutputPort(
            "torque_estimate", n, self._calc_torque, prerequisites_of_calc={self._estimate.ticket()}
        )
        self.DeclareVectorOutputPort(
            "force_estimate", m, self._calc_force, prerequisites_of_calc={self._estimate.ticket()}
        )
        self.DeclareStateOutputPort("sampled_force_estimate", committed)
        self._load_compiled_update()

    def _load_compiled_update(self):
        """One :func:`packed_residual_update` on the default state, discarded: its machine code is loaded now.

        Loaded (or, the first time on a machine, compiled) at the first call,
        which must not be a robot's first cycle.
        """
        memory = self.CreateDefaultContext().get_discrete_state().value(self._memory)
        model = self._model
        zeros = np.zeros(self._n)
        kin = model.evaluate(np.concatenate([model.plant.GetPositions(model.context), zeros]))  # as in a run
        M, h = kin.mass_matrix, kin.bias_force
        packed_residual_update(memory, M, zeros, zeros, h, 0.0, self._K_O)

    def initial_memory(self, kin, t):
        """The memory at the initial time ``t``: ``z = 0`` and the state ``kin`` measured then."""
        return np.concatenate([np.zeros(self._n), kin.v, kin.mass_matrix.ravel(), kin.bias_force, [t]])

    def estimate(self, memory, kin, torque, t):
        """``(r, f̂, memory)`` at ``t``: the law from the last commit's ``memory`` to the state ``kin``
        (the model's :class:`~safeadmit_drake.arms.task_space.TaskSpaceState`) under the held
        ``torque``, and the memory of a commit at ``t``."""
        rest = packed_residual_update(
            memory, kin.mass_matrix, kin.v, torque, kin.bias_force, t, self._K_O
        )
        n = self._n
        r = rest[:n]
        inverse = kin.inverse() if self._redundant else None  # J̄, shared with the controller
        return r, task_force_estimate(kin.jacobian, kin.mass_matrix, r, inverse), rest[n:]

    def _calc_estimate(self, context, value):
        kin = self._model.evaluate(np.concatenate([self._q.Eval(context), self._v.Eval(context)]))
        value.set_value(
            self.estimate(
                context.get_discrete_state().value(self._memory), kin, self._tau.Eval(context),
                context.get_time(),
            )
        )

    def _initialize(self, context, discrete_state):
        kin = self._model.evaluate(np.concatenate([self._q.Eval(context), self._v.Eval(context)]))
        discrete_state.set_value(self._memory, self.initial_memory(kin, context.get_time()))
        return _SUCCEEDED

    def _commit(self, context, state):
        _, f, memory = self._estimate.Eval(context)
        discrete = state.get_mutable_discrete_state()
        discrete.set_value(self._memory, memory)
        discrete.set_value(self._f_last, f)
        return _SUCCEEDED

    def _calc_torque(self, context, output):
        output.SetFromVector(self._estimate.Eval(context)[0])

    def _calc_force(self, context, output):
        output.SetFromVector(self._estimate.Eval(context)[1])
