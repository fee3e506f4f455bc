"""Task-space admittance law with computed torque (eq.erroradmittance, eq.controlinput)."""

from pydrake.common.value import AbstractValue
from pydrake.systems.framework import ValueProducer

from safeadmit_drake.arms.task_space import TaskSpaceModel
from safeadmit_drake.laws.compiled_admittance import admittance_input, mapped_torque, square_torque
from safeadmit_drake.laws.redundancy import SINGULAR_TOLERANCE
from safeadmit_drake.systems.recent_values import RECENT_POINTS, RecentValues
from safeadmit_drake.systems.task_space_controller import TaskSpaceController


class TaskSpaceAdmittanceController(TaskSpaceController):
    """``τ`` that makes the arm obey the admittance law with ``u_c = K_p E + f_ext``.

    ``u = ξ̈_d - M_a⁻¹(D_a ė + K_a e - u_c)`` (eq.erroradmittance, ``u_c`` of
    eq:control) and ``τ = M J⁺(u - J̇q̇) + C q̇ + G - Jᵀ f_ext``
    (eq.controlinput), all from the plant's own functions on a private
    context, computed once per plant state (a cache entry), and the laws
    from ``u_c`` to ``τ`` in one compiled call
    (:mod:`safeadmit_drake.laws.compiled_admittance`). ``τ`` is a
    function of the inputs alone and is kept for the last few inputs
    (:class:`~safeadmit_drake.systems.recent_values.RecentValues`): a witness
    isolation or a rejected step integrates again from its start, which
    Drake's cache, invalidated by setting the state back, cannot answer.

    Input ports: ``plant_state`` [q; v] (2n), ``interaction_force`` f_ext
    (m), ``gain`` K_p row-major (m·2m).
    Output ports: ``actuation`` τ (n); ``task_state`` E = [e; ė] (2m), which
    depends on ``plant_state`` only; ``task_command`` u (m).

    Parameters
    ----------
    task_model, virtual_mass, damping, stiffness, desired_position
        As :class:`~safeadmit_drake.systems.task_space_controller.TaskSpaceController`
        (``ξ_d`` constant, so ``ξ̈_d = 0``).
    """

    def __init__(self, task_model, virtual_mass, damping, stiffness, desired_position):
        super().__init__(task_model, virtual_mass, damping, stiffness, desired_position)
        m = self._m
        self._K = self.DeclareVectorInputPort("gain", 2 * m * m)
        self._recent_torques = RecentValues(RECENT_POINTS)
        self._kinematics = self.DeclareCacheEntry(
            description="task_space_kinematics",
            value_producer=ValueProducer(allocate=AbstractValue.Make(None).Clone, calc=self._calc_kinematics),
            prerequisites_of_calc={self._x.ticket()},
        )
        self.DeclareVectorOutputPort(
            "actuation",
            self._n,
            self._calc_actuation,
            prerequisites_of_calc={self._x.ticket(), self._f.ticket(), self._K.ticket()},
        )
        self.DeclareVectorOutputPort(
            "task_state",
            2 * m,
            self._calc_task_state,
            prerequisites_of_calc={self._x.ticket()},
        )
        self.DeclareVectorOutputPort(
            "task_command",
            m,
            self._calc_task_command,
            prerequisites_of_calc={self._x.ticket(), self._f.ticket(), self._K.ticket()},
        )

    def _calc_kinematics(self, context, value):
        kin = self._model.evaluate(self._x.Eval(context))
        value.set_value((kin, self._task_state(kin)))

    def _torque_and_command(self, kin, E, f_ext, K):
        """``(τ, u)`` at the kinematics ``kin`` and ``E``, for the force ``f_ext`` and the gain ``K``."""
        laws = (E, f_ext, K, self._mass, self._damping, self._stiffness)
        n = self._n
        if kin.torque_map is not None:
            out = mapped_torque(*laws, *kin.torque_map, kin.jacobian)
        elif kin.jacobian.shape == (2, 2):
            terms = (kin.jacobian, kin.bias_acceleration, kin.mass_matrix, kin.bias_force)
            out = square_torque(*laws, *terms, SINGULAR_TOLERANCE)
        else:
            u = admittance_input(*laws)
            return TaskSpaceModel.computed_torque(kin, u, f_ext), u
        u = out[n:-1]
        if out[-1]:  # near a singularity: the laws' own path, which raises there
            return TaskSpaceModel.computed_torque(kin, u, f_ext), u
        return out[:n], u

    def _calc_actuation(self, context, output):
        x, f_ext, K = self._x.Eval(context), self._f.Eval(context), self._K.Eval(context)
        inputs = (x.tobytes(), f_ext.tobytes(), K.tobytes())
        tau = self._recent_torques.get(inputs)
        if tau is None:
            kin, E = self._kinematics.Eval(context)
            tau = self._torque_and_command(kin, E, f_ext, K)[0]
            self._recent_torques.put(inputs, tau)
        output.SetFromVector(tau)

    def _calc_task_state(self, context, output):
        output.SetFromVector(self._kinematics.Eval(context)[1])

    def _calc_task_command(self, context, output):
        kin, E = self._kinematics.Eval(context)
        f_ext, K = self._f.Eval(context), self._K.Eval(context)
        output.SetFromVector(self._torque_and_command(kin, E, f_ext, K)[1])
