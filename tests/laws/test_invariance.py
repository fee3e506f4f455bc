import math

import numpy as np
import pytest

from safeadmit_drake.laws.invariance import (
    a2_condition_margin,
    axis_invariance_value,
    box_axis_terms,
    invariance_function,
    invariance_function_array,
    literal_indicator_value,
)


def test_phi_is_h_while_moving_away():
    assert invariance_function(-0.2, -1.0, -3.0) == -0.2
    assert invariance_function(-0.2, 0.0, -3.0) == -0.2


@pytest.mark.parametrize("h, h_dot, gamma", [(-0.3, 0.5, -2.0), (-0.01, 0.1, -0.5), (0.0, 0.2, -4.0)])
def test_phi_is_the_peak_of_h_under_constant_braking(h, h_dot, gamma):
    t = np.linspace(0, -h_dot / gamma, 10001)
    peak = np.max(h + h_dot * t + 0.5 * gamma * t**2)
    assert invariance_function(h, h_dot, gamma) == pytest.approx(peak, abs=1e-9)


def test_phi_is_continuous_at_zero_velocity():
    below = invariance_function(-0.1, -1e-9, -2.0)
    above = invariance_function(-0.1, 1e-9, -2.0)
    assert above - below == pytest.approx(0.0, abs=1e-12)


def test_phi_is_infinite_when_braking_is_impossible():
    assert math.isinf(invariance_function(-0.1, 0.1, 0.0))
    assert math.isinf(invariance_function(-0.1, 0.1, 1.0))


def test_array_form_matches_the_scalar_law():
    rng = np.random.default_rng(0)
    h, h_dot = rng.normal(size=(2, 50))
    gamma = -rng.uniform(0.1, 5, size=50)
    expected = [invariance_function(*args) for args in zip(h, h_dot, gamma, strict=True)]
    np.testing.assert_array_equal(invariance_function_array(h, h_dot, gamma), expected)


def test_box_terms_signs_and_braking_gamma():
    # Reference at ξ_r = 0.1 + 0.12 moving up at 0.3, bound η̄ = 0.235 shrinking at 0.01.
    upper, lower = box_axis_terms(0.12, 0.3, 2.0, 40.0, 0.1, 0.235, -0.01, 0.002)
    assert upper[0] == pytest.approx(0.22 - 0.235)
    assert upper[1] == pytest.approx(0.3 + 0.01)
    # γ: stiff mode at rest on the upper boundary, e = η̄ - ξ_d, minus the bound's curvature.
    assert upper[2] == pytest.approx(2.0 - 40.0 * (0.235 - 0.1) - 0.002)
    assert lower[0] == pytest.approx(-0.22 - 0.235)
    assert lower[1] == pytest.approx(-0.3 + 0.01)
    assert lower[2] == pytest.approx(-(2.0 - 40.0 * (-0.235 - 0.1)) - 0.002)


def test_gamma_is_negative_everywhere_when_the_a2_condition_holds():
    xi_d, eta, k2, f = 0.1, 0.225, 40.0, 2.0
    assert a2_condition_margin(k2, eta, xi_d, f, 1.0) >= 0
    rng = np.random.default_rng(2)
    for e_r, e_r_dot, force in zip(
        rng.uniform(-0.3, 0.3, 200), rng.normal(size=200), rng.uniform(-f, f, 200), strict=True
    ):
        upper, lower = box_axis_terms(e_r, e_r_dot, force, k2, xi_d, eta, 0.0, 0.0)
        assert upper[2] < 0 and lower[2] < 0
        assert math.isfinite(axis_invariance_value(upper, lower))


def test_a2_condition_margin_of_the_paper_and_a_violation():
    # Paper: k2 = 40, η̄_min = 0.24 - 0.015, ξ_d = 0.1, |f| ≤ 2: 40·0.125 - 4 = 1.
    assert a2_condition_margin(40.0, 0.225, 0.1, 2.0, 1.0) == pytest.approx(1.0)
    assert a2_condition_margin(20.0, 0.225, 0.1, 2.0, 1.0) < 0


def test_literal_indicator_uses_the_nearer_constraint():
    upper, lower = box_axis_terms(0.0, 0.05, 0.0, 40.0, 0.1, 0.235, 0.0, 0.0)
    # Near the upper bound, moving up: ḣ > 0, so the literal law wants mode 2.
    assert literal_indicator_value(upper, lower) == pytest.approx(0.05)
    upper, lower = box_axis_terms(0.0, -0.05, 0.0, 40.0, 0.1, 0.235, 0.0, 0.0)
    assert literal_indicator_value(upper, lower) < 0
