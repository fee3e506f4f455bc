"""The compiled sample of the proposed controller against the laws it is made of."""

import itertools

import numpy as np
import pytest

from safeadmit_drake.laws.adaptive import active_entries, switched_gain_rates
from safeadmit_drake.laws.admittance import admittance_command
from safeadmit_drake.laws.box_bound import BoxBound
from safeadmit_drake.laws.compiled_proposed import LAW_CODES, axis_table, proposed_sample, sample_layout
from safeadmit_drake.laws.invariance import axis_invariance_value
from safeadmit_drake.laws.switching import ReferenceBox, SwitchingLaw

M_AXES, N_JOINTS = 3, 7
EPS = np.finfo(float).eps


def _problem(seed):
    """A random sample: a box near which the reference runs, so both modes and switches occur."""
    rng = np.random.default_rng(seed)
    m, w = M_AXES, 2 * M_AXES
    bound = BoxBound.from_lists(
        rng.uniform(0.08, 0.12, m).tolist(),
        rng.uniform(0.0, 0.02, m).tolist(),
        rng.uniform(0.5, 3.0, m).tolist(),
        rng.uniform(0, 6.0, m).tolist(),
    )
    axes = {
        "desired_position": rng.uniform(-0.02, 0.02, m),
        "mass": rng.uniform(1.0, 3.0, m),
        "damping": rng.uniform(5.0, 20.0, m),
        "stiffness": rng.uniform(10.0, 50.0, m),
        "stiff_stiffness": rng.uniform(200.0, 400.0, m),
    }
    modes_list = list(itertools.product((1, 2), repeat=m))
    return {
        "t": float(rng.uniform(0, 10)),
        "position": rng.normal(0, 0.05, m),
        "velocity": rng.normal(0, 0.2, m),
        "force": rng.normal(0, 3.0, m),
        "reference": np.r_[rng.normal(0, 0.07, m), rng.normal(0, 0.3, m)],
        "modes": rng.choice([1.0, 2.0], m),
        "estimates": rng.normal(0, 5.0, 2 * m * w),
        "torque_gain": rng.normal(size=(N_JOINTS, m)),
        "torque_offset": rng.normal(size=N_JOINTS),
        "jacobian": rng.normal(size=(m, N_JOINTS)),
        "bound": bound,
        "axes": axes,
        "envelope": 0.01,
        "steps": {p: rng.normal(size=(w, w)) for p in modes_list},
        "inputs": {p: rng.normal(size=(w, m)) for p in modes_list},
        "adaptation": rng.normal(size=(m, w)),
        "period": 1e-3,
    }


def _compiled(problem, law, hysteresis):
    a, bound = problem["axes"], problem["bound"]
    axes = axis_table(
        M_AXES,
        offset=bound.offset,
        amplitude=bound.amplitude,
        frequency=bound.frequency,
        phase=bound.phase,
        **a,
    )
    modes_list = list(itertools.product((1, 2), repeat=M_AXES))
    return proposed_sample(
        problem["t"],
        problem["position"],
        problem["velocity"],
        problem["force"],
        problem["reference"],
        problem["modes"],
        problem["estimates"],
        problem["torque_gain"],
        problem["torque_offset"],
        problem["jacobian"],
        axes,
        problem["envelope"],
        LAW_CODES[law],
        hysteresis,
        np.stack([problem["steps"][p] for p in modes_list]),
        np.stack([problem["inputs"][p] for p in modes_list]),
        problem["adaptation"],
        problem["period"],
    )


def _laws(problem, law, hysteresis):
    """Steps 1-4 of SampledProposedController from the laws in Python."""
    a, m = problem["axes"], M_AXES
    switching = SwitchingLaw(law, hysteresis)
    box = ReferenceBox.from_arrays(
        problem["bound"], problem["envelope"], a["stiff_stiffness"], a["mass"], a["desired_position"]
    )
    E = np.r_[problem["position"] - a["desired_position"], problem["velocity"]]
    E_r, f, t = problem["reference"], problem["force"], problem["t"]
    modes, phis, guards = [], [], []
    for i, mode in enumerate(int(p) for p in problem["modes"]):
        upper, lower = box.axis_terms(t, i, E_r[i], E_r[m + i], f[i])
        phi = axis_invariance_value(upper, lower)
        guard = switching.guard(mode, upper, lower, phi)
        modes.append(switching.next_mode(mode, guard))
        phis.append(phi)
        guards.append(guard)
    p = tuple(modes)
    K = problem["estimates"][active_entries(p)].reshape(m, 2 * m)
    u = admittance_command(E[:m], E[m:], K @ E + f, a["mass"], a["damping"], a["stiffness"])
    E_r_next = problem["steps"][p] @ E_r + problem["inputs"][p] @ f
    rates = switched_gain_rates(problem["adaptation"], E - E_r, E, p)
    estimates = problem["estimates"] + problem["period"] * rates.ravel()
    torque = problem["torque_gain"] @ u + problem["torque_offset"] - problem["jacobian"].T @ f
    switches = sum(int(q) != int(p0) for q, p0 in zip(p, problem["modes"], strict=True))
    return {
        "command": u,
        "reference": E_r_next,
        "modes": np.array(p, dtype=float),
        "estimates": estimates,
        "phis": np.array(phis),
        "guards": np.array(guards),
        "torque": torque,
        "switches": switches,
    }


@pytest.mark.parametrize("seed", range(40))
@pytest.mark.parametrize(
    ("law", "hysteresis"), [("hysteresis", 1e-3), ("hysteresis", 0.05), ("literal", 0.0), ("off", 1e-3)]
)
def test_the_sample_is_the_laws(seed, law, hysteresis):
    """Every entry of the compiled sample equals the laws' own to a few ulps of its terms."""
    problem = _problem(seed)
    out = _compiled(problem, law, hysteresis)
    expected = _laws(problem, law, hysteresis)
    layout = sample_layout(M_AXES)
    assert out.size == layout["torque"].start + N_JOINTS + 1
    for name, value in expected.items():
        got = out[layout[name]]
        if name in ("modes", "switches"):
            np.testing.assert_array_equal(got, value, err_msg=name)
        else:
            # Sums of a dozen products of terms of order one, in another order: 1e3 ulps of the largest term.
            np.testing.assert_allclose(
                got, value, rtol=1e3 * EPS, atol=1e3 * EPS * np.abs(value).max(), err_msg=name
            )


def test_the_problems_reach_both_modes_and_switches():
    """The random samples above are not all of one kind: modes 1 and 2 and switches all occur."""
    seen_modes, switches = set(), 0
    for seed in range(40):
        result = _laws(_problem(seed), "hysteresis", 1e-3)
        seen_modes.update(result["modes"].tolist())
        switches += result["switches"]
    assert seen_modes == {1.0, 2.0}
    assert switches >= 10


def test_an_axis_the_stiff_mode_cannot_brake_has_an_infinite_invariance_value():
    """γ ≥ 0 with ḣ > 0 (no braking possible): Φ = +inf and the axis goes stiff, as the law says."""
    problem = _problem(0)
    problem["axes"]["stiff_stiffness"][:] = 0.0
    problem["force"][:] = 50.0
    problem["reference"][M_AXES:] = 1.0
    problem["modes"][:] = 1.0
    out = _compiled(problem, "hysteresis", 1e-3)
    layout = sample_layout(M_AXES)
    assert np.isinf(out[layout["phis"]][0])
    assert out[layout["modes"]][0] == 2.0
