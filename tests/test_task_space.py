import numpy as np
import pytest
from pydrake.math import RigidTransform, RollPitchYaw
from pydrake.multibody.math import SpatialForce
from pydrake.multibody.parsing import Parser
from pydrake.multibody.plant import ExternallyAppliedSpatialForce, MultibodyPlant
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import BasicVector, DiagramBuilder, LeafSystem

from safeadmit_drake.arms import UrdfArm, UrdfArmModel
from safeadmit_drake.arms.task_space import TaskSpaceModel
from safeadmit_drake.laws.redundancy import (
    RELATIVE_SINGULAR_TOLERANCE,
    dynamically_consistent_inverse,
    null_space_projector,
)
from safeadmit_drake.models import MODELS_FOLDER

TWO_LINK = UrdfArmModel(UrdfArm(initial_guess=[0.0, 1.0]), 2)  # elbow up
"""The two-link arm of the simulation study, from its URDF."""

LINK_LENGTHS = (0.3, 0.3)
"""``l1, l2`` of the simulation study (m), for the closed forms."""


def test_computed_torque_linearises_to_xi_ddot_equals_u():
    """eq.controlinput: with τ applied and f_ext acting, the tip accelerates at u."""
    plant = TWO_LINK.make_plant()
    model = TaskSpaceModel(plant)
    rng = np.random.default_rng(5)
    for _ in range(50):
        q = np.array([rng.uniform(-1, 1), rng.uniform(0.5, 2.5)])
        v = rng.uniform(-1, 1, 2)
        u, f = rng.normal(size=(2, 2))
        state = model.evaluate(np.r_[q, v])
        tau = TaskSpaceModel.computed_torque(state, u, f)
        # Plant: M q̈ + C q̇ = τ + Jᵀ f.
        qdd = np.linalg.solve(state.mass_matrix, tau + state.jacobian.T @ f - state.bias_force)
        np.testing.assert_allclose(state.jacobian @ qdd + state.bias_acceleration, u, atol=1e-10)


def test_task_velocity_is_the_jacobian_times_joint_velocity():
    plant = TWO_LINK.make_plant()
    model = TaskSpaceModel(plant)
    q, v, h = np.array([0.3, 1.2]), np.array([0.4, -0.7]), 1e-7
    now = model.evaluate(np.r_[q, v])
    later = model.evaluate(np.r_[q + h * v, v])
    # A forward difference: truncation ½ h |ξ̈| ≈ 1e-7, rounding ε|ξ|/h ≈ 1e-9.
    np.testing.assert_allclose(now.velocity, (later.position - now.position) / h, atol=1e-6)


def _craig_two_link_torque(q, v, u, f, masses=(1.5, 1.0), lengths=LINK_LENGTHS):
    """eq.controlinput for the two-link arm in closed form (Craig 1987, point masses at the tips)."""
    (m1, m2), (l1, l2) = masses, lengths
    s1, c1, s2, c2 = np.sin(q[0]), np.cos(q[0]), np.sin(q[1]), np.cos(q[1])
    s12, c12 = np.sin(q[0] + q[1]), np.cos(q[0] + q[1])
    M = np.array(
        [
            [l2**2 * m2 + 2 * l1 * l2 * m2 * c2 + l1**2 * (m1 + m2), l2**2 * m2 + l1 * l2 * m2 * c2],
            [l2**2 * m2 + l1 * l2 * m2 * c2, l2**2 * m2],
        ]
    )
    h = m2 * l1 * l2 * s2 * np.array([-(v[1] ** 2) - 2 * v[0] * v[1], v[0] ** 2])
    J = np.array([[-l1 * s1 - l2 * s12, -l2 * s12], [l1 * c1 + l2 * c12, l2 * c12]])
    w12 = v[0] + v[1]
    Jdot_v = -np.array([l1 * c1 * v[0] ** 2 + l2 * c12 * w12**2, l1 * s1 * v[0] ** 2 + l2 * s12 * w12**2])
    return M @ np.linalg.solve(J, u - Jdot_v) + h - J.T @ f


def test_two_link_torque_is_the_cramer_formula_bit_for_bit_and_the_closed_form():
    """n = m: no null-space term, the 2 × 2 Cramer path unchanged, posture arguments ignored."""
    plant = TWO_LINK.make_plant()
    plain = TaskSpaceModel(plant)
    with_posture = TaskSpaceModel(plant, nominal_posture=[0.1, 0.2], posture_stiffness=99.0)
    rng = np.random.default_rng(11)
    for _ in range(200):
        x = np.r_[rng.uniform(-2, 2), rng.uniform(0.3, 2.8), rng.uniform(-2, 2, 2)]
        u, f = rng.normal(size=(2, 2))
        state = plain.evaluate(x)
        assert state.posture_acceleration is None
        assert with_posture.evaluate(x).posture_acceleration is None
        (a, c), (d, e) = state.jacobian
        b = u - state.bias_acceleration
        det = a * e - c * d
        vdot = np.array([(e * b[0] - c * b[1]) / det, (a * b[1] - d * b[0]) / det])
        expected = state.mass_matrix @ vdot + state.bias_force - state.jacobian.T @ f
        tau = TaskSpaceModel.computed_torque(state, u, f)
        np.testing.assert_array_equal(tau, expected)
        np.testing.assert_array_equal(TaskSpaceModel.computed_torque(with_posture.evaluate(x), u, f), tau)
        np.testing.assert_allclose(tau, _craig_two_link_torque(x[:2], x[2:], u, f), rtol=1e-12, atol=1e-12)


@pytest.mark.parametrize("q2, singular", [(0.0, True), (0.005, True), (0.05, False), (2.4, False)])
def test_two_link_near_a_straight_elbow_is_a_singular_configuration(q2, singular):
    # σ_min(J) ≈ l1 l2 |sin q2| / |J|_F: about 0.14 q2 near q2 = 0, against the tolerance 1e-3.
    model = TaskSpaceModel(TWO_LINK.make_plant())
    state = model.evaluate(np.array([0.4, q2, 0.0, 0.0]))
    if singular:
        with pytest.raises(np.linalg.LinAlgError, match="singular configuration: smallest singular value"):
            TaskSpaceModel.computed_torque(state, np.ones(2), np.zeros(2))
    else:
        assert np.all(np.isfinite(TaskSpaceModel.computed_torque(state, np.ones(2), np.zeros(2))))


def _chain_urdf(joint_axes, offsets):
    """A serial arm: joint i about ``joint_axes[i]`` at ``offsets[i]`` from the previous link.

    Each link is a rod of 1 kg with rotational inertia, reaching to the next
    joint; the last one carries the ``end_effector`` frame at ``offsets[-1]``.
    """
    links, joints = ['<link name="base"/>'], []
    for i, axis in enumerate(joint_axes):
        nxt = np.asarray(offsets[i + 1], dtype=float)
        com = " ".join(f"{c:g}" for c in 0.5 * nxt)
        links.append(
            f'<link name="link{i}"><inertial><origin xyz="{com}"/><mass value="{1.0 - 0.15 * i:g}"/>'
            f'<inertia ixx="0.01" ixy="0.001" ixz="0" iyy="0.012" iyz="0" izz="0.008"/></inertial></link>'
        )
        parent = "base" if i == 0 else f"link{i - 1}"
        xyz = " ".join(f"{c:g}" for c in offsets[i])
        ax = " ".join(f"{c:g}" for c in axis)
        joints.append(
            f'<joint name="joint{i}" type="revolute"><parent link="{parent}"/><child link="link{i}"/>'
            f'<origin xyz="{xyz}"/><axis xyz="{ax}"/><limit lower="-3" upper="3" effort="100"/></joint>'
            f'<transmission type="SimpleTransmission" name="t{i}"><actuator name="motor{i}"/>'
            f'<joint name="joint{i}"/><mechanicalReduction>1</mechanicalReduction></transmission>'
        )
    links.append('<link name="end_effector"/>')
    xyz = " ".join(f"{c:g}" for c in offsets[-1])
    joints.append(
        f'<joint name="end_effector_joint" type="fixed"><parent link="link{len(joint_axes) - 1}"/>'
        f'<child link="end_effector"/><origin xyz="{xyz}"/></joint>'
    )
    return '<?xml version="1.0"?><robot name="chain">' + "".join(links + joints) + "</robot>"


# Planar 3R in the vertical x-z plane (joints about y, gravity along -z), 2-D task (x, z).
PLANAR_3R = dict(
    joint_axes=[(0, 1, 0)] * 3,
    offsets=[(0, 0, 0), (0.3, 0, 0), (0.25, 0, 0), (0.2, 0, 0)],
    axes=(0, 2),
)
# Spatial 4R (base yaw, three pitch joints), 3-D task.
SPATIAL_4R = dict(
    joint_axes=[(0, 0, 1), (0, 1, 0), (0, 1, 0), (0, 1, 0)],
    offsets=[(0, 0, 0.1), (0, 0, 0.3), (0.3, 0, 0), (0.25, 0, 0), (0.15, 0, 0.02)],
    axes=(0, 1, 2),
)


def _redundant_plant(arm):
    plant = MultibodyPlant(0.0)
    (instance,) = Parser(plant).AddModelsFromString(_chain_urdf(arm["joint_axes"], arm["offsets"]), "urdf")
    plant.WeldFrames(plant.world_frame(), plant.GetFrameByName("base", instance))
    plant.Finalize()
    assert np.linalg.norm(plant.gravity_field().gravity_vector()) > 9.0
    return plant


@pytest.mark.parametrize("arm", [PLANAR_3R, SPATIAL_4R], ids=["planar3R", "spatial4R"])
def test_redundant_computed_torque_gives_the_commanded_task_acceleration(arm):
    """Through Drake's forward dynamics (gravity on, f_ext applied at the tip), ξ̈ = u."""
    plant = _redundant_plant(arm)
    n, axes = plant.num_velocities(), np.asarray(arm["axes"])
    m = len(axes)
    rng = np.random.default_rng(n)
    q_nom = rng.uniform(-1, 1, n) + np.r_[0.0, 0.6 * np.ones(n - 1)]
    model = TaskSpaceModel(plant, axes=axes, nominal_posture=q_nom)
    ctx = plant.CreateDefaultContext()
    ee_body = plant.GetBodyByName("end_effector")
    derivatives = plant.AllocateTimeDerivatives()
    refused = 0
    for _ in range(30):
        x = np.r_[q_nom + rng.uniform(-0.5, 0.5, n), rng.uniform(-1, 1, n)]
        u, f = rng.normal(size=(2, m)) * [[3.0], [5.0]]
        state = model.evaluate(x)
        assert state.jacobian.shape == (m, n)
        values = np.linalg.svd(state.jacobian, compute_uv=False)
        if values[-1] < RELATIVE_SINGULAR_TOLERANCE * values[0]:  # near a singularity: refused
            with pytest.raises(np.linalg.LinAlgError, match="singular configuration"):
                TaskSpaceModel.computed_torque(state, u, f)
            refused += 1
            continue
        tau = TaskSpaceModel.computed_torque(state, u, f)

        plant.SetPositionsAndVelocities(ctx, x)
        plant.get_actuation_input_port().FixValue(ctx, tau)
        force = ExternallyAppliedSpatialForce()
        force.body_index = ee_body.index()
        force.p_BoBq_B = np.zeros(3)
        f3 = np.zeros(3)
        f3[axes] = f
        force.F_Bq_W = SpatialForce(np.zeros(3), f3)
        plant.get_applied_spatial_force_input_port().FixValue(ctx, [force])
        plant.CalcTimeDerivatives(ctx, derivatives)
        vdot = derivatives.get_vector().CopyToVector()[n:]

        np.testing.assert_allclose(state.jacobian @ vdot + state.bias_acceleration, u, rtol=0, atol=1e-9)
        # The posture term is active: vdot's null-space part is N v̇₀, not zero.
        J_bar = dynamically_consistent_inverse(state.jacobian, state.mass_matrix)
        N = null_space_projector(state.jacobian, J_bar)
        np.testing.assert_allclose(N @ vdot, N @ state.posture_acceleration, atol=1e-9)
        assert np.linalg.norm(N @ state.posture_acceleration) > 1e-2
    assert refused < 5


class _HoldController(LeafSystem):
    """τ of eq.controlinput for u = -K (ξ - ξ_d) - D ξ̇, f_ext = 0."""

    def __init__(self, model, xi_d, stiffness=100.0, damping=20.0):
        super().__init__()
        self._model, self._xi_d, self._k, self._d = model, xi_d, stiffness, damping
        nx = model.plant.num_multibody_states()
        self._x = self.DeclareVectorInputPort("x", BasicVector(nx))
        self.DeclareVectorOutputPort("tau", BasicVector(model.plant.num_velocities()), self._calc)

    def _calc(self, context, output):
        state = self._model.evaluate(self._x.Eval(context))
        u = -self._k * (state.position - self._xi_d) - self._d * state.velocity
        output.SetFromVector(TaskSpaceModel.computed_torque(state, u, np.zeros_like(u)))


def test_posture_term_moves_the_arm_in_the_null_space_while_the_tip_holds():
    """Closed loop (gravity on): the tip stays at ξ_d, the self-motion settles at N (q - q_nom) = 0."""
    plant = _redundant_plant(PLANAR_3R)
    q0 = np.array([0.3, 0.8, 0.9])
    q_nom = q0 + np.array([0.3, -0.2, 0.25])
    model = TaskSpaceModel(plant, axes=PLANAR_3R["axes"], nominal_posture=q_nom)
    xi_d = model.evaluate(np.r_[q0, np.zeros(3)]).position
    R0 = model.orientation(q0)

    builder = DiagramBuilder()
    builder.AddSystem(plant)
    controller = builder.AddSystem(_HoldController(model, xi_d))
    builder.Connect(plant.get_state_output_port(), controller.get_input_port())
    builder.Connect(controller.get_output_port(), plant.get_actuation_input_port())
    diagram = builder.Build()
    simulator = Simulator(diagram)
    plant_context = plant.GetMyContextFromRoot(simulator.get_mutable_context())
    plant.SetPositions(plant_context, q0)
    simulator.get_mutable_integrator().set_target_accuracy(1e-8)
    tip_error = 0.0
    for t in np.linspace(0.1, 3.0, 30):
        simulator.AdvanceTo(t)
        x = plant.GetPositionsAndVelocities(plant_context)
        tip_error = max(tip_error, np.abs(model.evaluate(x).position - xi_d).max())
    q, v = x[:3], x[3:]
    state = model.evaluate(x)
    N = null_space_projector(
        state.jacobian, dynamically_consistent_inverse(state.jacobian, state.mass_matrix)
    )
    assert tip_error < 1e-6  # exact in the ODE; integration at accuracy 1e-8 leaves 5.9e-11
    assert np.linalg.norm(q - q0) > 0.05  # the arm did move along its self-motion
    assert np.linalg.norm(N @ (q - q_nom)) < 1e-3 * np.linalg.norm(q_nom - q0)
    assert np.linalg.norm(v) < 1e-3
    # Planar arm: the tip frame's rotation is about y by Σ q, so the drift is |Σ (q - q0)|.
    drift = TaskSpaceModel.orientation_drift(model.orientation(q), R0)
    assert drift == pytest.approx(abs(np.sum(q - q0)), abs=1e-12)
    assert drift > 0.01


def test_orientation_is_the_frame_rotation_in_world():
    plant = _redundant_plant(SPATIAL_4R)
    model = TaskSpaceModel(plant, axes=(0, 1, 2), nominal_posture=np.zeros(4))
    q = np.array([0.4, -0.3, 0.7, 0.2])
    R = model.orientation(q)
    expected = RollPitchYaw(0.0, q[1] + q[2] + q[3], q[0]).ToRotationMatrix()
    np.testing.assert_allclose(R.matrix(), expected.matrix(), atol=1e-12)
    R0 = model.orientation(np.zeros(4))
    assert TaskSpaceModel.orientation_drift(R, R0) == pytest.approx(
        RigidTransform(R.multiply(R0.inverse())).rotation().ToAngleAxis().angle(), abs=1e-12
    )
    assert TaskSpaceModel.orientation_drift(R, R) == 0.0
    # Accurate for tiny and near-π angles: the rounding of R R₀ᵀ, a few times 1e-16, against the angle
    # 1e-9 is about 1e-7 relative (measured ≤ 7.2e-8 over 2000 random R).
    small = RollPitchYaw(0, 0, 1e-9).ToRotationMatrix()
    assert TaskSpaceModel.orientation_drift(small.multiply(R), R) == pytest.approx(1e-9, rel=1e-6)
    big = RollPitchYaw(0, 0, np.pi - 1e-7).ToRotationMatrix()
    assert TaskSpaceModel.orientation_drift(big, np.eye(3)) == pytest.approx(np.pi - 1e-7, abs=1e-9)


def test_redundant_arm_needs_a_nominal_posture():
    plant = _redundant_plant(PLANAR_3R)
    with pytest.raises(ValueError, match="nominal_posture"):
        TaskSpaceModel(plant, axes=(0, 2))
    with pytest.raises(ValueError, match="shape"):
        TaskSpaceModel(plant, axes=(0, 2), nominal_posture=np.zeros(2))


def test_redundant_singular_configuration_raises():
    """Planar 3R stretched out along x: J loses rank, no damping, a clear error."""
    plant = _redundant_plant(PLANAR_3R)
    model = TaskSpaceModel(plant, axes=(0, 2), nominal_posture=np.zeros(3))
    state = model.evaluate(np.zeros(6))
    with pytest.raises(
        np.linalg.LinAlgError, match="singular configuration: smallest singular value of J is"
    ):
        TaskSpaceModel.computed_torque(state, np.ones(2), np.zeros(2))


def test_a_state_evaluated_again_returns_its_kept_terms_and_a_new_state_its_own():
    model = TaskSpaceModel(TWO_LINK.make_plant())
    x1, x2 = np.array([0.3, 1.2, 0.4, -0.7]), np.array([0.5, 1.0, -0.1, 0.2])
    first = model.evaluate(x1)
    assert model.evaluate(x1.copy()) is first  # equal values, another array: still kept
    second = model.evaluate(x2)
    fresh = TaskSpaceModel(TWO_LINK.make_plant()).evaluate(x2)
    np.testing.assert_array_equal(second.position, fresh.position)
    np.testing.assert_array_equal(second.mass_matrix, fresh.mass_matrix)
    again = model.evaluate(x1)
    assert again is not first
    np.testing.assert_array_equal(again.jacobian, first.jacobian)
    np.testing.assert_array_equal(again.bias_force, first.bias_force)


@pytest.mark.parametrize("task_axes", [["x", "y", "z"], ["x", "z"]])
def test_the_joints_damping_is_in_the_computed_torque(tmp_path, task_axes):
    """A URDF with joint damping: the plant's own dynamics under τ give ξ̈ = u (square and redundant).

    Without ``D v`` in the model the plant's damping ``-D v`` would leave ``J M⁻¹ D v`` of task
    acceleration, here up to 8 m/s² (D = 2 N m s/rad, |v| up to 1 rad/s).
    """
    text = (MODELS_FOLDER / "spatial_3dof_arm.urdf").read_text()
    damped = tmp_path / "damped_arm.urdf"
    damped.write_text(text.replace('velocity="3"/>', 'velocity="3"/>\n    <dynamics damping="2.0"/>'))
    arm = UrdfArmModel(
        UrdfArm(model=str(damped), end_effector_frame="tool", task_axes=task_axes,
                task_origin=[0.35, 0.0, 0.25], gravity=[0.0, 0.0, -9.81], initial_guess=[0.0, 0.6, -1.2]),
        len(task_axes),
    )
    q0 = arm.initial_positions(np.zeros(len(task_axes)))
    model = arm.task_model(q0)
    np.testing.assert_array_equal(model.joint_damping(), [2.0, 2.0, 2.0])
    plant = arm.make_plant()
    context = plant.CreateDefaultContext()
    rng = np.random.default_rng(8)
    for _ in range(20):
        x = np.r_[q0 + rng.uniform(-0.2, 0.2, 3), rng.uniform(-1, 1, 3)]
        u, f = rng.normal(size=(2, len(task_axes)))
        state = model.evaluate(x)
        tau = TaskSpaceModel.computed_torque(state, u, np.zeros(len(task_axes)))
        plant.SetPositionsAndVelocities(context, x)
        plant.get_actuation_input_port().FixValue(context, tau)
        vdot = plant.EvalTimeDerivatives(context).CopyToVector()[3:]
        np.testing.assert_allclose(state.jacobian @ vdot + state.bias_acceleration, u, atol=1e-9)
