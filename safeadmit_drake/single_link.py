"""The single-link testbed of the experimental validation, as a MultibodyPlant.

A modified Quanser SRV02 obeying eq.hardwareeq,
``J_eq ω̇ + B_eq ω = A_m V_m + τ_ext`` with ``τ_ext = f_ext l``. The URDF
holds ``J_eq`` (inertia about the joint) and ``B_eq`` (joint damping); the
amplifier gain ``A_m`` and the link length ``l`` that turns a tip force
into a joint torque are the constants below. These are the simulated
hardware's true values; the controller's model of them is
:class:`safeadmit_drake.scenarios.HardwareConfig`.
"""

from pydrake.multibody.plant import MultibodyPlant

from safeadmit_drake.arm import add_horizontal_arm

INERTIA = 0.0023
"""``J_eq`` (kg m²), as in ``single_link_arm.urdf``."""

DAMPING = 0.0844
"""``B_eq`` (N m s/rad), as in ``single_link_arm.urdf``."""

TORQUE_CONSTANT = 0.129
"""``A_m`` (N m/V), voltage to joint torque."""

LINK_LENGTH = 0.1525
"""``l`` (m), joint axis to the tip frame ``end_effector``."""


def add_single_link_arm(plant):
    """Add the single link to ``plant``, in the horizontal plane."""
    return add_horizontal_arm(plant, "single_link_arm.urdf")


def make_single_link_plant(time_step=0.0):
    """A finalized MultibodyPlant holding only the single link."""
    plant = MultibodyPlant(time_step)
    add_single_link_arm(plant)
    plant.Finalize()
    return plant
