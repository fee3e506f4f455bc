"""Applies a world-frame force at the end effector of a MultibodyPlant."""

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.multibody.math import SpatialForce
from pydrake.multibody.plant import ExternallyAppliedSpatialForce
from pydrake.systems.framework import LeafSystem

from safeadmit_drake.recent_values import RecentValues


class EndEffectorForce(LeafSystem):
    """Turns a task-space force into the plant's ``applied_spatial_force``.

    The force acts at the origin of frame ``frame_name`` (rigidly attached to
    its body), along the world axes ``axes``; on the arm it adds
    ``Jᵀ f`` to the generalized forces (eq.ELDynamics).

    Input ports: ``force`` (len(axes)). Output ports: ``spatial_force``
    (list of ExternallyAppliedSpatialForce). The list of the last force is
    kept: the human force is often constant for seconds.
    """

    def __init__(self, plant, frame_name="end_effector", axes=(0, 1)):
        super().__init__()
        frame = plant.GetFrameByName(frame_name)
        self._axes = np.asarray(axes, dtype=int)
        self._body = frame.body().index()
        self._point = frame.GetFixedPoseInBodyFrame().translation()
        self._last = RecentValues(1)
        self._force = self.DeclareVectorInputPort("force", len(axes))
        self.DeclareAbstractOutputPort(
            "spatial_force",
            lambda: AbstractValue.Make([ExternallyAppliedSpatialForce()]),
            self._calc_spatial_force,
        )

    def _calc_spatial_force(self, context, output):
        f = self._force.Eval(context)
        key = f.tobytes()
        applied = self._last.get(key)
        if applied is None:
            force = np.zeros(6)
            force[3 + self._axes] = f
            applied = [ExternallyAppliedSpatialForce()]
            applied[0].body_index, applied[0].p_BoBq_B = self._body, self._point
            applied[0].F_Bq_W = SpatialForce(force)
            self._last.put(key, applied)
        output.set_value(applied)
