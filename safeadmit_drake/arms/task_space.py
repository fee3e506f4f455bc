"""Task-space kinematics and computed torque of an arm (eq.controlinput).

One :class:`TaskSpaceModel` owns a private plant context; every controller
system uses it, so kinematics are computed once per state.

For a square task Jacobian (``n`` joints, ``m = n`` task axes, e.g. the
two-link arm) ``v̇ = J⁻¹ (u - J̇ q̇)``. For a redundant arm (``n > m``, e.g.
a 7-joint arm with a 3-D task space) ``v̇ = J̄ (u - J̇ q̇) + N v̇₀`` with the
dynamically consistent inverse ``J̄`` and a null-space posture term ``v̇₀``,
see :mod:`safeadmit_drake.laws.redundancy`.
"""

import dataclasses
import math

import numpy as np
from pydrake.math import RotationMatrix
from pydrake.multibody.tree import JacobianWrtVariable

from safeadmit_drake.arms.plant_parts import apply_model_error
from safeadmit_drake.arms.rigid_body_terms import RigidBodyTerms
from safeadmit_drake.laws.compiled_redundancy import OK, redundant_arm_terms
from safeadmit_drake.laws.redundancy import (
    POSTURE_DAMPING,
    POSTURE_STIFFNESS,
    RELATIVE_SINGULAR_TOLERANCE,
    SECONDARY_THRESHOLD,
    SINGULAR_TOLERANCE,
    check_conditioning,
    dynamically_consistent_inverse,
    prioritized_joint_acceleration,
    redundant_joint_acceleration,
    rotation_angle,
)


@dataclasses.dataclass(slots=True)
class TaskSpaceState:
    """Kinematics and dynamics of the arm at one state.

    ``bias_force`` is ``h = C(q, v) v - τ_g(q) + D v``: every joint force of the model but
    the actuators' and the external one, the URDF's joint damping ``D`` among them.
    ``posture_acceleration`` is the null-space posture term ``v̇₀`` (``None``
    when the arm is not redundant or has no posture term). An arm with three
    joints to spare also holds its end-effector orientation in the null space
    of the task: ``orientation_jacobian`` ``J_ω`` and ``orientation_rhs``
    (:func:`~safeadmit_drake.laws.redundancy.orientation_target`).
    ``gravity_force`` is ``τ_g(q)``, the generalized force of gravity (zero without gravity).
    ``torque_map`` is ``(T_u, τ₀)`` of the computed torque
    ``τ = T_u u + τ₀ - Jᵀ f_ext`` of a redundant arm
    (:func:`~safeadmit_drake.laws.compiled_redundancy.redundant_arm_terms`),
    or ``None`` where :meth:`TaskSpaceModel.computed_torque` takes the laws' own path.
    """

    position: np.ndarray
    velocity: np.ndarray
    jacobian: np.ndarray
    bias_acceleration: np.ndarray
    mass_matrix: np.ndarray
    bias_force: np.ndarray
    v: np.ndarray
    posture_acceleration: np.ndarray | None = None
    orientation_jacobian: np.ndarray | None = None
    orientation_rhs: np.ndarray | None = None
    torque_map: tuple | None = None
    gravity_force: np.ndarray | None = None
    _inverses: dict = dataclasses.field(default_factory=dict, repr=False)

    def inverse(self, singular_tolerance=SINGULAR_TOLERANCE):
        """``J̄ = M⁻¹ Jᵀ (J M⁻¹ Jᵀ)⁻¹`` of this state, computed once (a controller and its observer share it).

        See :func:`~safeadmit_drake.laws.redundancy.dynamically_consistent_inverse`,
        which raises at a kinematic singularity (``σ_min(J) < singular_tolerance``).
        """
        inverse = self._inverses.get(singular_tolerance)
        if inverse is None:
            inverse = dynamically_consistent_inverse(self.jacobian, self.mass_matrix, singular_tolerance)
            self._inverses[singular_tolerance] = inverse
        return inverse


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
    nominal_posture : array_like, optional
        ``q_nom`` of the null-space posture term
        ``v̇₀ = -K_p (q - q_nom) - K_d v``. Required when the arm is redundant
        (more joints than task axes): without a posture term the null-space
        motion is uncontrolled and drifts. Typically the initial joint
        positions, which also keeps the end-effector orientation close to
        its initial one. Ignored when the number of joints equals the number
        of task axes (the null space is empty).
    posture_stiffness : float or array_like
        ``K_p`` in 1/s² (default 25). Pass 0 together with
        ``posture_damping=0`` for no posture term.
    posture_damping : float or array_like
        ``K_d`` in 1/s (default 10, critical damping for ``K_p = 25``).
    model_error : ModelError, optional
        The links' masses, inertias and lengths scaled in the private context
        (:func:`~safeadmit_drake.arms.plant_parts.apply_model_error`) before anything is
        computed on it: the model of a controller that does not know the arm exactly.

    Where the plant is a tree of revolute, prismatic and welded joints (any URDF arm), the
    plant's terms are computed in one compiled call
    (:class:`~safeadmit_drake.arms.rigid_body_terms.RigidBodyTerms`), equal to the plant's
    own to rounding; otherwise by the plant's functions.
    """

    def __init__(
        self,
        plant,
        frame_name="end_effector",
        axes=(0, 1),
        nominal_posture=None,
        posture_stiffness=POSTURE_STIFFNESS,
        posture_damping=POSTURE_DAMPING,
        model_error=None,
    ):
        self.plant = plant
        self.context = plant.CreateDefaultContext()
        if model_error is not None:
            apply_model_error(plant, self.context, model_error)
        self.frame = plant.GetFrameByName(frame_name)
        self.world = plant.world_frame()
        self.axes = np.asarray(axes, dtype=int)
        # The task rows of a 3-row term: a slice where the axes are consecutive (a view, not a gather).
        first = int(self.axes[0]) if self.axes.size else 0
        consecutive = np.array_equal(self.axes, np.arange(first, first + self.axes.size))
        self._rows = slice(first, first + self.axes.size) if consecutive else self.axes
        self._origin = np.zeros(3)
        self._last = (None, None)
        self.num_positions = plant.num_positions()
        self._no_gravity = np.zeros(plant.num_velocities())
        self._has_gravity = bool(np.any(plant.gravity_field().gravity_vector()))
        damping = self.joint_damping()
        self._damping = damping if np.any(damping) else None
        self._terms = RigidBodyTerms.of_plant(plant, self.context, self.frame)
        self.redundant = plant.num_velocities() > len(self.axes)
        self.nominal_posture = None
        self._reference_rotation = None
        self.posture_stiffness = posture_stiffness
        self.posture_damping = posture_damping
        if self.redundant:
            if nominal_posture is None:
                raise ValueError(
                    f"the arm has {plant.num_velocities()} joints for {len(self.axes)} task axes: "
                    "pass nominal_posture for the null-space posture term"
                )
            if plant.num_positions() != plant.num_velocities():
                raise ValueError("the posture term needs as many positions as velocities")
            nominal_posture = np.asarray(nominal_posture, dtype=float)
            if nominal_posture.shape != (self.num_positions,):
                raise ValueError(
                    f"nominal_posture has shape {nominal_posture.shape}, expected ({self.num_positions},)"
                )
            self.nominal_posture = nominal_posture
            if plant.num_velocities() - len(self.axes) >= 3:
                # Joints to spare for the orientation too: hold the one of the nominal posture.
                self._reference_rotation = self.orientation(nominal_posture).matrix()
            self._compiled_arguments = self._redundant_arm_arguments()
            # The compiled terms' machine code loaded now (compiled the first time on a machine), not in a
            # controller's first sample.
            self.evaluate(np.concatenate([nominal_posture, self._no_gravity]))

    def _redundant_arm_arguments(self):
        """The constant arguments of :func:`redundant_arm_terms` after the plant's terms."""
        n = self.plant.num_velocities()
        gains = []
        for name in ("posture_stiffness", "posture_damping"):
            gain = np.asarray(getattr(self, name), dtype=float)
            if gain.shape not in ((), (n,)):
                raise ValueError(f"{name} has shape {gain.shape}, expected a scalar or ({n},)")
            gains.append(np.ascontiguousarray(np.broadcast_to(gain, (n,))))
        held = self._reference_rotation is not None
        orientation_gains = [0.0, 0.0]
        if held:
            for index, name in enumerate(("posture_stiffness", "posture_damping")):
                if np.ndim(getattr(self, name)) != 0:
                    raise ValueError(f"{name} must be a scalar when the orientation is held (its gain too)")
                orientation_gains[index] = float(getattr(self, name))
        return (
            self.nominal_posture,
            *gains,
            self._reference_rotation if held else np.eye(3),
            held,
            *orientation_gains,
            SINGULAR_TOLERANCE,
            RELATIVE_SINGULAR_TOLERANCE,
            SECONDARY_THRESHOLD,
        )

    def evaluate(self, x):
        """All task-space terms at plant state ``x = [q; v]``.

        The terms of the last state asked for are kept, so a state evaluated
        again (an integrator step retried from its start, a witness
        isolation integrating again from the same state) costs no
        kinematics. The private context's parameters never change once the
        model is built, so the terms are a function of ``x`` alone.
        """
        key = x.tobytes()
        last_key, last = self._last
        if key == last_key:
            return last
        if self._terms is not None:
            state = self._evaluate_compiled(x)
            self._last = (key, state)
            return state
        plant, ctx, frame, world, origin, rows = (
            self.plant, self.context, self.frame, self.world, self._origin, self._rows
        )
        plant.SetPositionsAndVelocities(ctx, x)
        kV = JacobianWrtVariable.kV
        if self.redundant:
            state = self._evaluate_redundant(x, *self._plant_spatial_terms(kV))
        else:
            v = x[self.num_positions :]
            p = plant.CalcPointsPositions(ctx, frame, origin, world)[rows, 0]
            J = plant.CalcJacobianTranslationalVelocity(ctx, kV, frame, origin, world, world)[rows]
            Jdot_v = plant.CalcBiasTranslationalAcceleration(ctx, kV, frame, origin, world, world)[rows, 0]
            gravity = plant.CalcGravityGeneralizedForces(ctx) if self._has_gravity else self._no_gravity
            bias = self._with_damping(plant.CalcBiasTerm(ctx), v) - gravity
            M = plant.CalcMassMatrix(ctx)
            state = TaskSpaceState(p, J @ v, J, Jdot_v, M, bias, v, gravity_force=gravity)
        self._last = (key, state)
        return state

    def _plant_spatial_terms(self, kV):
        """``(X_WE, J_spatial, bias_spatial, M, C v, τ_g)`` from the plant's functions (private context)."""
        plant, ctx, frame, world, origin = self.plant, self.context, self.frame, self.world, self._origin
        return (
            plant.CalcRelativeTransform(ctx, world, frame).GetAsMatrix4(),
            plant.CalcJacobianSpatialVelocity(ctx, kV, frame, origin, world, world),
            plant.CalcBiasSpatialAcceleration(ctx, kV, frame, origin, world, world).get_coeffs(),
            plant.CalcMassMatrix(ctx),
            plant.CalcBiasTerm(ctx),
            plant.CalcGravityGeneralizedForces(ctx) if self._has_gravity else self._no_gravity,
        )

    def _evaluate_compiled(self, x):
        """:meth:`evaluate` from the compiled rigid-body terms (:class:`RigidBodyTerms`)."""
        n_q = self.num_positions
        q, v = x[:n_q], x[n_q:]
        terms = self._terms(q, v)
        if self.redundant:
            return self._evaluate_redundant(x, *terms)
        X_WE, J_spatial, bias_spatial, M, Cv, gravity = terms
        rows = self._rows
        J = J_spatial[3:][rows]
        bias = self._with_damping(Cv, v) - gravity
        return TaskSpaceState(X_WE[:3, 3][rows], J @ v, J, bias_spatial[3:][rows], M, bias, v,
                              gravity_force=gravity)

    def _evaluate_redundant(self, x, X_WE, J_spatial, bias_spatial, M, Cv, gravity):
        """:meth:`evaluate` of a redundant arm: the plant's terms, then its laws in one compiled call."""
        n_q = self.num_positions
        v = x[n_q:]
        status, p, xi_dot, J, Jdot_v, bias, posture, J_w, r_w, J_bar, T_u, tau0 = redundant_arm_terms(
            x[:n_q],
            v,
            self.axes,
            X_WE,
            J_spatial,
            bias_spatial,
            M,
            self._with_damping(Cv, v),
            gravity,
            *self._compiled_arguments,
        )
        state = TaskSpaceState(p, xi_dot, J, Jdot_v, M, bias, x[n_q:], posture, gravity_force=gravity)
        if self._reference_rotation is not None:
            state.orientation_jacobian, state.orientation_rhs = J_w, r_w
        if status == OK:
            state.torque_map = (T_u, tau0)
            state._inverses[SINGULAR_TOLERANCE] = J_bar
        return state

    def _with_damping(self, Cv, v):
        """``C(q, v) v + D v``: the velocity terms with the joints' damping.

        The plant applies the URDF's joint damping ``-D v`` (its only joint friction: the
        continuous plant ignores ``friction``), so the model adds it to ``C v``.
        """
        return Cv if self._damping is None else Cv + self._damping * v

    def point_state(self, x):
        """``(ξ, ξ̇)`` at plant state ``x = [q; v]``: the point's kinematics alone.

        Computed on the private context without the terms :meth:`evaluate`
        keeps, so a monitor's reading at every step leaves the controller's
        next :meth:`evaluate` as costly as on a robot.
        """
        plant, ctx, frame, world, origin, axes = (
            self.plant, self.context, self.frame, self.world, self._origin, self.axes
        )
        plant.SetPositionsAndVelocities(ctx, x)
        p = plant.CalcPointsPositions(ctx, frame, origin, world)[axes, 0]
        J = plant.CalcJacobianTranslationalVelocity(ctx, JacobianWrtVariable.kV, frame, origin, world, world)
        return p, J[axes] @ x[self.num_positions :]

    def frame_rows(self, states):
        """The end-effector frame's pose ``X_WE`` (N, 4, 4) and its point's velocity (N, 3) in world,
        at each plant state of ``states`` (N, 2n): a run's steps at once.

        One compiled call where the model has its :class:`RigidBodyTerms`, else the plant's
        functions row by row; on the private context, as :meth:`point_state`.
        """
        states = np.asarray(states, dtype=float)
        n_q = self.num_positions
        if self._terms is not None:
            poses, twists = self._terms.frame_rows(states[:, :n_q], states[:, n_q:])
            return poses, twists[:, 3:]
        plant, ctx, frame, world, origin = self.plant, self.context, self.frame, self.world, self._origin
        kV = JacobianWrtVariable.kV
        poses, velocities = np.empty((len(states), 4, 4)), np.empty((len(states), 3))
        for row, x in enumerate(states):  # the plant's functions, row by row
            plant.SetPositionsAndVelocities(ctx, x)
            poses[row] = plant.CalcRelativeTransform(ctx, world, frame).GetAsMatrix4()
            J = plant.CalcJacobianTranslationalVelocity(ctx, kV, frame, origin, world, world)
            velocities[row] = J @ x[n_q:]
        return poses, velocities

    def joint_damping(self):
        """The diagonal ``D`` of the joints' viscous damping ``-D v`` on the private context (n,)."""
        damping = np.zeros(self.plant.num_velocities())
        for index in self.plant.GetJointIndices():
            joint = self.plant.get_joint(index)
            if joint.num_velocities():
                start = joint.velocity_start()
                damping[start : start + joint.num_velocities()] = joint.GetDampingVector(self.context)
        return damping

    def orientation(self, q):
        """Rotation ``R`` of the end-effector frame in world at joint positions ``q``."""
        self.plant.SetPositions(self.context, q)
        return self.plant.CalcRelativeTransform(self.context, self.world, self.frame).rotation()

    @staticmethod
    def orientation_drift(rotation, initial_rotation):
        """Angle in radians of ``R R₀ᵀ``, in ``[0, π]``.

        Parameters
        ----------
        rotation, initial_rotation : RotationMatrix or (3, 3) array_like
            ``R(t)`` and ``R(0)``.
        """
        R = rotation.matrix() if isinstance(rotation, RotationMatrix) else rotation
        R0 = initial_rotation.matrix() if isinstance(initial_rotation, RotationMatrix) else initial_rotation
        return rotation_angle(R, R0)

    @staticmethod
    def computed_torque(state, u, f_ext, singular_tolerance=SINGULAR_TOLERANCE):
        """``τ = M v̇ + C q̇ + G - Jᵀ f_ext`` (eq.controlinput), plus the joints' damping ``D q̇``.

        ``C q̇ + G + D q̇`` is ``state.bias_force``: what the arm is known to dissipate is
        compensated, so that only unknown effects are disturbances.

        ``v̇ = J⁻¹ (u - J̇ q̇)`` for a square ``J``; for a redundant arm
        ``v̇ = J̄ (u - J̇ q̇) + N v̇₀`` with ``J̄ = M⁻¹ Jᵀ (J M⁻¹ Jᵀ)⁻¹``,
        ``N = I - J̄ J`` and ``v̇₀ = state.posture_acceleration``
        (:func:`~safeadmit_drake.laws.redundancy.redundant_joint_acceleration`).
        Either way ``ξ̈ = u``. With more task axes than joints ``v̇ = J⁺ (u - J̇ q̇)``
        only in the least-squares sense. A redundant arm's state evaluated at the
        default tolerance has the compiled ``torque_map`` of these equations,
        ``τ = T_u u + τ₀ - Jᵀ f_ext``; every other state takes the laws.

        Raises
        ------
        numpy.linalg.LinAlgError
            At a kinematic singularity: ``det J = 0`` for the 2 × 2 case,
            ``σ_min(J) < singular_tolerance`` for a redundant arm.
        """
        if state.torque_map is not None and singular_tolerance == SINGULAR_TOLERANCE:
            gain, offset = state.torque_map
            return gain @ u + offset - state.jacobian.T @ f_ext
        J = state.jacobian
        rhs = u - state.bias_acceleration
        if J.shape == (2, 2):
            vdot = _solve_2x2(J, rhs, singular_tolerance)
        elif J.shape[0] == J.shape[1]:
            check_conditioning(J, singular_tolerance)
            vdot = np.linalg.solve(J, rhs)
        elif J.shape[0] < J.shape[1] and state.orientation_jacobian is not None:
            vdot = prioritized_joint_acceleration(
                J,
                state.mass_matrix,
                rhs,
                state.orientation_jacobian,
                state.orientation_rhs,
                state.posture_acceleration,
                inverse=state.inverse(singular_tolerance),
            )
        elif J.shape[0] < J.shape[1]:
            inverse = state.inverse(singular_tolerance)
            vdot = redundant_joint_acceleration(
                J, state.mass_matrix, rhs, state.posture_acceleration, inverse=inverse
            )
        else:
            vdot = np.linalg.pinv(J) @ rhs
        return state.mass_matrix @ vdot + state.bias_force - J.T @ f_ext


def _solve_2x2(A, b, singular_tolerance):
    """``A⁻¹ b`` by Cramer's rule (a tenth of ``np.linalg.solve``'s cost at this size).

    Raises when ``σ_min(A) ≤ |det A| / ‖A‖_F`` is below ``singular_tolerance``
    (``σ_min σ_max = |det A|`` and ``σ_max ≤ ‖A‖_F``), so no singular value is computed.
    """
    a, c, d, e = A.ravel().tolist()
    det = a * e - c * d
    if abs(det) <= singular_tolerance * math.sqrt(a * a + c * c + d * d + e * e):
        check_conditioning(A, singular_tolerance)  # raises with σ_min, or passes when the bound was loose
    return np.array([(e * b[0] - c * b[1]) / det, (a * b[1] - d * b[0]) / det])
