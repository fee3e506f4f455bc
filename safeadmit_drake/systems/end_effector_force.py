"""Applies a world-frame force at the end effector of a MultibodyPlant."""

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.multibody.math import SpatialForce
from pydrake.multibody.plant import ExternallyAppliedSpatialForce
from pydrake.systems.framework import LeafSystem


class EndEffectorForce(LeafSystem):
    """Turns a task-space force into the plant's ``applied_spatial_force``.

    The force acts at the origin of frame ``frame_name`` (rigidly attached to
    its body), along the world axes ``axes``; on the arm it adds
    ``Jᵀ f`` to the generalized forces (eq.ELDynamics).

    Input ports: ``force`` (len(axes)). Output ports: ``spatial_force``
    (list of ExternallyAppliedSpatialForce). The spatial force of the last
    force is kept: the human force is often constant for seconds.
    """

    def __init__(self, plant, frame_name="end_effector", axes=(0, 1)):
        super().__init__()
        frame = plant.GetFrameByName(frame_name)
        self._axes = np.asarray(axes, dtype=int)
        self._applied = ExternallyAppliedSpatialForce()
        self._applied.body_index = frame.body().index()
        self._applied.p_BoBq_B = frame.GetFixedPoseInBodyFrame().translation()
        self._applied_list = [self._applied]
        self._spatial = np.zeros(6)  # [torque; force]
        self._last_force = None
        self._force = self.DeclareVectorInputPort("force", len(axes))
        self.DeclareAbstractOutputPort(
            "spatial_force",
            lambda: AbstractValue.Make([ExternallyAppliedSpatialForce()]),
            self._calc_spatial_force,
        )

    def _calc_spatial_force(self, context, output):
        f = self._force.Eval(context)
        key = f.tobytes()
        if key != self._last_force:  # set_value copies the list, so the one force can be updated in place
            self._spatial[3 + self._axes] = f
            self._applied.F_Bq_W = SpatialForce(self._spatial)
            self._last_force = key
        output.set_value(self._applied_list)
