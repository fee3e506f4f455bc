import math

import numpy as np
import pytest

from safeadmit_drake.laws.box_bound import BoxBound
from safeadmit_drake.laws.invariance import (
    axis_invariance_value,
    box_axis_terms,
    invariance_function,
)
from safeadmit_drake.laws.switching import SWITCHING_LAWS, ReferenceBox, SwitchingLaw

EPSILON = 1e-3


def _terms(h, h_dot, gamma=-1.0):
    """Upper constraint ``(h, ḣ, γ)`` and a far, receding lower one."""
    return (h, h_dot, gamma), (-1.0, -1.0, -1.0)


def _step(law, mode, upper, lower):
    return law.next_mode(mode, law.guard(mode, upper, lower))


@pytest.mark.parametrize(
    "phi, mode, expected",
    [
        (-0.01, 1, 1),
        (-1e-12, 1, 1),
        (0.0, 1, 2),
        (1e-12, 1, 2),
        (0.02, 1, 2),
        (0.02, 2, 2),
        (0.0, 2, 2),
        (-0.5 * EPSILON, 2, 2),
        (-EPSILON, 2, 1),
        (-0.01, 2, 1),
    ],
)
def test_hysteresis_enters_at_zero_and_returns_at_minus_epsilon(phi, mode, expected):
    law = SwitchingLaw("hysteresis", EPSILON)
    upper, lower = _terms(phi, -0.1)  # ḣ ≤ 0, so Φ = h
    assert axis_invariance_value(upper, lower) == phi
    assert _step(law, mode, upper, lower) == expected


@pytest.mark.parametrize("mode", [1, 2])
def test_hysteresis_guard_is_phi_plus_epsilon_in_the_stiff_mode(mode):
    law = SwitchingLaw("hysteresis", EPSILON)
    upper, lower = _terms(-0.02, 0.3, -2.0)
    phi = invariance_function(*upper)
    assert phi == pytest.approx(-0.02 + 0.3**2 / 4.0)
    expected = phi if mode == 1 else phi + EPSILON
    assert law.guard(mode, upper, lower) == expected
    assert law.guard(mode, upper, lower, phi=phi) == expected


@pytest.mark.parametrize(
    "h, h_dot, expected",
    [
        (-0.05, -0.1, 1),
        (-0.05, 0.0, 1),
        (0.0, 0.0, 1),
        (0.0, -0.1, 1),
        (-0.05, 1e-9, 2),  # Φ < 0, but ḣ > 0
        (1e-9, -0.1, 2),  # ḣ ≤ 0, but Φ = h > 0
        (-0.05, 0.5, 2),
    ],
)
@pytest.mark.parametrize("mode", [1, 2])
def test_literal_mode_one_holds_exactly_while_phi_and_h_dot_are_nonpositive(h, h_dot, expected, mode):
    law = SwitchingLaw("literal", EPSILON)
    upper, lower = _terms(h, h_dot)
    phi, nearer_h_dot = invariance_function(*upper), upper[1]
    assert (phi <= 0 and nearer_h_dot <= 0) == (expected == 1)
    assert _step(law, mode, upper, lower) == expected


def test_literal_guard_reads_the_nearer_constraint():
    law = SwitchingLaw("literal")
    # The lower constraint is nearer (larger h) and approaching; the upper one recedes.
    upper, lower = (-0.3, -0.2, -1.0), (-0.01, 0.05, -1.0)
    assert law.guard(1, upper, lower) == pytest.approx(max(invariance_function(*lower), 0.05))
    assert _step(law, 1, upper, lower) == 2


@pytest.mark.parametrize("h, h_dot", [(-0.05, -0.1), (0.0, 0.0), (0.3, 2.0), (0.1, 1.0)])
@pytest.mark.parametrize("mode", [1, 2])
def test_off_is_always_the_compliant_mode(h, h_dot, mode):
    law = SwitchingLaw("off")
    assert not law.switches
    assert _step(law, mode, *_terms(h, h_dot)) == 1


def test_no_braking_gives_an_infinite_guard_and_the_stiff_mode():
    law = SwitchingLaw("hysteresis", EPSILON)
    upper, lower = _terms(-0.05, 0.1, gamma=0.0)  # γ ≥ 0: Φ = +∞
    assert law.guard(1, upper, lower) == math.inf
    assert _step(law, 1, upper, lower) == 2


@pytest.mark.parametrize("name", SWITCHING_LAWS)
def test_every_named_law_can_be_built(name):
    assert SwitchingLaw(name).name == name
    assert SwitchingLaw(name).switches == (name != "off")


def test_unknown_law_is_rejected():
    with pytest.raises(ValueError, match="unknown switching law 'sometimes'"):
        SwitchingLaw("sometimes")


def test_reference_box_terms_are_box_axis_terms_of_the_shrunken_bound():
    bound = BoxBound.from_lists([0.25, 0.35], [0.01, 0.0], [-0.75, 0.0], [0.0, 0.0])
    box = ReferenceBox.from_arrays(bound, 0.015, [40.0, 30.0], [1.0, 2.0], [0.1, 0.2])
    t, e_r, e_r_dot, force = 3.0, 0.05, 0.2, 1.5
    k, k_dot, k_ddot = bound.evaluate(t)
    for i in range(2):
        expected = box_axis_terms(
            e_r,
            e_r_dot,
            force / [1.0, 2.0][i],
            [40.0, 30.0][i],
            [0.1, 0.2][i],
            k[i] - 0.015,
            k_dot[i],
            k_ddot[i],
        )
        upper, lower = box.axis_terms(t, i, e_r, e_r_dot, force)
        np.testing.assert_allclose([upper, lower], expected, rtol=1e-14, atol=1e-15)
