"""The task acceleration J M⁻¹ Jᵀ d of an end-effector force, against the two-link arm's closed form."""

import numpy as np

from safeadmit_drake.arms import UrdfArm, UrdfArmModel
from safeadmit_drake.arms.task_inertia import max_force_acceleration
from safeadmit_drake.arms.task_space import TaskSpaceModel

MASSES, LENGTHS = (1.5, 1.0), (0.3, 0.3)
"""The two-link arm of the simulation study: point masses (kg) at the ends of its links (m)."""


def _closed_form(q, f):
    """``J M⁻¹ Jᵀ f`` of the two-link arm (Craig 1987, point masses at the link ends)."""
    (m1, m2), (l1, l2) = MASSES, LENGTHS
    c2, s1, s12, c1, c12 = np.cos(q[1]), np.sin(q[0]), np.sin(q[0] + q[1]), np.cos(q[0]), np.cos(q[0] + q[1])
    M = np.array([[l2**2 * m2 + 2 * l1 * l2 * m2 * c2 + l1**2 * (m1 + m2), l2**2 * m2 + l1 * l2 * m2 * c2],
                  [l2**2 * m2 + l1 * l2 * m2 * c2, l2**2 * m2]])
    J = np.array([[-l1 * s1 - l2 * s12, -l2 * s12], [l1 * c1 + l2 * c12, l2 * c12]])
    return J @ np.linalg.solve(M, J.T @ f)


def test_the_largest_acceleration_of_a_force_along_a_run_is_the_closed_forms():
    arm = UrdfArmModel(UrdfArm(initial_guess=[0.0, 1.0]), 2)
    model = TaskSpaceModel(arm.make_plant())
    rng = np.random.default_rng(12)
    q = np.c_[rng.uniform(-1, 1, 40), rng.uniform(0.3, 2.8, 40)]
    states = np.c_[q, rng.uniform(-1, 1, (40, 2))]
    forces = rng.normal(size=(40, 2)) * 0.15
    forces[::3] = 0.0  # no force: skipped
    expected = max(np.max(np.abs(_closed_form(row, f))) for row, f in zip(q, forces, strict=True))
    # Both are a 2 × 2 solve of M's entries, exact to a few ulps of M's condition (below 1e3 here).
    assert abs(max_force_acceleration(model, states, forces) - expected) <= 1e-12 * expected
    assert max_force_acceleration(model, states, np.zeros((40, 2))) == 0.0
