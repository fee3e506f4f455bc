"""A comparison controller of any arm as a sampled system, as the sampled proposed controller runs.

The law of a baseline (the HOCBF filter, invariance control) executed once per sample
period from the measured joints and force, its reference advanced by the law, and the
computed torque of :meth:`~safeadmit_drake.arms.task_space.TaskSpaceModel.computed_torque`
held between samples (zero-order hold), as
:class:`~safeadmit_drake.systems.sampled_proposed_controller.SampledProposedController`
does for the proposed controller.
"""

import numpy as np
from pydrake.systems.framework import EventStatus

from safeadmit_drake.arms.task_space import TaskSpaceModel
from safeadmit_drake.systems.sampled_controller import SampledController

_SUCCEEDED = EventStatus.Succeeded()


class SampledBaselineController(SampledController):
    """A baseline's law ``u`` sampled every ``period``, its computed torque held.

    At each sample ``t_k``, with ``ξ_k``, ``ξ̇_k`` of the controller's model of the arm at the
    measured ``q_k``, ``v_k`` and the force ``f_k`` (a sensor's, or an observer's estimate),
    ``law(t_k, ξ_k, ξ̇_k, E_r,k, f_k)`` returns ``(u_k, E_r,k+1, intervened)``: the task
    command, the reference ``E_r = [ξ_r - ξ_d; ξ̇_r]`` one period on, and per axis whether the
    law overrode the admittance (a filter's correction, an invariance switch). ``τ_k`` of
    eq.controlinput is held until ``t_k+1``. The update is one periodic unrestricted update,
    also declared forced so that a harness can execute and time it from outside.

    Input ports: ``measured_positions`` q (n), ``measured_velocities`` v (n), ``force`` f (m).
    Output ports: ``actuation`` τ (n); ``reference_state`` E_r (2m); ``task_command`` u (m)
    at the last sample; ``intervention_count`` (m), per axis the samples at which the law
    intervened; ``task_state`` E of the measured state now (2m), by
    :meth:`~safeadmit_drake.arms.task_space.TaskSpaceModel.point_state`.

    Parameters
    ----------
    task_model : TaskSpaceModel
        The controller's model of the arm.
    law : callable
        ``(t, ξ, ξ̇, E_r, f) -> (u, E_r_next, intervened)``, arrays of m, m, 2m, m and
        m, 2m, m booleans.
    desired_position : array_like, shape (m,)
        ``ξ_d``.
    period : float
        Sample period ``T`` (s).
    """

    def __init__(self, task_model, law, desired_position, period):
        super().__init__()
        self._declare_arm_inputs(task_model, desired_position)
        self._law = law
        m = self._xi_d.size
        n = task_model.plant.num_velocities()
        reference, torque, command, count = self._declare_samples(
            period, np.zeros(2 * m), np.zeros(n), np.zeros(m), np.zeros(m)
        )
        self._reference, self._torque, self._command, self._count = (
            int(index) for index in (reference, torque, command, count)
        )
        self.DeclareStateOutputPort("actuation", torque)
        self.DeclareStateOutputPort("reference_state", reference)
        self.DeclareStateOutputPort("task_command", command)
        self.DeclareStateOutputPort("intervention_count", count)
        self._declare_task_state()

    def sample(self, t, kin, f, reference, count):
        """The sample at ``t_k``: ``(τ_k, u_k, E_r,k+1, count)``.

        ``kin`` is the controller's model's
        :class:`~safeadmit_drake.arms.task_space.TaskSpaceState` of ``[q_k; v_k]``, ``f`` the
        force ``f_k``, ``reference`` ``E_r,k`` and ``count`` the interventions so far. What
        :meth:`_update` commits, and what a driver's cycle
        (:class:`~safeadmit_drake.diagrams.controller_cycle.ControllerCycle`) computes without
        the Simulator.
        """
        u, E_r_next, intervened = self._law(t, kin.position, kin.velocity, np.array(reference), f)
        torque = TaskSpaceModel.computed_torque(kin, u, f)
        return torque, np.asarray(u, dtype=float), np.asarray(E_r_next, dtype=float), (
            count + np.asarray(intervened, dtype=float)
        )

    def _update(self, context, state):
        discrete = state.get_mutable_discrete_state()
        torque, u, E_r_next, count = self.sample(
            context.get_time(),
            self._model.evaluate(self._measured_state(context)),
            self._force.Eval(context),
            discrete.value(self._reference),  # sample copies what the law reads
            discrete.value(self._count),
        )
        discrete.set_value(self._torque, torque)
        discrete.set_value(self._command, u)
        discrete.set_value(self._reference, E_r_next)
        discrete.set_value(self._count, count)
        return _SUCCEEDED
