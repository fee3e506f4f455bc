"""Incremental encoder: the joint angle quantized to whole counts."""

import numpy as np
from pydrake.systems.framework import LeafSystem

from safeadmit_drake.laws.sensor_models import quantize_angle


class Encoder(LeafSystem):
    """Quantized joint angle, read whenever a sampled consumer evaluates it.

    Input ports: ``angle`` θ (n). Output ports: ``measured_angle`` (n), θ
    rounded to the nearest of ``counts_per_revolution`` counts (error at
    most half a count). Memoryless: sampling happens in the discrete
    systems that read it.

    Parameters
    ----------
    counts_per_revolution : int
        Counts per turn after quadrature decoding (4096 for the SRV02's
        1024-line encoder).
    size : int
        Number of joints.
    """

    def __init__(self, counts_per_revolution, size=1):
        super().__init__()
        if counts_per_revolution < 1:
            raise ValueError("counts_per_revolution must be at least 1")
        self._counts = int(counts_per_revolution)
        self._angle = self.DeclareVectorInputPort("angle", size)
        self.DeclareVectorOutputPort(
            "measured_angle",
            size,
            self._calc_measured_angle,
            prerequisites_of_calc={self._angle.ticket()},
        )

    def _calc_measured_angle(self, context, output):
        output.SetFromVector(np.atleast_1d(quantize_angle(self._angle.Eval(context), self._counts)))
