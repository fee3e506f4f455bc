"""Meshcat view of an arm and its safe box, live or recorded to HTML.

The view holds Drake's ``MeshcatVisualizer`` of the arm's illustration
geometry (its collision geometry when it has none) and a
:class:`SafeBoxDrawer` that draws the box of the task space ``ξ`` (one to
three world axes; the world origin is the task origin, the box's centre):

* ``/safe_box``: a frame at the centre of the box. Along a task axis it is
  at the origin; along a world axis that is not a task axis the box has no
  extent, and the frame sits at the task point's coordinate at the initial
  posture (for the planar view, lifted by :data:`PLANE_HEIGHT` so that the
  outlines show over the links). So a two-axis box is a square in the
  plane of its axes through the initial task point, and a one-axis box a
  segment through it. Below, positions are relative to this frame.
* ``/safe_box/bound``: the wireframe of the box ``|ξ_i| < k_ci(t)`` (12
  edges for three axes, 4 for two, 1 for one), a unit box whose ``scale``
  property is set to ``k_c(t)`` along the task axes at every publish and
  recorded into the animation, so the static HTML replays the bound;
* ``/safe_box/reference_limit``: the shrunken box ``k_c(t) - D̄`` that holds
  the reference, likewise (only for controllers with an envelope);
* ``/safe_box/smallest`` and ``/safe_box/largest``: fixed wireframes of the
  smallest and largest box over all time (only when the bound varies);
* ``/safe_box/desired`` and ``/safe_box/reference``: markers at ``ξ_d`` and
  at the reference ``ξ_r(t)`` (the latter when the controller has one);
* ``/safe_box/stiff/<axis>`` (for a controller with a ``mode`` output, one
  per task axis named ``x``, ``y`` or ``z``): the two walls of the bound
  across that axis as translucent slabs, scaled with the bound, whose
  ``visible`` property is the axis's mode being stiff (2). Visibility, unlike
  a colour change, is kept in the exported animation, so the static HTML
  shows when each axis is stiff.

A planar arm (task axes x and y, every joint turning about z or sliding in
the plane) is seen from above in Meshcat's 2-D render mode; any other arm
with a perspective camera looking at the box.

A run with a view records itself and publishes the animation to Meshcat;
:func:`save_static_html` saves that as one self-contained HTML file.
"""

import dataclasses
import itertools
import os
import pathlib

import numpy as np
from pydrake.geometry import (
    Box,
    CollisionFilterDeclaration,
    Meshcat,
    MeshcatParams,
    MeshcatVisualizer,
    MeshcatVisualizerParams,
    Rgba,
    Role,
    Sphere,
)
from pydrake.math import RigidTransform, RotationMatrix
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import BodyIndex, ModelInstanceIndex, PrismaticJoint, RevoluteJoint
from pydrake.systems.framework import LeafSystem

from safeadmit_drake.arms.config import TASK_AXES
from safeadmit_drake.arms.urdf_arm import TASK_FRAME
from safeadmit_drake.errors import ScenarioError
from safeadmit_drake.laws.box_bound import BoxBound
from safeadmit_drake.results_folder import atomic_write_text, check_own

PUBLISH_PERIOD = 0.04
"""Seconds between drawn frames (25 frames per second of simulated time)."""

PLANE_HEIGHT = 0.02
"""Lift (m) of the planar view's outlines above the arm's plane, so they show over the links."""

PLANAR_VIEW_HALF_WIDTH = 0.7
"""Half-width (m) of the planar view's square window around the task origin."""

STIFF_MODE = 2
"""The value of a ``mode`` entry whose axis is stiff."""

WALL_THICKNESS = 0.02
"""Thickness of a stiff wall across its axis, as a fraction of the bound (the slab scales with it)."""

WALL_DEPTH = 0.01
"""Extent (m) of a stiff wall along a world axis that is not a task axis."""

BOUND_COLOR = Rgba(0.85, 0.1, 0.1, 1.0)
REFERENCE_LIMIT_COLOR = Rgba(0.95, 0.6, 0.1, 1.0)
EXTREME_COLOR = Rgba(0.5, 0.5, 0.5, 0.6)
DESIRED_COLOR = Rgba(0.1, 0.6, 0.1, 1.0)
REFERENCE_COLOR = Rgba(0.1, 0.3, 0.9, 1.0)
STIFF_COLOR = Rgba(0.6, 0.1, 0.8, 0.45)

ROOT = "/safe_box"
"""Meshcat path of the drawer's frame; every object it draws is below it."""


def start_meshcat():
    """A Meshcat server on this machine's loopback interface (port 7000 or the next free one)."""
    return Meshcat(MeshcatParams(host="localhost"))


def require_drawable(scenario):
    """Raise unless the view can draw the scenario's arm.

    The view draws the box along world axes, on the geometry of an arm in
    a SceneGraph: an arm whose configuration has ``task_axes`` (a
    ``UrdfArm``). An arm without them (the single-link testbed, whose one
    task coordinate is a joint angle and whose diagram has no SceneGraph)
    cannot be drawn.

    Raises
    ------
    ScenarioError
        Naming ``arm``.
    """
    if not getattr(scenario.arm, "task_axes", None):
        raise ScenarioError(
            "arm",
            f"the Meshcat view draws an arm whose task axes are world axes; "
            f"a {type(scenario.arm).__name__} has none",
        )


def exclude_self_collisions(plant, scene_graph):
    """Filter out collisions among the bodies of each model instance of ``plant``.

    An arm's collision geometries may overlap at rest (a Panda's link1 and
    link3 do), and a plant registered with a SceneGraph would push them
    apart with contact forces. With this filter the SceneGraph changes no
    dynamics. Call it after ``plant.Finalize()``, before the diagram is built.
    """
    manager = scene_graph.collision_filter_manager()
    for index in range(plant.num_model_instances()):
        bodies = [plant.get_body(i) for i in plant.GetBodyIndices(ModelInstanceIndex(index))]
        geometries = plant.CollectRegisteredGeometries(bodies)
        manager.Apply(CollisionFilterDeclaration().ExcludeWithin(geometries))


def _embed(values, axes):
    """The 3-vector with ``values`` on the world ``axes`` and 0 elsewhere."""
    point = np.zeros(3)
    point[list(axes)] = values
    return point


def _scale(half_widths, axes):
    """The ``scale`` property of a unit box with ``half_widths`` on ``axes`` (1 elsewhere)."""
    scale = np.ones(3)
    scale[list(axes)] = half_widths
    return scale


def _unit_box_edges(axes):
    """The edges of ``[-1, 1]`` along each of ``axes`` (0 along the others).

    Returns
    -------
    start, end : ndarray, shape (3, n)
        The ``n = m 2^(m-1)`` edges of the ``m``-dimensional box.
    along : ndarray, shape (n,)
        The index in ``axes`` of the axis each edge runs along.
    """
    m = len(axes)
    starts, ends, along = [], [], []
    for corner in itertools.product((-1.0, 1.0), repeat=m):
        for j in range(m):
            if corner[j] < 0:
                other = list(corner)
                other[j] = 1.0
                starts.append(_embed(corner, axes))
                ends.append(_embed(other, axes))
                along.append(j)
    return np.array(starts).T, np.array(ends).T, np.array(along)


class SafeBoxDrawer(LeafSystem):
    """Draws the safe box, the reference point and the stiff axes in Meshcat at a fixed period.

    Input ports: ``reference_state`` (2m, ``E_r = [ξ_r - ξ_d; ξ̇_r]``), only
    when ``with_reference``; ``mode`` (m, 1 compliant or 2 stiff per axis),
    only when ``with_mode``.

    Parameters
    ----------
    meshcat : Meshcat
    bound : BoxBound
        The box ``k_c(t)`` with ``m`` axes (1 to 3).
    desired_position : array_like, shape (m,)
        ``ξ_d``.
    envelope : float
        ``D̄``; the reference limit ``k_c - D̄`` is drawn when positive.
    with_reference : bool
        Declare the ``reference_state`` input and draw ``ξ_r``.
    publish_period : float
    axes : sequence of int, optional
        The world axis (0 x, 1 y, 2 z) of each task axis; default the first ``m``.
    origin : array_like, shape (3,), optional
        The world position of ``/safe_box``, the box's centre; default the world origin.
    with_mode : bool, optional
        Declare the ``mode`` input and draw the walls of the stiff axes.
    """

    def __init__(
        self, meshcat, bound, desired_position, envelope, with_reference, publish_period,
        axes=None, origin=(0.0, 0.0, 0.0), with_mode=False,
    ):
        super().__init__()
        self._meshcat = meshcat
        self._bound = bound
        self._desired = np.asarray(desired_position, dtype=float)
        m = self._desired.size
        self._axes = tuple(range(m)) if axes is None else tuple(int(a) for a in axes)
        if len(self._axes) != m or not 1 <= m <= 3:
            raise ValueError(f"expected 1 to 3 task axes, one per entry of ξ_d ({m}), got {self._axes}")
        self._origin = np.asarray(origin, dtype=float)
        self._envelope = float(envelope)
        self._reference = None
        self._mode = None
        if with_reference:
            self._reference = self.DeclareVectorInputPort("reference_state", 2 * m)
        if with_mode:
            self._mode = self.DeclareVectorInputPort("mode", m)
        self.DeclarePeriodicPublishEvent(publish_period, 0.0, self._draw)
        self.DeclareForcedPublishEvent(self._draw)
        self._set_objects()

    @property
    def stiff_paths(self):
        """The Meshcat path of each task axis's stiff walls (empty without a ``mode`` input)."""
        if self._mode is None:
            return ()
        return tuple(f"{ROOT}/stiff/{TASK_AXES[axis]}" for axis in self._axes)

    def _set_objects(self):
        mc = self._meshcat
        axes = self._axes
        mc.Delete(ROOT)  # what an earlier drawer left (Meshcat's Delete() clears /drake only)
        mc.SetTransform(ROOT, RigidTransform(self._origin))
        start, end, _ = _unit_box_edges(axes)
        mc.SetLineSegments(f"{ROOT}/bound", start, end, 3.0, BOUND_COLOR)
        if self._envelope > 0:
            mc.SetLineSegments(f"{ROOT}/reference_limit", start, end, 2.0, REFERENCE_LIMIT_COLOR)
        smallest = self._bound.minimum()
        largest = self._bound.offset + np.abs(self._bound.amplitude)
        if not np.allclose(smallest, largest):
            for name, half in (("smallest", smallest), ("largest", largest)):
                scale = _scale(half, axes)[:, None]
                mc.SetLineSegments(f"{ROOT}/{name}", start * scale, end * scale, 1.0, EXTREME_COLOR)
        mc.SetObject(f"{ROOT}/desired", Sphere(0.008), DESIRED_COLOR)
        mc.SetTransform(f"{ROOT}/desired", RigidTransform(_embed(self._desired, axes)))
        if self._reference is not None:
            mc.SetObject(f"{ROOT}/reference", Sphere(0.01), REFERENCE_COLOR)
        for j, path in enumerate(self.stiff_paths):
            # In the unit box's coordinates, scaled with the bound: slabs at ±1 across axis j.
            size = np.full(3, WALL_DEPTH)
            size[list(axes)] = 2.0
            size[axes[j]] = WALL_THICKNESS
            for name, side in (("low", -1.0), ("high", 1.0)):
                mc.SetObject(f"{path}/{name}", Box(*size), STIFF_COLOR)
                mc.SetTransform(f"{path}/{name}", RigidTransform(side * np.eye(3)[axes[j]]))
            mc.SetProperty(path, "visible", False)

    def _draw(self, context):
        t = context.get_time()
        k, _, _ = self._bound.evaluate(t)
        mc = self._meshcat
        axes = self._axes
        scale = list(_scale(k, axes))
        mc.SetProperty(f"{ROOT}/bound", "scale", scale, time_in_recording=t)
        if self._envelope > 0:
            inner = list(_scale(k - self._envelope, axes))
            mc.SetProperty(f"{ROOT}/reference_limit", "scale", inner, time_in_recording=t)
        if self._reference is not None:
            m = self._desired.size
            xi_r = self._reference.Eval(context)[:m] + self._desired
            mc.SetTransform(f"{ROOT}/reference", RigidTransform(_embed(xi_r, axes)), time_in_recording=t)
        if self._mode is not None:
            mode = self._mode.Eval(context)
            for j, path in enumerate(self.stiff_paths):
                mc.SetProperty(path, "scale", scale, time_in_recording=t)
                mc.SetProperty(path, "visible", bool(mode[j] > STIFF_MODE - 0.5), time_in_recording=t)


@dataclasses.dataclass
class MeshcatView:
    """The Meshcat parts of one diagram and what a run does with them."""

    meshcat: Meshcat
    visualizer: MeshcatVisualizer
    drawer: SafeBoxDrawer

    def start_recording(self):
        """Record every frame of the coming run (also shown live in any open browser)."""
        self.meshcat.DeleteRecording()
        self.visualizer.StartRecording(set_transforms_while_recording=True)

    def publish_recording(self):
        """Stop recording and send the animation to Meshcat (replayable in the browser)."""
        self.visualizer.StopRecording()
        self.visualizer.PublishRecording()


RECORDING_MARK = "<!-- recorded by safeadmit -->\n"
"""The last line of a recording :func:`save_static_html` wrote: only such a file is replaced."""


def check_recording_path(path):
    """Refuse ``path`` for ``--record`` unless it is new or a recording this tool wrote.

    Raises
    ------
    ScenarioError
        Naming ``--record``: a link, not a regular file, a file without
        :data:`RECORDING_MARK` at its end, or a folder below a file.
    """
    path = pathlib.Path(path)
    parent = next((folder for folder in path.parents if os.path.lexists(folder)), None)
    if parent is not None and not parent.is_dir():
        raise ScenarioError("--record", f"cannot write {path}: {parent} is not a folder")
    if check_own(path, "--record"):
        with open(path, "rb") as stream:
            stream.seek(max(0, os.fstat(stream.fileno()).st_size - len(RECORDING_MARK)))
            if stream.read() != RECORDING_MARK.encode():
                raise ScenarioError(
                    "--record", f"{path} exists and is not a recording safeadmit wrote; it is left as it is"
                )


def save_static_html(meshcat, path):
    """Save Meshcat's scene and published animation as one self-contained HTML file.

    It ends in :data:`RECORDING_MARK`; an existing file is replaced only if
    :func:`check_recording_path` accepts it.

    Returns
    -------
    pathlib.Path
        ``path``.
    """
    path = pathlib.Path(path)
    check_recording_path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    atomic_write_text(path, meshcat.StaticHtml() + "\n" + RECORDING_MARK, field="--record")
    return path


def _registered_plant(builder):
    """The one MultibodyPlant in ``builder`` registered with a SceneGraph."""
    plants = [
        system for system in builder.GetSystems()
        if isinstance(system, MultibodyPlant) and system.geometry_source_is_registered()
    ]
    if len(plants) != 1:
        raise ValueError(f"expected one MultibodyPlant with a SceneGraph in the builder, found {len(plants)}")
    return plants[0]


def _is_planar(plant, context, axes):
    """Whether the task is x-y and every joint turns about world z or slides in the x-y plane."""
    if tuple(axes) != (0, 1):
        return False
    z = np.array([0.0, 0.0, 1.0])
    for index in plant.GetJointIndices():
        joint = plant.get_joint(index)
        if joint.num_velocities() == 0:
            continue
        R_WF = joint.frame_on_parent().CalcRotationMatrixInWorld(context)
        if isinstance(joint, RevoluteJoint):
            axis = R_WF.multiply(joint.revolute_axis())
            if np.linalg.norm(np.cross(axis, z)) > 1e-9:
                return False
        elif isinstance(joint, PrismaticJoint):
            if abs(R_WF.multiply(joint.translation_axis()) @ z) > 1e-9:
                return False
        else:
            return False
    return True


def _set_camera(meshcat, plant, context, origin, planar):
    """The planar view from above, or a perspective camera looking at the box from the front right."""
    if planar:
        w = PLANAR_VIEW_HALF_WIDTH
        meshcat.Set2dRenderMode(
            X_WC=RigidTransform(RotationMatrix.MakeXRotation(-np.pi / 2), [0.0, 0.0, 1.0]),
            xmin=-w, xmax=w, ymin=-w, ymax=w,
        )
        return
    meshcat.ResetRenderMode()
    bodies = (plant.get_body(BodyIndex(i)) for i in range(plant.num_bodies()))
    extent = max(
        (np.linalg.norm(plant.EvalBodyPoseInWorld(context, body).translation() - origin) for body in bodies),
        default=0.0,
    )
    direction = np.array([1.0, -1.2, 0.7])
    distance = max(1.0, 2.2 * extent)
    meshcat.SetCameraPose(origin + distance * direction / np.linalg.norm(direction), origin)


def add_meshcat_visualization(builder, scene_graph, scenario, meshcat, parts=None, plant=None):
    """Add the arm's Meshcat visualizer and the safe-box drawer to ``builder``.

    Parameters
    ----------
    builder : DiagramBuilder
        Holding the plant registered with ``scene_graph``, finalized, its
        default positions the initial posture (where the box is placed).
    scene_graph : SceneGraph
    scenario : Scenario
        Its ``arm.task_axes``, ``bound`` and ``desired_position`` are drawn.
    meshcat : Meshcat
    parts : ControllerParts, optional
        The controller's parts: its ``reference_state`` port is drawn as a
        marker, its ``mode`` port as the stiff walls, and its design's
        ``envelope`` as the reference limit.
    plant : MultibodyPlant, optional
        The arm's plant; by default the one in ``builder`` with a SceneGraph.

    Returns
    -------
    MeshcatView

    Raises
    ------
    ScenarioError
        Naming ``arm`` when the arm cannot be drawn (:func:`require_drawable`).
    """
    require_drawable(scenario)
    if plant is None:
        plant = _registered_plant(builder)
    axes = tuple(TASK_AXES.index(axis) for axis in scenario.arm.task_axes)
    context = plant.CreateDefaultContext()
    point = plant.GetFrameByName(TASK_FRAME).CalcPoseInWorld(context).translation()
    planar = _is_planar(plant, context, axes)
    origin = point.copy()
    origin[list(axes)] = 0.0  # the box is centred at the task origin along its axes
    if planar:
        origin[2] += PLANE_HEIGHT

    meshcat.Delete()
    _set_camera(meshcat, plant, context, origin, planar)
    inspector = scene_graph.model_inspector()
    role = Role.kIllustration
    if inspector.NumGeometriesWithRole(Role.kIllustration) == 0:
        role = Role.kProximity  # an arm with collision geometry only is drawn by it
    visualizer = MeshcatVisualizer.AddToBuilder(
        builder,
        scene_graph,
        meshcat,
        MeshcatVisualizerParams(role=role, publish_period=PUBLISH_PERIOD),
    )
    b = scenario.bound
    bound = BoxBound.from_lists(b.offset, b.amplitude, b.frequency, b.phase)
    logged = parts.logged if parts is not None else {}
    design = parts.design if parts is not None else None
    reference = logged.get("reference_state")
    mode = logged.get("mode")
    drawer = builder.AddNamedSystem(
        "safe_box_drawer",
        SafeBoxDrawer(
            meshcat,
            bound,
            scenario.desired_position,
            getattr(design, "envelope", 0.0),
            with_reference=reference is not None,
            publish_period=PUBLISH_PERIOD,
            axes=axes,
            origin=origin,
            with_mode=mode is not None,
        ),
    )
    if reference is not None:
        builder.Connect(reference, drawer.GetInputPort("reference_state"))
    if mode is not None:
        builder.Connect(mode, drawer.GetInputPort("mode"))
    return MeshcatView(meshcat, visualizer, drawer)


class RobotView:
    """A robot's measured joints drawn in Meshcat with the scenario's safe box, outside any simulation.

    A driver calls it with each packet's robot time and joint positions; it redraws the arm
    and the box (whose size changes with time) every ``period`` s of robot time.

    Parameters
    ----------
    scenario : Scenario
    arm : UrdfArmModel
        The scenario's arm (:func:`~safeadmit_drake.arms.make_arm`).
    initial_positions : array_like
        Where the arm is drawn before the first call (and the box placed).
    meshcat : Meshcat
    period : float
        Robot time (s) between two drawings.
    """

    def __init__(self, scenario, arm, initial_positions, meshcat, period=PUBLISH_PERIOD):
        from pydrake.multibody.plant import AddMultibodyPlantSceneGraph
        from pydrake.systems.framework import DiagramBuilder

        builder = DiagramBuilder()
        plant, scene_graph = AddMultibodyPlantSceneGraph(builder, 0.0)
        arm.add_to(plant)
        plant.Finalize()
        exclude_self_collisions(plant, scene_graph)
        plant.SetDefaultPositions(np.asarray(initial_positions, dtype=float))
        self.view = add_meshcat_visualization(builder, scene_graph, scenario, meshcat, plant=plant)
        self._diagram = builder.Build()
        self._context = self._diagram.CreateDefaultContext()
        self._plant = plant
        self._plant_context = plant.GetMyMutableContextFromRoot(self._context)
        self._period = float(period)
        self._next = 0.0

    def __call__(self, t, q):
        """Draw the arm at ``q`` and the box at ``t``, if ``period`` has passed since the last drawing."""
        if t < self._next - 1e-9:
            return
        self._next = t + self._period
        self._context.SetTime(t)
        self._plant.SetPositions(self._plant_context, q)
        self._diagram.ForcedPublish(self._context)
