"""The raised-cosine bumps of the campaigns' force family."""

import numpy as np
import pytest

from safeadmit_drake.laws.force_profiles import bump_force, bump_force_rate_bound

BUMPS = [[2.0, 0.5, 0.0, 1.5, -0.5], [5.0, 1.0, 0.0, -2.0, 0.25]]
PUSH = [[15.5, 1.0, 9.0, 2.0, 0.0]]  # the paper-smooth push of eq:external_force with a = (1, 0)


def test_each_bump_peaks_at_its_centre_and_vanishes_outside():
    np.testing.assert_allclose(bump_force(2.0, BUMPS), [1.5, -0.5], atol=1e-15)
    np.testing.assert_allclose(bump_force(5.0, BUMPS), [-2.0, 0.25], atol=1e-15)
    np.testing.assert_allclose(bump_force(2.25, BUMPS), [0.75, -0.25], atol=1e-15)  # half height at w/2
    for t in (0.0, 1.5, 2.5, 3.9, 6.0, 9.0):
        np.testing.assert_array_equal(bump_force(t, BUMPS), [0.0, 0.0])


def test_the_force_is_continuously_differentiable_and_its_rate_meets_the_bound():
    t = np.linspace(0.0, 7.0, 70001)
    f = np.array([bump_force(ti, BUMPS) for ti in t])
    rate = np.diff(f, axis=0) / np.diff(t)[:, None]
    # Steps of the difference quotient stay at f'' dt (3e-3 here): no jump in the derivative.
    assert np.max(np.abs(np.diff(rate, axis=0))) < 1e-2
    bound = bump_force_rate_bound(BUMPS)
    # The grid misses the steepest point by dt/2 at most: low by ½ (π/w)² (dt/2)² ≈ 1e-8 relative.
    np.testing.assert_allclose(np.max(np.abs(rate), axis=0), bound, rtol=1e-6)
    assert bound == pytest.approx([np.pi * 1.5 / 1.0, np.pi * 0.5 / 1.0])


def test_a_push_with_a_plateau_is_the_papers_smooth_push():
    from safeadmit_drake.laws.force_profiles import paper_force

    for t in np.linspace(0.0, 30.0, 3001):
        np.testing.assert_allclose(bump_force(t, PUSH), paper_force(t, [1.0, 0.0]), atol=1e-12)
