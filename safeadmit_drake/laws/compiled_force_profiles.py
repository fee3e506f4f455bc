"""A campaign's pushes, compiled (numba): :func:`~safeadmit_drake.laws.force_profiles.bump_force`.

A force source evaluates its profile at every derivative evaluation; a campaign's
draws are pushes (``force.profile: bumps``), so theirs is compiled.
"""

import math

import numpy as np

from safeadmit_drake.laws.compiled_cache import compiled


@compiled
def compiled_bump_force(t, bumps):
    """``Σ_k a_k φ_k(t)`` of :func:`~safeadmit_drake.laws.force_profiles.bump_force`, ``bumps`` (K, 3 + m)."""
    m = bumps.shape[1] - 3
    force = np.zeros(m)
    for k in range(bumps.shape[0]):
        s = (abs(t - bumps[k, 0]) - 0.5 * bumps[k, 2]) / bumps[k, 1]
        if s <= 0.0:
            shape = 1.0
        elif s < 1.0:
            shape = 0.5 * (1.0 + math.cos(math.pi * s))
        else:
            continue
        for i in range(m):
            force[i] += shape * bumps[k, 3 + i]
    return force
