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
    np.testing.assert_allclose(A_d, expected_A, rtol=1e-12, atol=1e-14)
    np.testing.assert_allclose(B_d, expected_B, rtol=1e-12, atol=1e-14)


def test_steady_state_gain_is_preserved():
    A = np.array([[0.0, 1.0], [-5.0, -8.0]])
    B = np.array([0.0, 1.0])
    A_d, B_d = zero_order_hold(A, B, 1e-3)
    x = np.linalg.solve(np.eye(2) - A_d, B_d[:, 0] * 1.5)
    np.testing.assert_allclose(x, [1.5 / 5.0, 0.0], atol=1e-12)
