import numpy as np
import pytest

from safeadmit_drake.laws.zero_order_hold import zero_order_hold


@pytest.mark.parametrize("period", [1e-3, 0.1, 2.0])
def test_double_integrator(period):
    A_d, B_d = zero_order_hold([[0.0, 1.0], [0.0, 0.0]], [[0.0], [1.0]], period)
    np.testing.assert_allclose(A_d, [[1.0, period], [0.0, 1.0]], atol=1e-14)
    np.testing.assert_allclose(B_d, [[period**2 / 2], [period]], atol=1e-14)


@pytest.mark.parametrize("stiffness, damping", [(5.0, 8.0), (20.0, 25.0)])
def test_matches_the_modal_solution(stiffness, damping):
    A = np.array([[0.0, 1.0], [-stiffness, -damping]])
    B = np.array([[0.0], [1.0]])
    period = 0.05
    A_d, B_d = zero_order_hold(A, B, period)
    w, V = np.linalg.eig(A)
    expected_A = (V @ np.diag(np.exp(w * period)) @ np.linalg.inv(V)).real
    expected_B = (V @ np.diag((np.exp(w * period) - 1) / w) @ np.linalg.inv(V) @ B).real
    # Rounding only: the modal form is good to cond(V) ≈ 2.2 times a few ulp (measured ≤ 1.7e-15).
    np.testing.assert_allclose(A_d, expected_A, rtol=1e-12, atol=1e-14)
    np.testing.assert_allclose(B_d, expected_B, rtol=1e-12, atol=1e-14)


def test_steady_state_gain_is_preserved():
    A = np.array([[0.0, 1.0], [-5.0, -8.0]])
    B = np.array([0.0, 1.0])
    A_d, B_d = zero_order_hold(A, B, 1e-3)
    x = np.linalg.solve(np.eye(2) - A_d, B_d[:, 0] * 1.5)
    # ‖(I - A_d)⁻¹‖ ≈ 1.9e3 amplifies A_d's rounding: 3 ulp in every entry of A_d, B_d move x by up to
    # 3.4e-13 (measured here 2e-14); 1e-11 allows ~90 ulp. An Euler B_d = B T would be 7.5e-4 off.
    np.testing.assert_allclose(x, [1.5 / 5.0, 0.0], atol=1e-11)
