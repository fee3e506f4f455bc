import numpy as np
import pytest

from safeadmit_drake.errors import ScenarioError
from safeadmit_drake.laws.admittance import (
    admittance_command,
    admittance_matrices,
    matching_gain,
    require_hurwitz,
    second_order_matrix,
)


def test_second_order_matrix_has_the_papers_block_structure():
    A = second_order_matrix([10, 20], [15, 25])
    np.testing.assert_array_equal(A[:2, 2:], np.eye(2))
    np.testing.assert_array_equal(A[2:, :2], -np.diag([10, 20]))
    np.testing.assert_array_equal(A[2:, 2:], -np.diag([15, 25]))
    np.testing.assert_array_equal(A[:2, :2], 0)


def test_admittance_matrices_scale_by_the_virtual_mass():
    A, B = admittance_matrices([2.0, 1.0], [15, 15], [10, 10])
    np.testing.assert_allclose(A[2:, :2], -np.diag([5.0, 10.0]))
    np.testing.assert_allclose(B, np.vstack([np.zeros((2, 2)), np.diag([0.5, 1.0])]))


def test_matching_gains_of_the_simulation_study():
    A_a, B_a = admittance_matrices([1, 1], [15, 15], [10, 10])
    K1 = matching_gain(second_order_matrix([10, 10], [15, 15]), A_a, B_a)
    K2 = matching_gain(second_order_matrix([40, 40], [50, 50]), A_a, B_a)
    np.testing.assert_allclose(K1, 0)
    np.testing.assert_allclose(K2, np.hstack([-30 * np.eye(2), -35 * np.eye(2)]))


@pytest.mark.parametrize("stiffness, damping", [([-10, 10], [15, 15]), ([10, 10], [0, 15])])
def test_non_hurwitz_mode_is_rejected_naming_the_field(stiffness, damping):
    with pytest.raises(ScenarioError, match="proposed.stiff: .*not Hurwitz"):
        require_hurwitz(second_order_matrix(stiffness, damping), "proposed.stiff")


def test_admittance_command_realises_the_admittance_relation():
    rng = np.random.default_rng(1)
    M, D, K = np.array([1.0, 2.0]), np.array([15.0, 7.0]), np.array([10.0, 3.0])
    for _ in range(20):
        e, e_dot, f = rng.normal(size=(3, 2))
        u = admittance_command(e, e_dot, f, M, D, K)
        # eq.admittance with ξ̈_d = 0: M_a ë + D_a ė + K_a e = f_ext, and ë = u.
        np.testing.assert_allclose(M * u + D * e_dot + K * e, f, atol=1e-12)
