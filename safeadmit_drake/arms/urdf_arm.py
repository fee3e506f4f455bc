"""A serial arm from a URDF (:class:`~safeadmit_drake.arms.config.UrdfArm`) as Drake plants.

:class:`UrdfArmModel` checks the configuration against the model once,
then makes as many finalized plants of the arm as the diagram needs (the
simulated plant and each controller's private copy), the task-space model
of the end-effector point, and the initial joint positions: given, or found
with Drake's ``InverseKinematics`` for ξ = ξ_d and polished by Newton steps
on the task residual.
"""

import functools
import logging
import os

import numpy as np
from pydrake.math import RigidTransform
from pydrake.multibody.inverse_kinematics import InverseKinematics
from pydrake.multibody.parsing import Parser
from pydrake.multibody.plant import AddMultibodyPlantSceneGraph, MultibodyPlant
from pydrake.multibody.tree import FixedOffsetFrame, FrameIndex
from pydrake.solvers import Solve
from pydrake.systems.framework import DiagramBuilder

from safeadmit_drake.arms.config import TASK_AXES
from safeadmit_drake.arms.joint_limits import JointLimits
from safeadmit_drake.arms.physical_checks import (
    check_body,
    check_chain,
    check_link,
    check_mass_matrix,
    is_valid_alone,
    off_chain,
    urdf_links,
)
from safeadmit_drake.arms.plant_parts import (
    actuate_every_joint,
    finalize,
    first_line,
    joint_actuators,
    link_bodies,
    plain_joint,
    unlimit_placeholders,
    weld_base,
    weld_groups,
)
from safeadmit_drake.arms.task_inertia import max_force_acceleration
from safeadmit_drake.arms.task_space import TaskSpaceModel
from safeadmit_drake.arms.urdf_files import (
    effort_limits,
    installed_package_folder,
    package_folder,
    quiet_unsupported_tags,
    read_urdf,
    with_drawable_meshes,
    with_inertials,
)
from safeadmit_drake.errors import ScenarioError
from safeadmit_drake.laws.redundancy import rotation_angles
from safeadmit_drake.models import MODELS_FOLDER

TASK_FRAME = "safeadmit_task_point"
"""The frame added at the end-effector point ξ."""


IK_TOLERANCE = 1e-10
"""Largest task-space residual (m) of the initial joint positions."""

_WELDED_SAID = set()
"""The models and joints whose weld off the chain this process has warned of."""


class UrdfArmModel:
    """The plants, task model and initial state of one :class:`UrdfArm` configuration.

    Parameters
    ----------
    config : UrdfArm
    task_size : int
        The number of task axes the scenario's ``desired_position`` gives.

    Raises
    ------
    ScenarioError
        Naming the ``arm.…`` field at fault: a model that cannot be read,
        a package folder that does not exist, an unknown frame or joint, a
        task axis out of range, sizes that do not match the model, or a
        model that fails a physical check (:mod:`~safeadmit_drake.arms.physical_checks`),
        with the link or joint at fault.

    Attributes
    ----------
    off_chain : list of str
        The joints that move off the chain from the base to the end effector, welded at zero
        as ``fixed_joints`` are (a warning names them, once a process).
    lumped : dict
        Link name -> ``(mass, com, inertia)`` put in the file's place, or None (massless):
        for a body of welded links one of which Drake's parser would replace, the body's
        composite on its first link, so that the plant simulates the file's body.
    effort_limits : ndarray
        The effort limit of each joint that moves, in the order of the velocities (inf: none).
    """

    unit = "m"
    sampled = False

    def __init__(self, config, task_size):
        self.config = config
        self.package_folders = {
            name: package_folder(name, spec) for name, spec in config.package_map.items()
        }
        if config.model.startswith("package://"):
            name = config.model[len("package://") :].partition("/")[0]
            if name not in self.package_folders and name != "safeadmit_drake":
                folder = installed_package_folder(name)
                if folder is not None:
                    self.package_folders[name] = folder
        axes = config.task_axes
        if not axes or any(axis not in TASK_AXES for axis in axes) or len(set(axes)) != len(axes):
            raise ScenarioError(
                "arm.task_axes", f"expected distinct axes among {list(TASK_AXES)}, got {axes}"
            )
        if len(axes) != task_size:
            raise ScenarioError(
                "desired_position", f"the arm's task has {len(axes)} axes {axes}, got {task_size} values"
            )
        self.axes = tuple(TASK_AXES.index(axis) for axis in axes)
        sized = ("end_effector_point", "gravity", "task_origin")
        for name, values in ((name, getattr(config, name)) for name in sized):
            if len(values) != 3:
                raise ScenarioError(f"arm.{name}", f"expected 3 values (x, y, z), got {len(values)}")
        twice = sorted({name for name in config.fixed_joints if config.fixed_joints.count(name) > 1})
        if twice:
            raise ScenarioError("arm.fixed_joints", f"names {', '.join(repr(n) for n in twice)} twice")
        root = read_urdf(config.model, self.package_folders)
        self.links = {link.name: link for link in urdf_links(root)} if root is not None else {}
        for link in self.links.values():
            check_link(link)
        self.file_effort_limits = effort_limits(root)
        self.lumped, self.off_chain = {}, []
        plant = self._checked_plant()  # raises on the model, its frames and joints
        said = (config.model, tuple(self.off_chain))
        if self.off_chain and said not in _WELDED_SAID:
            _WELDED_SAID.add(said)
            logging.getLogger(__name__).warning(
                "arm.model: %d joints that move off the chain from the base to the end effector are "
                "welded at zero (name them in arm.fixed_joints to say so): %s",
                len(self.off_chain), ", ".join(self.off_chain),
            )
        self.num_positions = plant.num_positions()
        moving = (plant.get_joint(index) for index in plant.GetJointIndices())
        self.joint_names = [
            joint.name() for joint in sorted(moving, key=lambda joint: joint.position_start())
            if joint.num_positions()
        ]
        for name in ("initial_positions", "initial_guess"):
            values = getattr(config, name)
            if values and len(values) != self.num_positions:
                raise ScenarioError(
                    f"arm.{name}", f"the model has {self.num_positions} joint positions, got {len(values)}"
                )
        self.limits = JointLimits.of_plant(plant)  # the arm's limits, for every check of a run
        self.position_limits = (self.limits.lower, self.limits.upper)
        self.effort_limits = self.limits.effort
        self.link_names = [plant.get_body(index).name() for index in link_bodies(plant)]
        for name in ("mass_scale", "inertia_scale", "length_scale"):
            values = getattr(config.model_error, name)
            if values and len(values) != len(self.link_names):
                raise ScenarioError(
                    f"arm.model_error.{name}",
                    f"expected one factor per link {self.link_names}, got {len(values)}",
                )

    @property
    def redundant(self):
        """Whether the arm has more joints than task axes."""
        return self.num_positions > len(self.axes)

    def add_to(self, plant):
        """Add the arm to ``plant`` (not yet finalized): model, weld, fixed joints, task frame, gravity."""
        cfg = self.config
        parser = Parser(plant)
        packages = parser.package_map()
        packages.Add("safeadmit_drake", str(MODELS_FOLDER))
        for name, folder in self.package_folders.items():
            packages.Add(name, folder)
        try:
            with quiet_unsupported_tags():
                instances = self._add_model(parser, drawn=plant.geometry_source_is_registered())
        except RuntimeError as error:
            raise ScenarioError("arm.model", f"cannot load {cfg.model!r}: {first_line(error)}") from None
        weld_base(plant, _frame(plant, cfg.base_frame, "arm.base_frame"), cfg)
        for name in cfg.fixed_joints:
            if not plant.HasJointNamed(name):
                raise ScenarioError("arm.fixed_joints", f"no joint {name!r} in the model")
        end_effector = _frame(plant, cfg.end_effector_frame, "arm.end_effector_frame")
        joints = [plain_joint(plant.get_joint(index)) for index in plant.GetJointIndices()]
        welded = [*cfg.fixed_joints]
        moving_off = off_chain(joints, end_effector.body().name())
        self.off_chain = [name for name in moving_off if name not in welded]
        welded += self.off_chain
        if welded:
            for constraint in plant.GetConstraintIds():  # a gripper's mimic coupling
                plant.RemoveConstraint(constraint)
        for name in welded:
            joint = plant.GetJointByName(name)
            parent, child = joint.frame_on_parent(), joint.frame_on_child()
            for actuator in plant.GetJointActuatorIndices():
                if plant.get_joint_actuator(actuator).joint().index() == joint.index():
                    plant.RemoveJointActuator(plant.get_joint_actuator(actuator))
            plant.RemoveJoint(joint)
            plant.WeldFrames(parent, child)
        actuate_every_joint(plant, instances, self.file_effort_limits)
        unlimit_placeholders(plant, instances)
        plant.AddFrame(
            FixedOffsetFrame(TASK_FRAME, end_effector, RigidTransform(np.asarray(cfg.end_effector_point)))
        )
        plant.mutable_gravity_field().set_gravity_vector(np.asarray(cfg.gravity, dtype=float))
        return instances

    def check_drawable(self):
        """Add the arm to a plant registered with a SceneGraph, as a Meshcat view does.

        Raises
        ------
        ScenarioError
            As :meth:`add_to`: naming ``arm.model`` when its geometry cannot be loaded there
            (an ``.stl`` file that is not an STL mesh, a mesh SceneGraph refuses).
        """
        builder = DiagramBuilder()  # owns the plant and the SceneGraph
        plant, _ = AddMultibodyPlantSceneGraph(builder, 0.0)
        self.add_to(plant)

    def _add_model(self, parser, drawn):
        """The model instances ``parser`` adds from ``arm.model``.

        For a plant registered with a SceneGraph (``drawn``: a Meshcat view's) the model's
        ``.stl`` meshes, which SceneGraph and Meshcat do not read, are replaced by OBJ files of
        the same triangles (:func:`~safeadmit_drake.arms.urdf_files.with_drawable_meshes`);
        the plant's bodies, joints and inertias are the file's, as without a SceneGraph.
        The links of :attr:`lumped` get its inertias in place of the file's.
        """
        model = self.config.model
        if drawn or self.lumped:
            path = parser.package_map().ResolveUrl(model) if model.startswith("package://") else model
            try:
                with open(path, encoding="utf-8") as file:
                    text = file.read()
            except (OSError, UnicodeDecodeError):
                text = None  # the parser below says why
            if text is not None:
                folder = os.path.dirname(os.path.abspath(path))
                if self.lumped:
                    text = with_inertials(text, self.lumped)
                text, converted = with_drawable_meshes(text, folder, parser.package_map(), convert=drawn)
                if converted or self.lumped:
                    return parser.AddModelsFromString(text, "urdf")
        if model.startswith("package://"):
            return parser.AddModelsFromUrl(model)
        return parser.AddModels(model)

    def _checked_plant(self):
        """:meth:`make_plant`, with the chain and bodies checked before ``Finalize``, the actuators
        and the mass matrix after."""
        plant = MultibodyPlant(0.0)
        instances = self.add_to(plant)
        joints = [plant.get_joint(index) for index in plant.GetJointIndices()]
        bodies = [plant.get_body(i).name() for instance in instances for i in plant.GetBodyIndices(instance)]
        end_effector = plant.GetFrameByName(TASK_FRAME).body().name()
        check_chain(
            [plain_joint(joint) for joint in joints], bodies, end_effector, self.config.fixed_joints
        )
        self.lumped = self._checked_bodies(plant)
        if self.lumped:
            plant = MultibodyPlant(0.0)
            self.add_to(plant)
            joints = [plant.get_joint(index) for index in plant.GetJointIndices()]
        finalize(plant)
        joint_actuators(plant)  # raises on a joint with no actuator, or two
        moving = sorted((j for j in joints if j.num_velocities()), key=lambda j: j.velocity_start())
        diagonal = np.diag(plant.CalcMassMatrix(plant.CreateDefaultContext()))
        check_mass_matrix(diagonal, [plain_joint(joint) for joint in moving])
        return plant

    def _checked_bodies(self, plant):
        """:func:`check_body` of each body that moves (links welded together); :attr:`lumped`."""
        lumped = {}
        for group in weld_groups(plant):
            if not all(name in self.links for name, _ in group):
                continue  # not the file's links: nothing to check them on
            members = [(self.links[name], X_RB) for name, X_RB in group]
            mass, com, inertia = check_body(members)
            if not all(is_valid_alone(link) for link, _ in members):
                lumped.update({link.name: None for link, _ in members[1:]})
                lumped[members[0][0].name] = (mass, com, inertia)
        return lumped

    def make_plant(self):
        """A finalized continuous ``MultibodyPlant`` of the arm alone."""
        plant = MultibodyPlant(0.0)
        self.add_to(plant)
        finalize(plant)
        return plant

    def task_model(self, initial_positions=None, plant=None):
        """The :class:`TaskSpaceModel` of ξ on a private plant (a new one unless given).

        A redundant arm holds ``initial_positions`` in the null space of its
        task, with the configuration's posture gains.
        """
        cfg = self.config
        return TaskSpaceModel(
            plant or self.make_plant(),
            TASK_FRAME,
            self.axes,
            nominal_posture=initial_positions if self.redundant else None,
            posture_stiffness=cfg.posture_stiffness,
            posture_damping=cfg.posture_damping,
            model_error=cfg.model_error,
        )

    def with_actual_task_state(self, step_signals, desired_position):
        """The run's per-step signals, ``task_state`` the simulated arm's ``E = [ξ - ξ_d; ξ̇]``.

        The controllers log their model's ``task_state``. When that model
        differs from the simulated arm (:class:`~safeadmit_drake.arms.config.ModelError`),
        it is kept as ``model_task_state`` and ``task_state`` is computed from
        the simulated plant's ``plant_state``, so every figure is the real arm's.
        """
        if self.config.model_error.is_exact():
            return step_signals
        poses, velocities = self._kinematics.frame_rows(step_signals["plant_state"])
        axes, xi_d = list(self.axes), np.asarray(desired_position, dtype=float)
        actual = np.hstack([poses[:, axes, 3] - xi_d, velocities[:, axes]])
        return {**step_signals, "model_task_state": step_signals["task_state"], "task_state": actual}

    def initial_positions(self, desired_position):
        """Joint positions at rest with ξ = ξ_d: ``arm.initial_positions``, or solved by IK.

        Raises
        ------
        ScenarioError
            Naming ``desired_position`` when the point is out of the arm's
            reach, or ``arm.initial_positions`` when those do not put ξ at ξ_d.
        """
        cfg = self.config
        model = self._kinematics
        plant = model.plant
        xi_d = np.asarray(desired_position, dtype=float)
        if cfg.initial_positions:
            q = np.asarray(cfg.initial_positions, dtype=float)
            error = np.max(np.abs(model.evaluate(np.r_[q, np.zeros_like(q)]).position - xi_d))
            if error > 1e-6:
                raise ScenarioError(
                    "arm.initial_positions", f"put ξ {error:.3g} m away from desired_position {xi_d.tolist()}"
                )
            return q
        q = self._solve_inverse_kinematics(plant, xi_d)
        for _ in range(20):  # Newton steps on the task residual: IK solvers stop near 1e-6
            state = model.evaluate(np.r_[q, np.zeros_like(q)])
            residual = xi_d - state.position
            if np.max(np.abs(residual)) < 1e-14:
                break
            q = q + np.linalg.pinv(state.jacobian) @ residual
        error = np.max(np.abs(model.evaluate(np.r_[q, np.zeros_like(q)]).position - xi_d))
        lower, upper = self.position_limits
        if error > IK_TOLERANCE or np.any(q < lower - 1e-9) or np.any(q > upper + 1e-9):
            raise ScenarioError(
                "desired_position",
                f"{xi_d.tolist()} is out of the arm's reach: InverseKinematics ends {error:.3g} m away "
                "or outside the joint limits",
            )
        return q

    def figures(self, step_signals):
        """The arm's own figures of a run, from the per-step ``plant_state`` and ``actuation``.

        ``orientation_drift``: the largest angle (rad) of ``R(t) R(0)ᵀ``, the
        end-effector frame's rotation from its initial orientation;
        ``joint_limit_margin``: the smallest distance (rad or m) of a joint
        position to its URDF limit, null when no joint has a limit;
        ``torque_limit_margin`` and ``torque_limit_fraction``: the smallest
        ``τ̄_i - |τ_i|`` (N m) and the largest ``|τ_i| / τ̄_i`` over the joints
        with an effort limit, null when none has (:meth:`JointLimits.figures`);
        ``disturbance_acceleration``, where the run has a ``disturbance``: the largest
        ``‖J M⁻¹ Jᵀ d‖∞`` (m/s², :func:`~safeadmit_drake.arms.task_inertia.max_force_acceleration`),
        the disturbance as the tracking error sees it, to hold against the design's ``D``.
        """
        x, tau = step_signals["plant_state"], step_signals["actuation"]
        q = x[:, : self.num_positions]
        model = self._kinematics
        rotations = model.frame_rows(x)[0][:, :3, :3]
        drift = float(np.max(rotation_angles(rotations, rotations[0])))
        figures = {"orientation_drift": drift, **self.limits.figures(q, tau)}
        if "disturbance" in step_signals:
            disturbance = step_signals["disturbance"]
            figures["disturbance_acceleration"] = max_force_acceleration(model, x, disturbance)
        return figures

    def limit_breaches(self, step_time, step_signals):
        """The first step end at which the run passed an effort limit, and a position limit
        (:meth:`JointLimits.breaches`): a list of up to two
        :class:`~safeadmit_drake.arms.joint_limits.LimitBreach`."""
        q = step_signals["plant_state"][:, : self.num_positions]
        return self.limits.breaches(step_time, q, step_signals["actuation"])

    def state_at(self, position, velocity):
        """Plant state ``[q; v]`` with ξ at ``position`` moving at ``velocity`` (``v = J⁺ ξ̇``).

        ``q`` is found as :meth:`initial_positions` finds it for ξ_d.
        """
        q = self.initial_positions(position)
        model = self._kinematics
        jacobian = model.evaluate(np.r_[q, np.zeros_like(q)]).jacobian
        return np.r_[q, np.linalg.pinv(jacobian) @ np.asarray(velocity, dtype=float)]

    @functools.cached_property
    def _kinematics(self):
        """A :class:`TaskSpaceModel` of the simulated arm for kinematics alone (no posture term),
        on a plant of its own made once: the initial state's, the actual task state's and the
        figures' of every run of this arm."""
        zeros = np.zeros(self.num_positions)
        return TaskSpaceModel(self.make_plant(), TASK_FRAME, self.axes, zeros, 0.0, 0.0)

    def _solve_inverse_kinematics(self, plant, xi_d):
        ik = InverseKinematics(plant)
        lower, upper = np.full(3, -np.inf), np.full(3, np.inf)
        lower[list(self.axes)] = xi_d
        upper[list(self.axes)] = xi_d
        frame = plant.GetFrameByName(TASK_FRAME)
        ik.AddPositionConstraint(frame, np.zeros(3), plant.world_frame(), lower, upper)
        guess = np.asarray(self.config.initial_guess or np.zeros(plant.num_positions()), dtype=float)
        ik.get_mutable_prog().AddQuadraticErrorCost(np.eye(guess.size), guess, ik.q())
        result = Solve(ik.prog(), guess)
        if not result.is_success():
            raise ScenarioError(
                "desired_position",
                f"{xi_d.tolist()} is out of the arm's reach: InverseKinematics fails "
                f"({result.get_solver_id().name()}: {result.get_solution_result()})",
            )
        return result.GetSolution(ik.q())


def _frame(plant, name, field):
    if not plant.HasFrameNamed(name):
        names = {plant.get_frame(FrameIndex(i)).name() for i in range(plant.num_frames())}
        names = sorted(names - {"world", "", TASK_FRAME})
        raise ScenarioError(field, f"no frame {name!r} in the model; it has {names}")
    return plant.GetFrameByName(name)
