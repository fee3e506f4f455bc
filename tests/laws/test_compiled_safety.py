"""The compiled safety laws against their Python forms, on random samples with faults of each kind."""

import numpy as np
import pytest

from safeadmit_drake.laws.box_bound import BoxBound
from safeadmit_drake.laws.compiled_safety import (
    BOX_FAULT,
    JOINT_FAULT,
    NO_FAULT,
    TORQUE_FAULT,
    fault_kind,
    limited_torque,
)
from safeadmit_drake.laws.safety_limits import box_fault, joint_limit_fault, limit_torque, torque_fault

LIMIT = np.array([87.0, 87.0, 87.0, 87.0, 12.0, 12.0, 12.0])
RATE = np.full(7, 1000.0)
LOWER, UPPER = np.full(7, -2.5), np.array([2.5, 2.5, 2.5, np.inf, 2.5, 2.5, 2.5])
BOUND = BoxBound.from_lists([0.05, 0.04, 0.06], [0.01, 0.0, 0.02], [1.0, 0.0, 3.0], [0.0, 0.0, 0.5])


@pytest.mark.parametrize("seed", range(5))
def test_the_compiled_limiter_gives_the_python_laws_numbers_to_the_last_bit(seed):
    rng = np.random.default_rng(seed)
    for _ in range(200):
        previous = rng.uniform(-1, 1, 7) * LIMIT
        command = previous + rng.normal(0, 3, 7) * rng.choice([0.1, 1.0, 100.0])
        command[rng.random(7) < 0.1] = rng.choice([np.nan, np.inf, -np.inf])
        period = rng.choice([1e-3, 2.5e-4])
        expected = limit_torque(command, previous, LIMIT, RATE, period)
        np.testing.assert_array_equal(limited_torque(command, previous, LIMIT, RATE, period), expected)


def _python_kind(command, q, position, t, fault_ratio, margin, box_margin):
    k, _, _ = BOUND.evaluate(t)
    if torque_fault(command, LIMIT, fault_ratio):
        return TORQUE_FAULT
    if joint_limit_fault(q, LOWER, UPPER, margin):
        return JOINT_FAULT
    if box_fault(position, k, box_margin):
        return BOX_FAULT
    return NO_FAULT


@pytest.mark.parametrize("seed", range(5))
def test_the_compiled_monitor_finds_the_fault_the_python_checks_find(seed):
    rng = np.random.default_rng(seed)
    kinds = set()
    for _ in range(400):
        command = rng.uniform(-1.2, 1.2, 7) * LIMIT * 1.5 * rng.choice([0.5, 1.0])
        q = rng.uniform(-2.5, 2.5, 7) * rng.choice([0.9, 1.0])
        position = rng.uniform(-0.08, 0.08, 3) * rng.choice([0.5, 1.0])
        for values in (command, q, position):
            if rng.random() < 0.05:
                values[rng.integers(values.size)] = rng.choice([np.nan, np.inf])
        t, fault_ratio, margin, box_margin = rng.uniform(0, 30), 1.5, rng.choice([0.0, 0.05]), 0.005
        expected = _python_kind(command, q, position, t, fault_ratio, margin, box_margin)
        kinds.add(expected)
        found = fault_kind(command, LIMIT, fault_ratio, q, LOWER, UPPER, margin, position, BOUND.offset,
                           BOUND.amplitude, BOUND.frequency, BOUND.phase, t, box_margin)
        assert found == expected
    assert kinds == {NO_FAULT, TORQUE_FAULT, JOINT_FAULT, BOX_FAULT}  # each kind was met
