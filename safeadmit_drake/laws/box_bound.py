"""Time-varying box bound ``|ξ_i| < k_ci(t)`` of eq.xbound.

Each axis has ``k_c(t) = offset + amplitude sin(frequency t + phase)``; the
paper's ``k_c1(t) = 0.25 + 0.01 sin(-0.75 t)`` is offset 0.25, amplitude
0.01, frequency -0.75.
"""

import dataclasses
import functools
import math

import numpy as np


@dataclasses.dataclass(frozen=True)
class BoxBound:
    """Per-axis sinusoidal half-widths of the safe box, with derivatives."""

    offset: np.ndarray
    amplitude: np.ndarray
    frequency: np.ndarray
    phase: np.ndarray

    @classmethod
    def from_lists(cls, offset, amplitude, frequency, phase):
        arrays = [np.asarray(v, dtype=float).copy() for v in (offset, amplitude, frequency, phase)]
        return cls(*arrays)

    @property
    def size(self):
        return self.offset.size

    def evaluate(self, t):
        """``(k_c, k̇_c, k̈_c)`` at time ``t`` (scalar or array of times)."""
        t = np.asarray(t, dtype=float)[..., None]
        s = np.sin(self.frequency * t + self.phase)
        c = np.cos(self.frequency * t + self.phase)
        k = self.offset + self.amplitude * s
        k_dot = self.amplitude * self.frequency * c
        k_ddot = -self.amplitude * self.frequency**2 * s
        return k, k_dot, k_ddot

    def evaluate_axis(self, t, i):
        """``(k_c, k̇_c, k̈_c)`` of axis ``i`` as Python floats (the fast scalar path)."""
        return _axis_values(t, *self._axis_parameters[i])

    def evaluate_axes(self, t):
        """``(k_c, k̇_c, k̈_c)`` at ``t``, each a tuple of Python floats with one entry per axis."""
        return tuple(zip(*(_axis_values(t, *axis) for axis in self._axis_parameters), strict=True))

    @functools.cached_property
    def _axis_parameters(self):
        return list(
            zip(*(v.tolist() for v in (self.offset, self.amplitude, self.frequency, self.phase)), strict=True)
        )

    def minimum(self):
        """Smallest half-width over all time, per axis."""
        return self.offset - np.abs(self.amplitude)


def _axis_values(t, offset, a, w, phase):
    """``(k_c, k̇_c, k̈_c)`` of one axis at ``t``, on Python floats."""
    angle = w * t + phase
    s, c = math.sin(angle), math.cos(angle)
    return offset + a * s, a * w * c, -a * w * w * s


def box_constraint_values(xi, k):
    """Constraint outputs ``h ≤ 0`` of eq.constraints for the box: upper
    ``ξ - k_c`` and lower ``-ξ - k_c``, returned as an array ``(..., 2, m)``."""
    xi = np.asarray(xi, dtype=float)
    return np.stack([xi - k, -xi - k], axis=-2)
