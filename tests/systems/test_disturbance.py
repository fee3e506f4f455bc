import numpy as np
import pytest

from safeadmit_drake.systems.disturbance import Disturbance, disturbance_samples


def _sample(system, times):
    context = system.CreateDefaultContext()
    port = system.GetOutputPort("disturbance")
    values = []
    for t in times:
        context.SetTime(t)
        values.append(port.Eval(context).copy())
    return np.array(values)


def test_zero_outside_the_window_and_bounded_inside():
    system = Disturbance([1.0, 1.0], seed=3)
    outside = _sample(system, [0.0, 10.0, 14.99, 25.01, 29.0])
    np.testing.assert_array_equal(outside, 0.0)
    inside = _sample(system, np.linspace(15.01, 24.99, 2000))
    assert np.all(inside >= -0.1 - 1e-12) and np.all(inside <= 0.15 + 1e-12)
    # Mean of 0.1 sin(50t) + 0.05 r_o is 0.025.
    assert np.mean(inside) == pytest.approx(0.025, abs=0.003)


def test_samples_are_the_formula_at_the_sample_rate():
    times, values = disturbance_samples([1.0], 0.1, 50.0, 0.05, 15.0, 25.0, 1000.0, seed=0)
    inner = (times > 15.0) & (times < 25.0)
    r_o = (values[0, inner] - 0.1 * np.sin(50 * times[inner])) / 0.05
    assert np.all((r_o >= 0) & (r_o <= 1))
    np.testing.assert_allclose(np.diff(times[inner]), 1e-3, rtol=1e-9)
    rng = np.random.default_rng(0)
    np.testing.assert_allclose(r_o, rng.uniform(0, 1, size=(1, r_o.size))[0], atol=1e-9)


def test_seeded_and_reproducible():
    times = np.linspace(15.1, 24.9, 50)
    a = _sample(Disturbance([1.0, 1.0], seed=7), times)
    b = _sample(Disturbance([1.0, 1.0], seed=7), times)
    c = _sample(Disturbance([1.0, 1.0], seed=8), times)
    np.testing.assert_array_equal(a, b)
    assert not np.allclose(a, c)
    assert not np.allclose(a[:, 0], a[:, 1])  # independent draws per axis


def test_holds():
    first = Disturbance([1.0], seed=1, hold="first_order")
    zero = Disturbance([1.0], seed=1, hold="zero_order")
    t = 20.0 + np.array([0.1, 0.35, 0.6, 0.9]) * 1e-3  # inside one sample period
    held = _sample(zero, t)
    np.testing.assert_allclose(held[:, 0], held[0, 0])
    linear = _sample(first, t)[:, 0]
    slopes = np.diff(linear) / np.diff(t)
    np.testing.assert_allclose(slopes, slopes[0], rtol=1e-6)
    with pytest.raises(ValueError, match="unknown hold"):
        Disturbance([1.0], hold="cubic")


@pytest.mark.parametrize("start, end", [(0.0, 2.0), (3.0, 3.5)])
def test_window_may_start_at_time_zero(start, end):
    system = Disturbance([1.0], start=start, end=end, seed=2)
    inside = _sample(system, np.linspace(start + 0.01, end - 0.01, 20))
    assert np.all(inside != 0.0)
    np.testing.assert_array_equal(_sample(system, [end + 0.01, end + 5.0]), 0.0)
