"""Task-space kinematics and computed torque of an arm (eq.controlinput).

One :class:`TaskSpaceModel` owns a private plant context; every controller
system uses it, so kinematics are computed once per state.
"""

import dataclasses

import numpy as np
from pydrake.multibody.tree import JacobianWrtVariable


@dataclasses.dataclass
class TaskSpaceState:
    """Kinematics and dynamics of the arm at one state."""

    position: np.ndarray
    velocity: np.ndarray
    jacobian: np.ndarray
    bias_acceleration: np.ndarray
    mass_matrix: np.ndarray
    bias_force: np.ndarray
    v: np.ndarray


class TaskSpaceModel:
    """The end-effector point of ``plant``, projected on the task axes.

    Parameters
    ----------
    plant : MultibodyPlant
        Finalized plant of the arm; a private context is created.
    frame_name : str
        Frame whose origin is the end-effector point ξ.
    axes : sequence of int
        World axes (0 = x, 1 = y, 2 = z) that form the task space.
    """

    def __init__(self, plant, frame_name="end_effector", axes=(0, 1)):
        self.plant = plant
        self.context = plant.CreateDefaultContext()
        self.frame = plant.GetFrameByName(frame_name)
        self.world = plant.world_frame()
        self.axes = np.asarray(axes, dtype=int)
        self.num_positions = plant.num_positions()
        self._has_gravity = bool(np.any(plant.gravity_field().gravity_vector()))

    def evaluate(self, x):
        """All task-space terms at plant state ``x = [q; v]``."""
        plant, ctx = self.plant, self.context
        plant.SetPositionsAndVelocities(ctx, x)
        origin = np.zeros(3)
        p = plant.CalcPointsPositions(ctx, self.frame, origin, self.world)[:, 0]
        J = plant.CalcJacobianTranslationalVelocity(
            ctx, JacobianWrtVariable.kV, self.frame, origin, self.world, self.world
        )[self.axes]
        Jdot_v = plant.CalcBiasTranslationalAcceleration(
            ctx, JacobianWrtVariable.kV, self.frame, origin, self.world, self.world
        )[self.axes, 0]
        M = plant.CalcMassMatrix(ctx)
        bias = plant.CalcBiasTerm(ctx)
        if self._has_gravity:
            bias = bias - plant.CalcGravityGeneralizedForces(ctx)
        v = x[self.num_positions :]
        return TaskSpaceState(p[self.axes], J @ v, J, Jdot_v, M, bias, v)

    @staticmethod
    def computed_torque(state, u, f_ext):
        """``τ = M v̇ + C q̇ + G - Jᵀ f_ext`` with ``v̇ = J⁺(u - J̇q̇)`` (eq.controlinput)."""
        J = state.jacobian
        rhs = u - state.bias_acceleration
        if J.shape == (2, 2):
            vdot = _solve_2x2(J, rhs)
        elif J.shape[0] == J.shape[1]:
            vdot = np.linalg.solve(J, rhs)
        else:
            vdot = np.linalg.pinv(J) @ rhs
        return state.mass_matrix @ vdot + state.bias_force - J.T @ f_ext


def _solve_2x2(A, b):
    """``A⁻¹ b`` by Cramer's rule (a tenth of ``np.linalg.solve``'s cost at this size)."""
    a, c, d, e = A.ravel().tolist()
    det = a * e - c * d
    if det == 0.0:
        raise np.linalg.LinAlgError("singular Jacobian: the arm is at a kinematic singularity")
    return np.array([(e * b[0] - c * b[1]) / det, (a * b[1] - d * b[0]) / det])
