import numpy as np
import pytest

from safeadmit_drake.laws.residual_observer import packed_residual_update, ramp_lag, residual_update

J, B, A_M = 0.0023, 0.0844, 0.129
T = 1e-3


def link_velocity(t, voltage, torque_slope, torque_offset):
    """Exact ω(t) of eq.hardwareeq from rest with constant V and τ = offset + slope·t."""
    a = B / J
    c0 = (A_M * voltage + torque_offset) / B
    c1 = torque_slope / B
    # ω = c0 + c1 (t - 1/a) + (c1/a - c0) e^{-a t}
    return c0 + c1 * (t - 1.0 / a) + (c1 / a - c0) * np.exp(-a * t)


def run_observer(gain, voltage, torque_slope, torque_offset, duration, noise=None):
    t = np.arange(0.0, duration + 0.5 * T, T)
    omega = link_velocity(t, voltage, torque_slope, torque_offset)
    if noise is not None:
        omega = omega + noise
    z, r = 0.0, np.zeros_like(t)
    for k in range(1, t.size):
        z = residual_update(z, omega[k - 1], omega[k], A_M * voltage, T, J, B, gain)
        r[k] = gain * z
    return t, r


@pytest.mark.parametrize("gain", [20.0, 50.0, 200.0])
@pytest.mark.parametrize("torque, voltage", [(0.1, 0.0), (-0.05, 1.5)])
def test_converges_to_a_constant_torque_with_the_first_order_lag(gain, torque, voltage):
    t, r = run_observer(gain, voltage, 0.0, torque, duration=10.0 / gain)
    assert r[-1] == pytest.approx(torque, rel=1e-4)
    # Sampled first-order lag r_k = τ (1 - (1 - K_O T)^k), up to the trapezoid
    # rule's error on the damping term; close to the continuous 1 - e^{-K_O t}.
    k = np.arange(t.size)
    np.testing.assert_allclose(r, torque * (1.0 - (1.0 - gain * T) ** k), atol=1e-3 * abs(torque))
    assert np.max(np.abs(r - torque * (1.0 - np.exp(-gain * t)))) < 0.25 * gain * T * abs(torque)


@pytest.mark.parametrize("gain", [20.0, 50.0, 100.0])
def test_lags_a_torque_ramp_by_one_over_the_observer_gain(gain):
    slope = 0.4
    t, r = run_observer(gain, 0.5, slope, 0.0, duration=20.0 / gain)
    lag = (slope * t[-1] - r[-1]) / slope
    assert lag == pytest.approx(ramp_lag(gain, T), abs=1e-6)
    assert lag == pytest.approx(1.0 / gain, abs=T)


def test_voltage_alone_gives_no_residual():
    _, r = run_observer(50.0, 2.0, 0.0, 0.0, duration=0.5)
    assert np.max(np.abs(r)) < 1e-4 * A_M * 2.0
    assert abs(r[-1]) < 1e-9


def test_velocity_noise_enters_scaled_by_gain_and_inertia():
    gain, bound = 100.0, 0.05
    rng = np.random.default_rng(1)
    duration = 2.0
    noise = rng.uniform(-bound, bound, size=int(round(duration / T)) + 1)
    _, r = run_observer(gain, 0.0, 0.0, 0.0, duration, noise=noise)
    spread = np.std(r[200:])
    expected = gain * J * bound / np.sqrt(3.0)
    assert spread == pytest.approx(expected, rel=0.15)


def test_zero_elapsed_time_returns_the_committed_sample():
    z = residual_update(0.3, 1.0, 1.0, 0.7, 0.0, J, B, 50.0)
    assert z == pytest.approx(0.3)


def test_vectorized_over_joints():
    z = residual_update([0.0, 0.1], [0.0, 1.0], [0.5, 1.0], [0.0, 0.2], T, J, B, 50.0)
    assert z.shape == (2,)
    assert z[0] == pytest.approx(J * 0.5 + T * B * 0.25)


@pytest.mark.parametrize("seed", range(10))
def test_the_packed_update_is_residual_update(seed):
    """The compiled update on ``[z, ω, t]`` of the last sample: residual_update to a few ulps of its terms."""
    rng = np.random.default_rng(seed)
    n = 3
    z, omega_last, omega, torque = (rng.normal(size=n) for _ in range(4))
    inertia, damping, gain = rng.uniform(0.01, 0.1, n), rng.uniform(0, 0.05, n), rng.uniform(10, 500, n)
    t_last, t = 1.25, 1.25 + rng.uniform(0, 1e-3)
    elapsed = t - t_last  # as the packed update takes it from the two times
    expected = residual_update(z, omega_last, omega, torque, elapsed, inertia, damping, gain)
    memory = np.concatenate([z, omega_last, [t_last]])
    got = packed_residual_update(memory, omega, torque, t, inertia, damping, gain)
    scale = np.abs(z).max() + np.abs(inertia * (omega - omega_last)).max() + elapsed * np.abs(torque).max()
    np.testing.assert_allclose(got, expected, rtol=0, atol=16 * np.finfo(float).eps * scale)
