import numpy as np
import pytest

from safeadmit_drake.laws.sensor_models import UniformNoise, encoder_resolution, quantize_angle


@pytest.mark.parametrize("counts", [4096, 1000, 8])
def test_quantized_angle_is_whole_counts_within_half_a_count(counts):
    angle = np.linspace(-3.0, 3.0, 2001)
    step = encoder_resolution(counts)
    measured = quantize_angle(angle, counts)
    np.testing.assert_allclose(measured / step, np.round(measured / step), atol=1e-9)
    assert np.max(np.abs(measured - angle)) <= 0.5 * step + 1e-12
    assert np.max(np.abs(measured - angle)) > 0.45 * step


def test_quantization_is_monotone_and_odd():
    angle = np.linspace(-1.0, 1.0, 5001)
    measured = quantize_angle(angle, 4096)
    assert np.all(np.diff(measured) >= 0)
    np.testing.assert_allclose(quantize_angle(-angle, 4096), -measured, atol=1e-15)


def test_resolution_of_the_srv02_encoder():
    assert encoder_resolution(4096) == pytest.approx(1.5339807878856412e-3)


@pytest.mark.parametrize("bound", [0.05, 1.0])
def test_noise_is_bounded_and_uniform(bound):
    noise = UniformNoise(bound, seed=3)
    samples = np.array([noise.sample(k)[0] for k in range(20000)])
    assert np.max(np.abs(samples)) <= bound
    assert np.max(samples) > 0.99 * bound and np.min(samples) < -0.99 * bound
    assert np.mean(samples) == pytest.approx(0.0, abs=0.02 * bound)
    assert np.var(samples) == pytest.approx(bound**2 / 3.0, rel=0.03)
    assert abs(np.corrcoef(samples[1:], samples[:-1])[0, 1]) < 0.03


def test_noise_is_a_function_of_seed_and_index_only():
    forward = UniformNoise(0.05, seed=7, size=2)
    backward = UniformNoise(0.05, seed=7, size=2)
    indices = [0, 5, 1023, 1024, 50000]
    first = [forward.sample(k).copy() for k in indices]
    second = [backward.sample(k).copy() for k in reversed(indices)][::-1]
    np.testing.assert_array_equal(first, second)
    other = UniformNoise(0.05, seed=8, size=2)
    assert not np.allclose(first, [other.sample(k) for k in indices])
    assert first[0].shape == (2,)
