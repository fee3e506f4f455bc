import numpy as np
import pytest

from safeadmit_drake.errors import ScenarioError
from safeadmit_drake.laws.admittance import (
    admittance_command,
    admittance_matrices,
    admittance_reference_acceleration,
    axis_admittance_command,
    input_matrix,
    matching_gain,
    mode_matrix,
    reference_model_rate,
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


def test_input_matrix_is_the_lower_block_inverse_mass():
    np.testing.assert_array_equal(input_matrix([2.0, 4.0]), [[0, 0], [0, 0], [0.5, 0], [0, 0.25]])


@pytest.mark.parametrize("mode", [(1, 1), (2, 1), (1, 2), (2, 2), (2.0, 1.0)])
def test_mode_matrix_takes_each_axis_from_its_mode(mode):
    stiffness, damping = np.array([[10.0, 20.0], [40.0, 80.0]]), np.array([[15.0, 25.0], [50.0, 90.0]])
    A_1, A_2 = second_order_matrix(stiffness[0], damping[0]), second_order_matrix(stiffness[1], damping[1])
    p = np.asarray(mode, dtype=int) - 1
    expected = second_order_matrix(stiffness[p, [0, 1]], damping[p, [0, 1]])
    np.testing.assert_array_equal(mode_matrix(mode, A_1, A_2), expected)


def test_reference_model_rate_follows_the_active_mode():
    # eq.refmodels per axis: ë_r = -k_p e_r - d_p ė_r + f/M.
    A_1, A_2 = second_order_matrix([10, 10], [15, 15]), second_order_matrix([40, 40], [50, 50])
    A_p = mode_matrix([2, 1], A_1, A_2)
    E_r, f = np.array([0.05, -0.02, 0.3, 0.1]), np.array([2.0, 0.5])
    rate = reference_model_rate(A_p, input_matrix([1.0, 2.0]), E_r, f)
    np.testing.assert_allclose(rate[:2], E_r[2:])
    np.testing.assert_allclose(rate[2:], [-40 * 0.05 - 50 * 0.3 + 2.0, -10 * -0.02 - 15 * 0.1 + 0.25])


def test_reference_acceleration_is_the_plain_admittance_command():
    rng = np.random.default_rng(4)
    M, D, K = np.array([1.0, 2.0]), np.array([15.0, 7.0]), np.array([10.0, 3.0])
    for _ in range(20):
        e, e_dot, f = rng.normal(size=(3, 2))
        accel = admittance_reference_acceleration(e, e_dot, f, M, D, K)
        np.testing.assert_allclose(M * accel + D * e_dot + K * e, f, atol=1e-12)
        np.testing.assert_allclose(accel, admittance_command(e, e_dot, f, M, D, K), rtol=1e-14, atol=1e-15)


def test_the_axis_path_of_the_admittance_command_rounds_as_the_array_path():
    rng = np.random.default_rng(7)
    for _ in range(300):
        e, e_dot, u_c = rng.normal(size=(3, 3)) * [[0.1], [1.0], [5.0]]
        mass, damping, stiffness = rng.uniform(0.1, 30.0, size=(3, 3))
        axes = axis_admittance_command(*(v.tolist() for v in (e, e_dot, u_c, mass, damping, stiffness)))
        np.testing.assert_array_equal(axes, admittance_command(e, e_dot, u_c, mass, damping, stiffness))
