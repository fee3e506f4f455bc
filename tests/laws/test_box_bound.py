import numpy as np
import pytest

from safeadmit_drake.laws.box_bound import BoxBound, box_constraint_values

PAPER = BoxBound.from_lists([0.25, 0.35], [0.01, 0.0], [-0.75, 0.0], [0.0, 0.0])


def test_paper_bound_values():
    t = np.array([0.0, 2.0])
    k, _, _ = PAPER.evaluate(t)
    np.testing.assert_allclose(k[:, 0], 0.25 + 0.01 * np.sin(-0.75 * t))
    np.testing.assert_allclose(k[:, 1], 0.35)
    np.testing.assert_allclose(PAPER.minimum(), [0.24, 0.35])


def test_derivatives_match_finite_differences():
    t, h = 1.3, 1e-5
    k, k_dot, k_ddot = PAPER.evaluate(t)
    kp, kp_dot, _ = PAPER.evaluate(t + h)
    km, km_dot, _ = PAPER.evaluate(t - h)
    # Central differences: truncation h²/6 |k'''| ≈ 1e-13, rounding ε|k|/h ≈ 3e-12; k̈'s about as small.
    np.testing.assert_allclose(k_dot, (kp - km) / (2 * h), atol=1e-9)
    np.testing.assert_allclose(k_ddot, (kp_dot - km_dot) / (2 * h), atol=1e-8)


@pytest.mark.parametrize("t", [0.0, 0.7, 12.5])
def test_scalar_path_equals_vector_path(t):
    k, k_dot, k_ddot = PAPER.evaluate(t)
    for i in range(2):
        np.testing.assert_allclose(PAPER.evaluate_axis(t, i), (k[i], k_dot[i], k_ddot[i]), atol=1e-15)


@pytest.mark.parametrize("t", [0.0, 0.7, 12.5])
def test_all_axes_at_once_equal_each_axis(t):
    bound = BoxBound.from_lists([0.25, 0.35, 0.3], [0.01, 0.0, 0.02], [-0.75, 0.0, 2.0], [0.0, 0.0, 0.5])
    per_axis = [bound.evaluate_axis(t, i) for i in range(3)]
    assert bound.evaluate_axes(t) == tuple(zip(*per_axis, strict=True))


def test_box_constraint_values_are_upper_then_lower():
    h = box_constraint_values([0.3, -0.1], np.array([0.25, 0.35]))
    np.testing.assert_allclose(h, [[0.05, -0.45], [-0.55, -0.25]])
