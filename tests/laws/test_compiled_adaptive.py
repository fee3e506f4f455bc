"""The continuous adaptive gain's compiled laws against eq.Kuplaw's Python form."""

import itertools

import numpy as np
import pytest

from safeadmit_drake.laws.adaptive import active_gain, switched_gain_rates
from safeadmit_drake.laws.compiled_adaptive import applied_gain, gain_rates

EPS = np.finfo(float).eps


@pytest.mark.parametrize("m", [1, 2, 3])
@pytest.mark.parametrize("seed", range(10))
def test_the_rates_are_eq_kuplaw_on_the_active_rows(m, seed):
    """Every mode vector: the active rows follow ``-Γ B_aᵀ 𝒫 e_a Eᵀ``, the others are zero."""
    rng = np.random.default_rng(seed)
    adaptation = rng.normal(size=(m, 2 * m))
    E, E_r = rng.normal(size=2 * m), rng.normal(size=2 * m)
    for modes in itertools.product((1.0, 2.0), repeat=m):
        modes = np.array(modes)
        expected = switched_gain_rates(adaptation, E - E_r, E, modes).ravel()
        got = gain_rates(adaptation, E, E_r, modes)
        np.testing.assert_allclose(got, expected, rtol=16 * EPS, atol=16 * EPS * np.abs(expected).max())
        assert np.count_nonzero(got) == m * 2 * m


@pytest.mark.parametrize("m", [1, 2, 3])
def test_the_applied_gain_takes_each_row_from_its_axis_mode(m):
    """The same entries as active_gain, bit for bit (a copy, no arithmetic)."""
    estimates = np.random.default_rng(m).normal(size=(2, m, 2 * m))
    for modes in itertools.product((1.0, 2.0), repeat=m):
        modes = np.array(modes)
        np.testing.assert_array_equal(
            applied_gain(estimates.ravel(), modes), active_gain(estimates, modes).ravel()
        )
