"""The compiled force profiles against their Python forms, bump_force and paper_force."""

import numpy as np
import pytest

from safeadmit_drake.laws.compiled_force_profiles import compiled_bump_force, compiled_paper_force
from safeadmit_drake.laws.force_profiles import bump_force, paper_force

EPS = np.finfo(float).eps


@pytest.mark.parametrize("seed", range(10))
def test_the_compiled_pushes_are_bump_force(seed):
    """Before, on the flanks, on the plateaus, between and after pushes (some overlapping): a few ulps."""
    rng = np.random.default_rng(seed)
    K, m = 4, 3
    bumps = np.column_stack(
        [rng.uniform(2, 18, K), rng.uniform(0.2, 2, K), rng.uniform(0, 3, K), rng.normal(0, 5, (K, m))]
    )
    values = []
    for t in np.linspace(0.0, 22.0, 2201):
        expected = bump_force(t, bumps)
        got = compiled_bump_force(float(t), bumps)
        np.testing.assert_allclose(got, expected, rtol=4 * EPS, atol=4 * EPS * np.abs(bumps[:, 3:]).sum())
        values.append(expected)
    values = np.array(values)
    assert (values == 0).all(axis=1).any() and (values != 0).all(axis=1).any()  # the draws reach both


@pytest.mark.parametrize("variant", ["paper-smooth", "paper-literal"])
def test_the_compiled_paper_force_is_eq_external_force(variant):
    """On every piece of eq:external_force and at its breaks, the same force to an ulp of ``2a``."""
    amplitude = np.array([3.0, -1.5])
    times = np.concatenate(
        [np.linspace(0.0, 25.0, 2501), [10.0, 11.0, 20.0, 21.0], np.nextafter([10.0, 21.0], 0)]
    )
    for t in times:
        expected = paper_force(t, amplitude, variant)
        got = compiled_paper_force(float(t), amplitude, variant == "paper-literal")
        np.testing.assert_allclose(got, expected, rtol=0, atol=2 * EPS * 2 * np.abs(amplitude).max())
