"""Human interaction force source (eq:external_force)."""

import numpy as np
from pydrake.systems.framework import LeafSystem

from safeadmit_drake.laws.compiled_force_profiles import compiled_bump_force, compiled_paper_force
from safeadmit_drake.laws.force_profiles import table_force


class InteractionForce(LeafSystem):
    """The force ``f_ext(t)`` the human applies at the end effector.

    Output ports: ``interaction_force`` (m), a function of time only.

    Parameters
    ----------
    amplitude : array_like, shape (m,)
        ``a`` of eq:external_force.
    profile : {"paper-smooth", "paper-literal"} or callable
        A named profile of :mod:`safeadmit_drake.laws.force_profiles`, or any
        ``f(t) -> array (m,)`` for a custom profile.
    """

    def __init__(self, amplitude, profile="paper-smooth"):
        super().__init__()
        amplitude = np.asarray(amplitude, dtype=float)
        if callable(profile):
            self._profile = profile
        elif profile in ("paper-smooth", "paper-literal"):
            literal = profile == "paper-literal"
            self._profile = lambda t: compiled_paper_force(t, amplitude, literal)
        else:
            raise ValueError(f"unknown force profile {profile!r}")
        self.DeclareVectorOutputPort(
            "interaction_force",
            amplitude.size,
            self._calc_force,
            prerequisites_of_calc={self.time_ticket()},
        )

    @classmethod
    def from_table(cls, times, values):
        """A piecewise-linear profile through samples ``values[k]`` at ``times[k]``."""
        values = np.asarray(values, dtype=float)
        return cls(np.zeros(values.shape[1]), lambda t: table_force(t, times, values))

    @classmethod
    def from_bumps(cls, bumps):
        """Pushes with raised-cosine flanks, one row ``[centre, half_width, hold, peaks…]`` each.

        The profile is :func:`~safeadmit_drake.laws.force_profiles.bump_force`, compiled
        (:func:`~safeadmit_drake.laws.compiled_force_profiles.compiled_bump_force`).
        """
        bumps = np.ascontiguousarray(bumps, dtype=float)
        return cls(np.zeros(bumps.shape[1] - 3), lambda t: compiled_bump_force(t, bumps))

    def _calc_force(self, context, output):
        output.SetFromVector(self._profile(context.get_time()))
