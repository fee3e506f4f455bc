"""An arm's rigid-body terms in one compiled call: what a controller asks its private plant for.

At every derivative evaluation a controller needs, at the state ``x = [q; v]``, the task
point's position ``p``, its Jacobian ``J`` and bias acceleration ``J̇ v``, the mass matrix
``M``, the velocity terms ``C(q, v) v`` and the generalized force of gravity ``τ_g``
(eq.ELDynamics, eq.controlinput), and for a redundant arm the point's spatial Jacobian,
its spatial bias acceleration and pose. :class:`RigidBodyTerms` reads, once, the tree of
the arm's plant in a context (its bodies' spatial inertias and its joints' frames there,
so that a model error set in the context is kept) and :func:`tree_terms` computes all of
them at once, in place of seven calls into the plant.

The tree's joints are revolute, prismatic or welds (a URDF arm's); each body's joint
carries it from the frame ``F`` on its parent ``P`` to the frame ``M`` on it, so that
``X_WB = X_WP X_PF X_FM(q) X_BM⁻¹``. The terms are Newton–Euler's, over the bodies:

- ``M = Σ_B m_B J_cᵀ J_c + J_ωᵀ I_B J_ω`` plus the actuators' reflected inertia,
- ``C v = Σ_B J_cᵀ m_B a_c + J_ωᵀ (I_B α_B + ω_B × I_B ω_B)``, with ``a_c`` and ``α_B``
  the accelerations at ``v̇ = 0``,
- ``τ_g = Σ_B J_cᵀ m_B g``,

with ``J_c`` the Jacobian of the body's centre of mass, ``J_ω`` of its angular velocity,
``I_B`` its central inertia in world: the same functions as the plant's
(``CalcMassMatrix``, ``CalcBiasTerm``, ``CalcGravityGeneralizedForces``,
``CalcJacobianTranslationalVelocity``, ``CalcBiasTranslationalAcceleration``, and their
spatial forms), tested equal to them to rounding in tests/arms/test_rigid_body_terms.py.
A plant with any other joint, or a body without one (a floating body), has no
:class:`RigidBodyTerms` (:meth:`RigidBodyTerms.of_plant` returns None): its model asks the
plant.
"""

import numpy as np

from safeadmit_drake.laws.compiled_cache import compiled

WELD, REVOLUTE, PRISMATIC = 0, 1, 2
"""The joint types of :func:`tree_terms`."""

_TYPES = {"weld": WELD, "revolute": REVOLUTE, "prismatic": PRISMATIC}


class RigidBodyTerms:
    """The tree of an arm's plant in one context, as the arrays of :func:`tree_terms`.

    Use :meth:`of_plant`; :meth:`__call__` gives the terms at a state.
    """

    def __init__(self, arrays):
        self._arrays = arrays

    @classmethod
    def of_plant(cls, plant, context, frame):
        """The terms of ``plant``'s bodies in ``context``, at the origin of ``frame``; None where unsupported.

        Parameters
        ----------
        plant : MultibodyPlant
            Finalized, with as many positions as velocities.
        context : Context
            The plant's context whose parameters (inertias, frame offsets) are read, once.
        frame : Frame
            The frame whose origin is the task point.
        """
        tree = _tree_from_world(plant)
        if tree is None:
            return None
        slot = {plant.world_body().index(): -1, **{body: k for k, (body, _, _) in enumerate(tree)}}
        count = len(tree)
        parent = np.empty(count, dtype=np.int64)
        kind = np.empty(count, dtype=np.int64)
        coordinate = np.full(count, -1, dtype=np.int64)
        axis = np.zeros((count, 3))
        X_PF = np.empty((count, 4, 4))
        X_MB = np.empty((count, 4, 4))
        mass = np.empty(count)
        com = np.empty((count, 3))
        inertia = np.empty((count, 3, 3))
        gravity = np.zeros((count, 3))
        field = plant.gravity_field()
        for k, (index, joint, reversed_) in enumerate(tree):
            kind[k] = _TYPES[joint.type_name()]
            inner = joint.child_body() if reversed_ else joint.parent_body()
            parent[k] = slot[inner.index()]
            X_PF[k] = joint.frame_on_parent().CalcPoseInBodyFrame(context).GetAsMatrix4()
            X_MB[k] = joint.frame_on_child().CalcPoseInBodyFrame(context).inverse().GetAsMatrix4()
            if kind[k] == WELD:  # the whole pose of the body in its inboard one, X_MB the identity
                X_PF[k] = X_PF[k] @ joint.X_FM().GetAsMatrix4() @ X_MB[k]
                if reversed_:
                    X_PF[k] = np.linalg.inv(X_PF[k])
                X_MB[k] = np.eye(4)
            else:
                axis[k] = joint.revolute_axis() if kind[k] == REVOLUTE else joint.translation_axis()
                coordinate[k] = joint.velocity_start()
            body = plant.get_body(index)
            spatial = body.CalcSpatialInertiaInBodyFrame(context)
            mass[k] = spatial.get_mass()
            com[k] = spatial.get_com()
            central = spatial.CalcRotationalInertia().ShiftToCenterOfMass(mass[k], com[k])
            inertia[k] = central.CopyToFullMatrix3()
            if field.is_enabled(body.model_instance()):
                gravity[k] = field.gravity_vector()
        n = plant.num_velocities()
        reflected = np.zeros(n)
        for index in plant.GetJointActuatorIndices():
            actuator = plant.get_joint_actuator(index)
            start = actuator.joint().velocity_start()
            reflected[start] += actuator.calc_reflected_inertia(context)
        task_body = slot[frame.body().index()]
        X_BE = frame.CalcPoseInBodyFrame(context).GetAsMatrix4()
        links = np.column_stack([parent, kind, coordinate]).astype(np.int64)
        inertial = np.column_stack([mass, com, inertia.reshape(count, 9), gravity])
        arrays = (links, axis, X_PF, X_MB, inertial, reflected, task_body, X_BE)
        return cls(arrays)

    def __call__(self, q, v):
        """:func:`tree_terms` at ``q``, ``v``."""
        return tree_terms(q, v, *self._arrays)

    def frame_rows(self, Q, V):
        """:func:`frame_rows` at the rows of ``Q``, ``V``."""
        tree, axis, X_PF, X_MB, _, _, task_body, X_BE = self._arrays
        Q, V = (np.ascontiguousarray(values, dtype=float) for values in (Q, V))
        return frame_rows(Q, V, tree, axis, X_PF, X_MB, task_body, X_BE)


def _tree_from_world(plant):
    """``(body, joint, reversed)`` of every body but the world, each after its inboard body; or None.

    A body's joint is the one by which it is reached from the world; ``reversed`` when the body is
    that joint's parent (a URDF may weld its root the other way round). None when a joint is not
    of :data:`_TYPES`, a moving joint is reversed or its coordinates are not ``q_i = v_i``, or a
    body is reached by no joint (a floating body: the plant's quaternion joint).
    """
    joints = [plant.get_joint(index) for index in plant.GetJointIndices()]
    if any(joint.type_name() not in _TYPES for joint in joints):
        return None
    if any(joint.num_velocities() and joint.position_start() != joint.velocity_start() for joint in joints):
        return None
    touching = {}
    for joint in joints:
        for body in (joint.parent_body(), joint.child_body()):
            touching.setdefault(body.index(), []).append(joint)
    reached, tree, frontier = {plant.world_body().index()}, [], [plant.world_body().index()]
    while frontier:
        inner = frontier.pop(0)
        for joint in touching.get(inner, []):
            reversed_ = joint.child_body().index() == inner
            outer = (joint.parent_body() if reversed_ else joint.child_body()).index()
            if outer in reached:
                continue
            if reversed_ and joint.type_name() != "weld":
                return None
            reached.add(outer)
            tree.append((outer, joint, reversed_))
            frontier.append(outer)
    return tree if len(reached) == plant.num_bodies() else None


@compiled
def _cross(a, b):
    """``a × b`` of 3-tuples."""
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


@compiled
def _add(a, b):
    return (a[0] + b[0], a[1] + b[1], a[2] + b[2])


@compiled
def _sub(a, b):
    return (a[0] - b[0], a[1] - b[1], a[2] - b[2])


@compiled
def _scaled(a, s):
    return (a[0] * s, a[1] * s, a[2] * s)


@compiled
def _vec(row):
    """A 3-tuple of an array's three entries."""
    return (row[0], row[1], row[2])


@compiled
def _apply(R, x):
    """``R x`` of a 3 × 3 array and a 3-tuple."""
    return (R[0, 0] * x[0] + R[0, 1] * x[1] + R[0, 2] * x[2],
            R[1, 0] * x[0] + R[1, 1] * x[1] + R[1, 2] * x[2],
            R[2, 0] * x[0] + R[2, 1] * x[1] + R[2, 2] * x[2])


@compiled
def _times_into(out, A, B):
    """``out = A B`` of 3 × 3 arrays."""
    for i in range(3):
        for j in range(3):
            out[i, j] = A[i, 0] * B[0, j] + A[i, 1] * B[1, j] + A[i, 2] * B[2, j]


@compiled
def _rotation_into(out, axis, angle):
    """``out``: the rotation by ``angle`` about the unit ``axis`` (Rodrigues)."""
    c, s = np.cos(angle), np.sin(angle)
    x, y, z = axis[0], axis[1], axis[2]
    t = 1.0 - c
    out[0, 0], out[0, 1], out[0, 2] = c + x * x * t, x * y * t - z * s, x * z * t + y * s
    out[1, 0], out[1, 1], out[1, 2] = y * x * t + z * s, c + y * y * t, y * z * t - x * s
    out[2, 0], out[2, 1], out[2, 2] = z * x * t - y * s, z * y * t + x * s, c + z * z * t


@compiled
def _point_jacobian_into(J, k, point, tree, axes_W, origins_W):
    """``J = [J_ω; J_v]`` (6, n) of a point fixed on body ``k``, at the 3-tuple ``point`` in world."""
    J[:, :] = 0.0
    j = k
    while j >= 0:
        i = tree[j, 2]
        if i >= 0:
            a = _vec(axes_W[j])
            if tree[j, 1] == REVOLUTE:
                J[0, i], J[1, i], J[2, i] = a
                J[3, i], J[4, i], J[5, i] = _cross(a, _sub(point, _vec(origins_W[j])))
            else:
                J[3, i], J[4, i], J[5, i] = a
        j = tree[j, 0]


@compiled
def _forward(q, v, tree, axis, X_PF, X_MB):
    """Every body's pose, its joint's axis and origin in world, and its angular velocity, and the
    angular and linear (origin's) accelerations at ``v̇ = 0``: the tree's forward pass."""
    count = tree.shape[0]
    R_W = np.empty((count, 3, 3))
    p_W = np.empty((count, 3))
    axes_W = np.empty((count, 3))
    origins_W = np.empty((count, 3))
    omega = np.empty((count, 3))
    alpha = np.empty((count, 3))  # at v̇ = 0
    acc = np.empty((count, 3))  # of each body's origin, at v̇ = 0
    identity = np.eye(3)
    R_WF = np.empty((3, 3))
    R_WM = np.empty((3, 3))
    R_FM = np.empty((3, 3))
    zero = (0.0, 0.0, 0.0)
    for k in range(count):
        P, kind, i = tree[k, 0], tree[k, 1], tree[k, 2]
        if P >= 0:
            R_P, p_P = R_W[P], _vec(p_W[P])
            w_P, al_P, a_P = _vec(omega[P]), _vec(alpha[P]), _vec(acc[P])
        else:
            R_P, p_P, w_P, al_P, a_P = identity, zero, zero, zero, zero
        _times_into(R_WF, R_P, X_PF[k, :3, :3])
        o = _add(p_P, _apply(R_P, X_PF[k, :3, 3]))  # F's origin, a point of P
        rate = v[i] if i >= 0 else 0.0
        p_M = o
        if kind == REVOLUTE:
            _rotation_into(R_FM, axis[k], q[i])
            _times_into(R_WM, R_WF, R_FM)
        else:
            R_WM[:, :] = R_WF
            if kind == PRISMATIC:
                p_M = _add(o, _apply(R_WF, _scaled(_vec(axis[k]), q[i])))
        _times_into(R_W[k], R_WM, X_MB[k, :3, :3])
        p_B = _add(p_M, _apply(R_WM, X_MB[k, :3, 3]))
        p_W[k, 0], p_W[k, 1], p_W[k, 2] = p_B
        a_W = _apply(R_WF, axis[k])
        axes_W[k, 0], axes_W[k, 1], axes_W[k, 2] = a_W
        origins_W[k, 0], origins_W[k, 1], origins_W[k, 2] = o
        r_o = _sub(o, p_P)
        a_o = _add(a_P, _add(_cross(al_P, r_o), _cross(w_P, _cross(w_P, r_o))))
        r = _sub(p_B, o)
        turn = _scaled(a_W, rate)
        if kind == REVOLUTE:  # o is on the axis: a point of P and of B
            w = _add(w_P, turn)
            al = _add(al_P, _cross(w_P, turn))
            a = _add(a_o, _add(_cross(al, r), _cross(w, _cross(w, r))))
        else:  # r turns with P and grows along a_W
            w, al = w_P, al_P
            turning = _add(_cross(al_P, r), _cross(w_P, _cross(w_P, r)))
            a = _add(a_o, _add(turning, _scaled(_cross(w_P, turn), 2.0)))
        omega[k, 0], omega[k, 1], omega[k, 2] = w
        alpha[k, 0], alpha[k, 1], alpha[k, 2] = al
        acc[k, 0], acc[k, 1], acc[k, 2] = a
    return R_W, p_W, axes_W, origins_W, omega, alpha, acc


@compiled
def tree_terms(q, v, tree, axis, X_PF, X_MB, inertial, reflected, task_body, X_BE):
    """The rigid-body terms of a tree at ``q``, ``v`` (see the module docstring).

    ``tree`` (bodies, 3) holds each body's parent (-1: the world), joint type and joint
    coordinate (-1: a weld), parents before children; ``inertial`` (bodies, 16) its mass,
    centre of mass in its frame, central inertia in its frame (row-major) and gravity.

    Returns
    -------
    X_WE : (4, 4) ndarray
        The task frame's pose in world.
    J_E : (6, n) ndarray
        ``[J_ω; J_v]`` of the task point (the plant's ``CalcJacobianSpatialVelocity``, ``kV``).
    bias_E : (6,) ndarray
        ``[α; a]`` of the task frame at ``v̇ = 0`` (``CalcBiasSpatialAcceleration``).
    M : (n, n) ndarray
    Cv : (n,) ndarray
        ``C(q, v) v`` (``CalcBiasTerm``).
    tau_g : (n,) ndarray
        ``τ_g(q)`` (``CalcGravityGeneralizedForces``).
    """
    n = v.size
    count = tree.shape[0]
    R_W, p_W, axes_W, origins_W, omega, alpha, acc = _forward(q, v, tree, axis, X_PF, X_MB)
    M = np.zeros((n, n))
    for i in range(n):
        M[i, i] = reflected[i]
    Cv = np.zeros(n)
    tau_g = np.zeros(n)
    J = np.empty((6, n))
    RI = np.empty((3, 3))
    I_W = np.empty((3, 3))
    for k in range(count):
        m = inertial[k, 0]
        R = R_W[k]
        _times_into(RI, R, inertial[k, 4:13].reshape((3, 3)))
        _times_into(I_W, RI, R.T)
        r_c = _apply(R, inertial[k, 1:4])
        w, al = _vec(omega[k]), _vec(alpha[k])
        a_c = _add(_vec(acc[k]), _add(_cross(al, r_c), _cross(w, _cross(w, r_c))))
        _point_jacobian_into(J, k, _add(_vec(p_W[k]), r_c), tree, axes_W, origins_W)
        force = _scaled(a_c, m)  # of the centre of mass, and the moment about it
        moment = _add(_apply(I_W, al), _cross(w, _apply(I_W, w)))
        weight = _scaled(_vec(inertial[k, 13:16]), m)
        for c in range(n):
            Cv[c] += J[3, c] * force[0] + J[4, c] * force[1] + J[5, c] * force[2]
            Cv[c] += J[0, c] * moment[0] + J[1, c] * moment[1] + J[2, c] * moment[2]
            tau_g[c] += J[3, c] * weight[0] + J[4, c] * weight[1] + J[5, c] * weight[2]
            IJ = _apply(I_W, (J[0, c], J[1, c], J[2, c]))
            for b in range(c, n):
                entry = m * (J[3, c] * J[3, b] + J[4, c] * J[4, b] + J[5, c] * J[5, b])
                entry += J[0, b] * IJ[0] + J[1, b] * IJ[1] + J[2, b] * IJ[2]
                M[c, b] += entry
                if b != c:
                    M[b, c] += entry
    X_WE = np.eye(4)
    J_E = np.zeros((6, n))
    bias_E = np.zeros(6)
    k = task_body
    r_e = _task_frame_into(X_WE, J_E, k, X_BE, R_W, p_W, tree, axes_W, origins_W)
    if k >= 0:
        w, al = _vec(omega[k]), _vec(alpha[k])
        bias_E[0], bias_E[1], bias_E[2] = al
        bias_E[3], bias_E[4], bias_E[5] = _add(_vec(acc[k]), _add(_cross(al, r_e), _cross(w, _cross(w, r_e))))
    return X_WE, J_E, bias_E, M, Cv, tau_g


@compiled
def _task_frame_into(X_WE, J_E, k, X_BE, R_W, p_W, tree, axes_W, origins_W):
    """``X_WE`` (an identity on entry) and ``J_E`` of the task frame, fixed at ``X_BE`` on body
    ``k`` (-1: the world); the task point's offset from the body's origin, in world."""
    if k < 0:
        X_WE[:, :] = X_BE
        J_E[:, :] = 0.0
        return (0.0, 0.0, 0.0)
    R = R_W[k]
    _times_into(X_WE[:3, :3], R, X_BE[:3, :3])
    r_e = _apply(R, X_BE[:3, 3])
    p_E = _add(_vec(p_W[k]), r_e)
    X_WE[0, 3], X_WE[1, 3], X_WE[2, 3] = p_E
    _point_jacobian_into(J_E, k, p_E, tree, axes_W, origins_W)
    return r_e


@compiled
def frame_rows(Q, V, tree, axis, X_PF, X_MB, task_body, X_BE):
    """The task frame's pose in world (rows, 4, 4) and its spatial velocity ``[ω; v]`` (rows, 6)
    at each row of ``Q``, ``V``: the kinematics of a run's steps in one call."""
    rows, n = Q.shape[0], Q.shape[1]
    poses = np.empty((rows, 4, 4))
    twists = np.empty((rows, 6))
    J = np.empty((6, n))
    for row in range(rows):
        poses[row] = np.eye(4)
        R_W, p_W, axes_W, origins_W, _, _, _ = _forward(Q[row], V[row], tree, axis, X_PF, X_MB)
        _task_frame_into(poses[row], J, task_body, X_BE, R_W, p_W, tree, axes_W, origins_W)
        for i in range(6):
            total = 0.0
            for j in range(n):
                total += J[i, j] * V[row, j]
            twists[row, i] = total
    return poses, twists
