import numpy as np
import pytest

from safeadmit_drake.systems.tachometer import Tachometer


def _read(tachometer, t, omega):
    context = tachometer.CreateDefaultContext()
    context.SetTime(t)
    tachometer.GetInputPort("angular_velocity").FixValue(context, omega)
    return tachometer.GetOutputPort("measured_velocity").Eval(context).copy()


def test_noise_is_bounded_and_fills_the_bound():
    tachometer = Tachometer(0.05, 1000.0, seed=0)
    noise = np.array([_read(tachometer, k * 1e-3, [1.5])[0] - 1.5 for k in range(3000)])
    assert np.max(np.abs(noise)) <= 0.05
    assert np.max(noise) > 0.049 and np.min(noise) < -0.049
    assert np.std(noise) == pytest.approx(0.05 / np.sqrt(3), rel=0.05)


def test_one_sample_per_period():
    tachometer = Tachometer(0.05, 1000.0, seed=1)
    at_sample = _read(tachometer, 7e-3, [0.0])
    np.testing.assert_array_equal(_read(tachometer, 7.9e-3, [0.0]), at_sample)
    assert _read(tachometer, 8e-3, [0.0])[0] != at_sample[0]
    assert tachometer.sample_index(0.003) == 3
    assert tachometer.sample_index(29.999) == 29999


def test_noise_is_reproducible_and_seeded():
    times = [0.0, 0.0105, 2.0]
    first = [_read(Tachometer(0.05, 1000.0, seed=4), t, [0.0]) for t in times]
    again = [_read(Tachometer(0.05, 1000.0, seed=4), t, [0.0]) for t in reversed(times)][::-1]
    other = [_read(Tachometer(0.05, 1000.0, seed=5), t, [0.0]) for t in times]
    np.testing.assert_array_equal(first, again)
    assert not np.allclose(first, other)


def test_zero_bound_passes_the_velocity_through():
    np.testing.assert_array_equal(_read(Tachometer(0.0, 500.0), 0.3, [-2.0]), [-2.0])


def test_rejects_a_nonpositive_rate():
    with pytest.raises(ValueError):
        Tachometer(0.05, 0.0)
