"""The two-link planar arm of the simulation study, as a MultibodyPlant."""

from importlib import resources

import numpy as np
from pydrake.multibody.parsing import Parser
from pydrake.multibody.plant import MultibodyPlant

from safeadmit_drake.task_space import TaskSpaceModel

LINK_LENGTHS = (0.3, 0.3)
"""``l1, l2`` of the simulation study (m)."""


def model_path(name):
    """Absolute path of a URDF shipped in ``models/`` (installed as package data)."""
    path = resources.files("safeadmit_drake.models") / name
    if not path.is_file():
        raise FileNotFoundError(f"no model named {name!r} in safeadmit_drake.models")
    return str(path)


def add_horizontal_arm(plant, model_name):
    """Add the shipped URDF ``model_name`` to ``plant``, weld its ``base``, zero gravity."""
    (instance,) = Parser(plant).AddModels(model_path(model_name))
    plant.WeldFrames(plant.world_frame(), plant.GetFrameByName("base", instance))
    plant.mutable_gravity_field().set_gravity_vector([0.0, 0.0, 0.0])
    return instance


def add_two_link_arm(plant):
    """Add the two-link arm to ``plant``, in the horizontal plane."""
    return add_horizontal_arm(plant, "two_link_arm.urdf")


def make_two_link_plant(time_step=0.0):
    """A finalized MultibodyPlant holding only the two-link arm."""
    plant = MultibodyPlant(time_step)
    add_two_link_arm(plant)
    plant.Finalize()
    return plant


def two_link_inverse_kinematics(xi, elbow="up", lengths=LINK_LENGTHS):
    """Joint angles placing the tip at ``xi = (x, y)``.

    Parameters
    ----------
    elbow : {"up", "down"}
        ``"up"`` takes ``q2 > 0``.

    Raises
    ------
    ValueError
        When ``xi`` is out of reach.
    """
    l1, l2 = lengths
    x, y = xi
    c2 = (x * x + y * y - l1 * l1 - l2 * l2) / (2 * l1 * l2)
    if abs(c2) > 1:
        raise ValueError(f"position {tuple(xi)} is out of the arm's reach")
    q2 = np.arccos(c2) * (1.0 if elbow == "up" else -1.0)
    q1 = np.arctan2(y, x) - np.arctan2(l2 * np.sin(q2), l1 + l2 * np.cos(q2))
    return np.array([q1, q2])


def two_link_state(xi, xi_dot, elbow="up"):
    """Plant state ``[q; q̇]`` with the tip at ``xi`` moving at ``xi_dot`` (``q̇ = J⁻¹ ξ̇``)."""
    q = two_link_inverse_kinematics(xi, elbow)
    jacobian = TaskSpaceModel(make_two_link_plant()).evaluate(np.r_[q, 0.0, 0.0]).jacobian
    return np.r_[q, np.linalg.solve(jacobian, xi_dot)]
