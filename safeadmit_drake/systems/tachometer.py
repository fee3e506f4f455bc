"""Tachometer: joint velocity plus bounded noise, one sample per controller period."""

import math

from pydrake.systems.framework import LeafSystem

from safeadmit_drake.laws.sensor_models import UniformNoise


class Tachometer(LeafSystem):
    """Measured velocity ``ω + n_k``, ``n_k ~ U(-b, b)`` fresh every ``1/sample_rate`` s.

    Input ports: ``angular_velocity`` ω (n). Output ports:
    ``measured_velocity`` (n). The noise sample index is ``k = ⌊t ·
    sample_rate⌋`` (to within 1e-6 of a sample), so a discrete consumer at
    that rate reads a new sample at each of its instants; the noise is a
    seeded function of ``k`` only, hence reproducible.

    Parameters
    ----------
    noise_bound : float
        ``b``, the bound on the noise (0.05 rad/s in the experiment).
    sample_rate : float
        Samples per second (the controller rate).
    seed : int
    size : int
        Number of joints.
    """

    def __init__(self, noise_bound, sample_rate, seed=0, size=1):
        super().__init__()
        if noise_bound < 0 or sample_rate <= 0:
            raise ValueError("noise_bound must be nonnegative and sample_rate positive")
        self._noise = UniformNoise(noise_bound, seed, size)
        self._rate = float(sample_rate)
        self._velocity = self.DeclareVectorInputPort("angular_velocity", size)
        self.DeclareVectorOutputPort(
            "measured_velocity",
            size,
            self._calc_measured_velocity,
            prerequisites_of_calc={self.time_ticket(), self._velocity.ticket()},
        )

    def sample_index(self, t):
        """Index ``k`` of the noise sample in force at time ``t``."""
        return math.floor(t * self._rate + 1e-6)

    def _calc_measured_velocity(self, context, output):
        noise = self._noise.sample(self.sample_index(context.get_time()))
        output.SetFromVector(self._velocity.Eval(context) + noise)
