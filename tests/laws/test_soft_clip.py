import numpy as np
import pytest

from safeadmit_drake.laws.soft_clip import soft_clip

BAND = 0.05


def _signal(t):
    """A reference sweeping through the band and a breathing half-width."""
    s = 0.1 + 0.3 * np.sin(2.0 * t), 0.6 * np.cos(2.0 * t), -1.2 * np.sin(2.0 * t)
    c = 0.25 + 0.02 * np.sin(3.0 * t), 0.06 * np.cos(3.0 * t), -0.18 * np.sin(3.0 * t)
    return s, c


def _clip_at(t):
    s, c = _signal(t)
    return soft_clip(*s, *c, BAND)


@pytest.mark.parametrize("s", [-0.19, -0.05, 0.0, 0.1, 0.199])
def test_identity_deep_inside(s):
    r, r_dot, r_ddot = soft_clip(s, 0.3, -2.0, 0.25, 0.01, 0.02, BAND)
    np.testing.assert_allclose([r, r_dot, r_ddot], [s, 0.3, -2.0])


@pytest.mark.parametrize("s", [0.21, 0.25, 0.3, 0.5, 1.0, -0.3, -0.6])
def test_strictly_inside_and_monotone(s):
    c = 0.25
    r, _, _ = soft_clip(s, 0.0, 0.0, c, 0.0, 0.0, BAND)
    assert abs(r) < c
    assert np.sign(r) == np.sign(s)
    r_more, _, _ = soft_clip(s * 1.01, 0.0, 0.0, c, 0.0, 0.0, BAND)
    assert abs(r_more) > abs(r)


@pytest.mark.parametrize("t", np.linspace(0.1, 3.0, 13))
def test_time_derivatives_match_finite_differences(t):
    h = 1e-5
    r, r_dot, r_ddot = _clip_at(t)
    r_plus, r_dot_plus, _ = _clip_at(t + h)
    r_minus, r_dot_minus, _ = _clip_at(t - h)
    # Central differences at h = 1e-5: truncation h²/6 |r'''| and rounding ε|r|/h ≈ 3e-12 (measured ≤ 1e-8).
    np.testing.assert_allclose(r_dot, (r_plus - r_minus) / (2 * h), atol=1e-6)
    np.testing.assert_allclose(r_ddot, (r_dot_plus - r_dot_minus) / (2 * h), atol=1e-5)


@pytest.mark.parametrize("sign", [1.0, -1.0])
def test_twice_continuously_differentiable_at_the_knee(sign):
    c, knee = 0.25, 0.25 - BAND
    below = soft_clip(sign * (knee - 1e-9), sign * 0.4, 1.0, c, 0.03, -0.1, BAND)
    above = soft_clip(sign * (knee + 1e-9), sign * 0.4, 1.0, c, 0.03, -0.1, BAND)
    np.testing.assert_allclose(below, above, atol=1e-6)


def test_elementwise_on_arrays():
    s = np.array([0.1, 0.4, -0.4])
    r, _, _ = soft_clip(s, np.zeros(3), np.zeros(3), np.array([0.25, 0.25, 0.35]), 0.0, 0.0, BAND)
    assert r[0] == 0.1
    assert 0.2 < r[1] < 0.25
    assert -0.35 < r[2] < -0.3
