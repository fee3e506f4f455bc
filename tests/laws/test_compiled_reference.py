"""The continuous reference model's compiled rate and guards against the laws they are made of."""

import numpy as np
import pytest

from safeadmit_drake.laws.admittance import (
    input_matrix,
    mode_matrix,
    reference_model_rate,
    second_order_matrix,
)
from safeadmit_drake.laws.box_bound import BoxBound
from safeadmit_drake.laws.compiled_proposed import LAW_CODES
from safeadmit_drake.laws.compiled_reference import guard_table, reference_guards, reference_rate
from safeadmit_drake.laws.invariance import axis_invariance_value
from safeadmit_drake.laws.switching import ReferenceBox, SwitchingLaw

M_AXES = 3
EPS = np.finfo(float).eps
CAP = 1e3


def _problem(seed):
    """A random reference near its box, so that both modes, both signs of each guard and Φ = +∞ occur."""
    rng = np.random.default_rng(seed)
    m = M_AXES
    return {
        "t": float(rng.uniform(0, 10)),
        "bound": BoxBound.from_lists(
            rng.uniform(0.08, 0.12, m),
            rng.uniform(0.0, 0.02, m),
            rng.uniform(0.5, 3.0, m),
            rng.uniform(0, 6, m),
        ),
        "desired_position": rng.uniform(-0.02, 0.02, m),
        "mass": rng.uniform(1.0, 3.0, m),
        "compliant": (rng.uniform(10.0, 50.0, m), rng.uniform(5.0, 20.0, m)),
        # A weak stiff mode on every third draw: no braking possible (γ ≥ 0) where the force pushes out.
        "stiff": (rng.uniform(0.0, 1.0 if seed % 3 == 0 else 400.0, m), rng.uniform(20.0, 60.0, m)),
        "reference": np.r_[rng.normal(0, 0.07, m), rng.normal(0, 0.3, m)],
        "force": rng.normal(0, 5.0, m),
        "modes": rng.choice([1.0, 2.0], m),
        "envelope": 0.01,
    }


@pytest.mark.parametrize("seed", range(30))
def test_the_rate_is_eq_refmodels_of_the_modes(seed):
    """``Ė_r = A_p E_r + B_a f`` with A_p's rows from each axis's mode, to a few ulps of its terms."""
    problem = _problem(seed)
    A_p = mode_matrix(
        problem["modes"], second_order_matrix(*problem["compliant"]), second_order_matrix(*problem["stiff"])
    )
    expected = reference_model_rate(
        A_p, input_matrix(problem["mass"]), problem["reference"], problem["force"]
    )
    got = reference_rate(
        problem["reference"],
        problem["modes"],
        np.array(problem["compliant"]),
        np.array(problem["stiff"]),
        1.0 / problem["mass"],
        problem["force"],
    )
    np.testing.assert_allclose(got, expected, rtol=8 * EPS, atol=8 * EPS * np.abs(expected).max())


def _axes(problem):
    return guard_table(problem["bound"], problem["desired_position"], problem["mass"], problem["stiff"][0])


@pytest.mark.parametrize("seed", range(30))
@pytest.mark.parametrize(
    ("law", "hysteresis"), [("hysteresis", 1e-3), ("hysteresis", 0.05), ("literal", 0.0)]
)
def test_the_guards_are_the_switching_law_on_the_box(seed, law, hysteresis):
    """Each axis's guard and Φ_max are SwitchingLaw.guard and eq.Phidef on ReferenceBox's terms.

    The compiled law divides the force by M_a where the box multiplies by M_a⁻¹ (one rounding
    apart), and Φ = h - ḣ²/2γ amplifies that by at most |ḣ²/2γ| / |h|: 1e3 ulps of the terms.
    """
    problem = _problem(seed)
    switching = SwitchingLaw(law, hysteresis)
    box = ReferenceBox.from_arrays(
        problem["bound"],
        problem["envelope"],
        problem["stiff"][0],
        problem["mass"],
        problem["desired_position"],
    )
    E_r, f, m = problem["reference"], problem["force"], M_AXES
    got = reference_guards(
        problem["t"],
        E_r,
        f,
        problem["modes"],
        _axes(problem),
        problem["envelope"],
        LAW_CODES[law],
        hysteresis,
        CAP,
    )
    for i, mode in enumerate(int(p) for p in problem["modes"]):
        upper, lower = box.axis_terms(problem["t"], i, E_r[i], E_r[m + i], f[i])
        phi = axis_invariance_value(upper, lower)
        guard = min(switching.guard(mode, upper, lower), CAP)
        np.testing.assert_allclose(got[:, i], [guard, phi], rtol=1e3 * EPS, atol=1e3 * EPS)


def test_the_draws_reach_both_signs_and_the_cap():
    """The draws above are not all of one kind: guards of both signs and the capped +∞ occur."""
    guards = np.concatenate(
        [
            reference_guards(
                p["t"], p["reference"], p["force"], p["modes"], _axes(p), p["envelope"], 0, 1e-3, CAP
            )[0]
            for p in map(_problem, range(30))
        ]
    )
    assert (guards < 0).any() and ((guards > 0) & (guards < CAP)).any() and (guards == CAP).any()
