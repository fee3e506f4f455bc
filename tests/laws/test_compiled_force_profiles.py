"""The compiled pushes against bump_force, their Python form."""

import numpy as np
import pytest

from safeadmit_drake.laws.compiled_force_profiles import compiled_bump_force
from safeadmit_drake.laws.force_profiles import bump_force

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
