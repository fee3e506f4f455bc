import numpy as np

from safeadmit_drake.laws.safety_limits import (
    FR3_TORQUE_LIMIT,
    FR3_TORQUE_RATE_LIMIT,
    box_fault,
    joint_limit_fault,
    limit_torque,
    torque_fault,
)

T = 1e-3


def test_fr3_limits_are_seven_joints_with_the_wrist_weaker():
    assert len(FR3_TORQUE_LIMIT) == len(FR3_TORQUE_RATE_LIMIT) == 7
    assert FR3_TORQUE_LIMIT[:4] == (87.0,) * 4 and FR3_TORQUE_LIMIT[4:] == (12.0,) * 3


def test_a_command_within_both_limits_passes_unchanged():
    previous = np.array([10.0, -3.0])
    command = previous + np.array([0.5, -0.9])  # steps below 1000 N m/s × 1 ms
    np.testing.assert_array_equal(limit_torque(command, previous, [87, 12], [1000, 1000], T), command)


def test_a_step_is_limited_in_rate_then_in_magnitude():
    limit, rate = np.array([87.0, 12.0]), np.array([1000.0, 1000.0])
    torque, applied = np.zeros(2), []
    for _ in range(20):
        torque = limit_torque([100.0, -100.0], torque, limit, rate, T)
        applied.append(torque)
    applied = np.array(applied)
    steps = np.abs(np.diff(np.vstack([np.zeros(2), applied]), axis=0))
    assert np.all(steps <= rate * T + 1e-12)
    assert np.all(np.abs(applied) <= limit)
    np.testing.assert_allclose(applied[4], [5.0, -5.0])  # five steps of 1 N m
    np.testing.assert_allclose(applied[-1], [20.0, -12.0])  # the wrist joint saturated


def test_torque_faults_name_the_joint():
    assert torque_fault([1.0, 2.0], [87, 12], 1.5) is None
    assert torque_fault([1.0, 17.9], [87, 12], 1.5) is None  # saturated by the limiter, no fault
    assert "joint 1 is nan" in torque_fault([1.0, np.nan], [87, 12], 1.5)
    message = torque_fault([1.0, -18.5], [87, 12], 1.5)
    assert "joint 1" in message and "-18.5" in message and "1.5 × its limit 12" in message


def test_joint_limit_faults_keep_the_margin_and_ignore_infinite_limits():
    lower, upper = [-1.0, -np.inf], [1.0, np.inf]
    assert joint_limit_fault([0.9, 1e6], lower, upper, 0.05) is None
    message = joint_limit_fault([0.97, 0.0], lower, upper, 0.05)
    assert message.startswith("joint 0 is at 0.97, 0.03 from its limits [-1, 1]")


def test_box_faults_allow_the_margin():
    assert box_fault([0.104, -0.1], [0.1, 0.2], 0.005) is None
    assert "axis 1 is 0.006 beyond its box" in box_fault([0.0, -0.206], [0.1, 0.2], 0.005)
    assert "not finite" in box_fault([np.nan, 0.0], [0.1, 0.2], 0.005)


def test_a_non_finite_command_keeps_the_last_torque_of_its_joint():
    applied = limit_torque([np.nan, 4.0], [2.0, 3.5], [87, 12], [1000, 1000], T)
    np.testing.assert_array_equal(applied, [2.0, 4.0])
