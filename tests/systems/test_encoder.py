import numpy as np
import pytest

from safeadmit_drake.laws.sensor_models import encoder_resolution
from safeadmit_drake.systems.encoder import Encoder


def _read(encoder, angle):
    context = encoder.CreateDefaultContext()
    encoder.GetInputPort("angle").FixValue(context, angle)
    return encoder.GetOutputPort("measured_angle").Eval(context)


@pytest.mark.parametrize("counts", [4096, 360, 16])
@pytest.mark.parametrize("angle", [0.0, 0.2500, -0.1234567, 3.0])
def test_reading_is_the_nearest_count(counts, angle):
    step = encoder_resolution(counts)
    measured = _read(Encoder(counts), [angle])[0]
    assert measured / step == pytest.approx(round(measured / step), abs=1e-9)
    assert abs(measured - angle) <= 0.5 * step + 1e-12


def test_coarse_encoder_hides_small_motion():
    encoder = Encoder(16)
    assert _read(encoder, [0.1])[0] == 0.0
    assert _read(encoder, [0.3])[0] == pytest.approx(2 * np.pi / 16)


def test_several_joints():
    np.testing.assert_allclose(_read(Encoder(4, size=2), [1.0, -2.0]), [np.pi / 2, -np.pi / 2])


def test_rejects_no_counts():
    with pytest.raises(ValueError):
        Encoder(0)
