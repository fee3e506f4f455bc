"""Meshcat view of the two-link arm and its safe box, live or recorded to HTML.

The view holds Drake's ``MeshcatVisualizer`` of the arm's illustration
geometry and a :class:`SafeBoxDrawer` that draws, in the arm's plane:

* ``/safe_box/bound``: the box ``|ξ_i| < k_ci(t)``, redrawn at every publish
  (its ``scale`` property is set to ``k_c(t)``, and recorded into the
  animation, so the static HTML replays the time-varying bound);
* ``/safe_box/reference_limit``: the shrunken box ``k_c(t) - D̄`` that holds
  the reference, likewise redrawn (only for controllers with an envelope);
* ``/safe_box/smallest`` and ``/safe_box/largest``: fixed outlines of the
  smallest and largest box over all time (only when the bound varies);
* ``/safe_box/desired`` and ``/safe_box/reference``: markers at ``ξ_d`` and
  at the reference ``ξ_r(t)`` (the latter when the controller has one).

A run with a view records itself and publishes the animation to Meshcat;
:func:`save_static_html` saves that as one self-contained HTML file.
"""

import dataclasses
import pathlib

import numpy as np
from pydrake.geometry import (
    Meshcat,
    MeshcatParams,
    MeshcatVisualizer,
    MeshcatVisualizerParams,
    Rgba,
    Role,
    Sphere,
)
from pydrake.math import RigidTransform, RotationMatrix
from pydrake.systems.framework import LeafSystem

from safeadmit_drake.errors import ScenarioError
from safeadmit_drake.laws.box_bound import BoxBound

PUBLISH_PERIOD = 0.04
"""Seconds between drawn frames (25 frames per second of simulated time)."""

PLANE_HEIGHT = 0.02
"""Height (m) of the drawn outlines above the arm's plane, so they show over the links."""

BOUND_COLOR = Rgba(0.85, 0.1, 0.1, 1.0)
REFERENCE_LIMIT_COLOR = Rgba(0.95, 0.6, 0.1, 1.0)
EXTREME_COLOR = Rgba(0.5, 0.5, 0.5, 0.6)
DESIRED_COLOR = Rgba(0.1, 0.6, 0.1, 1.0)
REFERENCE_COLOR = Rgba(0.1, 0.3, 0.9, 1.0)


def start_meshcat():
    """A Meshcat server on this machine's loopback interface (port 7000 or the next free one)."""
    return Meshcat(MeshcatParams(host="localhost"))


def require_planar(scenario):
    """Raise unless the scenario has the two task axes the view draws.

    Raises
    ------
    ScenarioError
        Naming ``desired_position`` when the task is not planar.
    """
    m = len(scenario.desired_position)
    if m != 2:
        raise ScenarioError(
            "desired_position", f"the Meshcat view draws the planar two-link arm (2 task axes), got {m}"
        )


def _unit_square(height):
    """Start and end points (3, 4) of the outline of ``[-1, 1]²`` at ``z = height``."""
    corners = np.array([[1.0, 1.0], [-1.0, 1.0], [-1.0, -1.0], [1.0, -1.0]])
    start = np.column_stack([corners, np.full(4, height)]).T
    end = np.roll(start, -1, axis=1)
    return start, end


class SafeBoxDrawer(LeafSystem):
    """Draws the safe box and the reference point in Meshcat at a fixed period.

    Input ports: ``reference_state`` (2m, ``E_r = [ξ_r - ξ_d; ξ̇_r]``), only
    when ``with_reference``.

    Parameters
    ----------
    meshcat : Meshcat
    bound : BoxBound
        The box ``k_c(t)`` with two axes.
    desired_position : array_like, shape (2,)
        ``ξ_d``.
    envelope : float
        ``D̄``; the reference limit ``k_c - D̄`` is drawn when positive.
    with_reference : bool
        Declare the ``reference_state`` input and draw ``ξ_r``.
    publish_period : float
    """

    def __init__(self, meshcat, bound, desired_position, envelope, with_reference, publish_period):
        super().__init__()
        self._meshcat = meshcat
        self._bound = bound
        self._desired = np.asarray(desired_position, dtype=float)
        self._envelope = float(envelope)
        self._reference = None
        if with_reference:
            self._reference = self.DeclareVectorInputPort("reference_state", 2 * self._desired.size)
        self.DeclarePeriodicPublishEvent(publish_period, 0.0, self._draw)
        self.DeclareForcedPublishEvent(self._draw)
        self._set_objects()

    def _set_objects(self):
        mc = self._meshcat
        start, end = _unit_square(PLANE_HEIGHT)
        mc.SetLineSegments("/safe_box/bound", start, end, 3.0, BOUND_COLOR)
        if self._envelope > 0:
            mc.SetLineSegments("/safe_box/reference_limit", start, end, 2.0, REFERENCE_LIMIT_COLOR)
        smallest = self._bound.minimum()
        largest = self._bound.offset + np.abs(self._bound.amplitude)
        if not np.allclose(smallest, largest):
            for name, half in (("smallest", smallest), ("largest", largest)):
                s, e = _unit_square(PLANE_HEIGHT)
                scale = np.array([half[0], half[1], 1.0])[:, None]
                mc.SetLineSegments(f"/safe_box/{name}", s * scale, e * scale, 1.0, EXTREME_COLOR)
        mc.SetObject("/safe_box/desired", Sphere(0.008), DESIRED_COLOR)
        mc.SetTransform("/safe_box/desired", RigidTransform([*self._desired, PLANE_HEIGHT]))
        if self._reference is not None:
            mc.SetObject("/safe_box/reference", Sphere(0.01), REFERENCE_COLOR)

    def _draw(self, context):
        t = context.get_time()
        k, _, _ = self._bound.evaluate(t)
        mc = self._meshcat
        mc.SetProperty("/safe_box/bound", "scale", [k[0], k[1], 1.0], time_in_recording=t)
        if self._envelope > 0:
            inner = k - self._envelope
            mc.SetProperty(
                "/safe_box/reference_limit", "scale", [inner[0], inner[1], 1.0], time_in_recording=t
            )
        if self._reference is not None:
            m = self._desired.size
            xi_r = self._reference.Eval(context)[:m] + self._desired
            mc.SetTransform("/safe_box/reference", RigidTransform([*xi_r, PLANE_HEIGHT]), time_in_recording=t)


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


def save_static_html(meshcat, path):
    """Save Meshcat's scene and published animation as one self-contained HTML file.

    Returns
    -------
    pathlib.Path
        ``path``.
    """
    path = pathlib.Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(meshcat.StaticHtml())
    return path


def add_meshcat_visualization(builder, scene_graph, scenario, meshcat, parts=None):
    """Add the arm's Meshcat visualizer and the safe-box drawer to ``builder``.

    Parameters
    ----------
    builder : DiagramBuilder
        Holding the plant registered with ``scene_graph``.
    scene_graph : SceneGraph
    scenario : Scenario
        Its ``bound`` and ``desired_position`` are drawn.
    meshcat : Meshcat
    parts : ControllerParts, optional
        The controller's parts: its ``reference_state`` port is drawn as a
        marker and its design's ``envelope`` as the reference limit.

    Returns
    -------
    MeshcatView
    """
    require_planar(scenario)
    meshcat.Delete()
    meshcat.Set2dRenderMode(
        X_WC=RigidTransform(RotationMatrix.MakeXRotation(-np.pi / 2), [0.0, 0.0, 1.0]),
        xmin=-0.7,
        xmax=0.7,
        ymin=-0.7,
        ymax=0.7,
    )
    visualizer = MeshcatVisualizer.AddToBuilder(
        builder,
        scene_graph,
        meshcat,
        MeshcatVisualizerParams(role=Role.kIllustration, publish_period=PUBLISH_PERIOD),
    )
    b = scenario.bound
    bound = BoxBound.from_lists(b.offset, b.amplitude, b.frequency, b.phase)
    logged = parts.logged if parts is not None else {}
    design = parts.systems.get("design") if parts is not None else None
    reference = logged.get("reference_state")
    drawer = builder.AddNamedSystem(
        "safe_box_drawer",
        SafeBoxDrawer(
            meshcat,
            bound,
            scenario.desired_position,
            getattr(design, "envelope", 0.0),
            with_reference=reference is not None,
            publish_period=PUBLISH_PERIOD,
        ),
    )
    if reference is not None:
        builder.Connect(reference, drawer.GetInputPort("reference_state"))
    return MeshcatView(meshcat, visualizer, drawer)
