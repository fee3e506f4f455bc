"""Sensor models of the single-link testbed: encoder quantization, tachometer noise."""

import numpy as np


def encoder_resolution(counts_per_revolution):
    """Angle of one encoder count, ``2π / N`` (rad)."""
    return 2.0 * np.pi / counts_per_revolution


def quantize_angle(angle, counts_per_revolution):
    """The encoder reading of ``angle``: the nearest whole count, as an angle.

    Count edges sit half a count either side of the zero angle, so the
    error is at most half a count, ``π / N``.
    """
    step = encoder_resolution(counts_per_revolution)
    return step * np.round(np.asarray(angle, dtype=float) / step)


class UniformNoise:
    """Independent samples ``n_k ~ U(-bound, bound)``, a pure function of ``(seed, k)``.

    Samples are drawn in blocks, block ``b`` from a generator seeded with
    ``(seed, b)``, so any sample can be read in any order and always has
    the same value.

    Parameters
    ----------
    bound : float
        Half-width of the distribution.
    seed : int
    size : int
        Channels per sample.
    """

    _BLOCK = 1024

    def __init__(self, bound, seed, size=1):
        self.bound = float(bound)
        self.seed = int(seed)
        self.size = int(size)
        self._blocks = {}

    def sample(self, k):
        """Sample ``k`` (``k ≥ 0``) as an array of ``size``."""
        block, offset = divmod(int(k), self._BLOCK)
        values = self._blocks.get(block)
        if values is None:
            rng = np.random.default_rng([self.seed, block])
            values = rng.uniform(-self.bound, self.bound, size=(self._BLOCK, self.size))
            self._blocks[block] = values
        return values[offset]
