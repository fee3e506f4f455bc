"""The Clopper–Pearson bound on a violation probability."""

import pytest
from scipy.stats import binom

from safeadmit_drake.verify.statistics import clopper_pearson_upper


def test_zero_in_a_thousand_gives_the_rule_of_three_bound():
    # Boost's beta inverse is good to a few ulp; the closed form loses 1/p ≈ 330 ulp (4e-14) to the
    # cancellation in 1 - 0.997 (measured 1.2e-14 apart).
    assert clopper_pearson_upper(0, 1000) == pytest.approx(1 - 0.05 ** (1 / 1000), rel=1e-12)
    assert clopper_pearson_upper(0, 1000) == pytest.approx(0.0030, abs=1e-4)


@pytest.mark.parametrize("violations, runs", [(0, 300), (1, 300), (7, 1000), (50, 100), (99, 100)])
def test_the_bound_is_the_p_at_which_so_few_violations_have_a_five_percent_chance(violations, runs):
    p = clopper_pearson_upper(violations, runs)
    # p to a few ulp, amplified by d ln F / d ln p ≈ n p ≤ 100 in the CDF: about 1e-13 (measured ≤ 4e-14).
    assert binom.cdf(violations, runs, p) == pytest.approx(0.05, rel=1e-9)
    assert p > violations / runs


def test_the_bound_grows_with_the_violations_and_is_one_when_every_run_violates():
    bounds = [clopper_pearson_upper(k, 50) for k in range(51)]
    assert all(a < b for a, b in zip(bounds, bounds[1:], strict=False))
    assert bounds[-1] == 1.0


@pytest.mark.parametrize("violations, runs", [(0, 0), (-1, 10), (11, 10)])
def test_impossible_counts_are_refused(violations, runs):
    with pytest.raises(ValueError, match="violations <= runs"):
        clopper_pearson_upper(violations, runs)
