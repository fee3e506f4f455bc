"""Unmeasured end-effector disturbance of the simulation study.

``d(t) = A_s sin(ω t) + A_r r_o`` on ``start < t < end`` and 0 elsewhere
(paper: 0.1 sin(50 t) + 0.05 r_o on 15 < t < 25), with ``r_o`` uniform on
[0, 1] drawn at a fixed sample rate from a seeded generator, independently
per axis. The samples of ``d`` are held to first order (linear between
samples, the default) or zero order. The signal is a Drake
``TrajectorySource`` so that it costs no Python call per evaluation and,
unlike a zero-order-hold event, does not stop the integrator at each sample.
"""

import numpy as np
from pydrake.systems.framework import Diagram, DiagramBuilder
from pydrake.systems.primitives import TrajectorySource
from pydrake.trajectories import PiecewisePolynomial


def disturbance_samples(
    gain, sine_amplitude, sine_frequency, random_amplitude, start, end, sample_rate, seed
):
    """Sample times and values ``(N,), (m, N)`` of the disturbance.

    The samples are zero at ``start`` and ``end`` and at one second beyond
    each, so that the interpolated signal is zero outside ``(start, end)``.
    """
    rng = np.random.default_rng(seed)
    gain = np.asarray(gain, dtype=float)
    period = 1.0 / sample_rate
    inner = np.arange(start + period, end, period)
    r_o = rng.uniform(0.0, 1.0, size=(gain.size, inner.size))
    d = gain[:, None] * (sine_amplitude * np.sin(sine_frequency * inner) + random_amplitude * r_o)
    times = np.concatenate([[start - 1.0, start], inner, [end, end + 1.0]])
    zeros = np.zeros((gain.size, 2))
    return times, np.hstack([zeros, d, zeros])


class Disturbance(Diagram):
    """Seeded disturbance force ``d(t)``; output port ``disturbance`` (m).

    Parameters
    ----------
    gain : array_like, shape (m,)
        Per-axis scale (1 for every axis in the paper's study).
    hold : {"first_order", "zero_order"}
        Interpolation between samples.
    """

    def __init__(
        self,
        gain,
        sine_amplitude=0.1,
        sine_frequency=50.0,
        random_amplitude=0.05,
        start=15.0,
        end=25.0,
        sample_rate=1000.0,
        seed=0,
        hold="first_order",
    ):
        super().__init__()
        times, values = disturbance_samples(
            gain, sine_amplitude, sine_frequency, random_amplitude, start, end, sample_rate, seed
        )
        if hold == "first_order":
            trajectory = PiecewisePolynomial.FirstOrderHold(times, values)
        elif hold == "zero_order":
            trajectory = PiecewisePolynomial.ZeroOrderHold(times, values)
        else:
            raise ValueError(f"unknown hold {hold!r}")
        builder = DiagramBuilder()
        source = builder.AddNamedSystem("samples", TrajectorySource(trajectory))
        builder.ExportOutput(source.get_output_port(), "disturbance")
        builder.BuildInto(self)
