"""The human force's profiles, compiled (numba): the paper's and a campaign's pushes.

A force source evaluates its profile at every derivative evaluation, so
:func:`compiled_paper_force` (:func:`~safeadmit_drake.laws.force_profiles.paper_force`)
and :func:`compiled_bump_force` (:func:`~safeadmit_drake.laws.force_profiles.bump_force`)
are the same laws in one call each.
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


@compiled
def compiled_paper_force(t, amplitude, literal):
    """eq:external_force at ``t`` for the amplitudes ``a``: ``paper-literal`` if ``literal``, else smooth."""
    if t < 10.0 or t >= 21.0:
        shape = 0.0
    elif t < 11.0:
        shape = 1.0 - math.cos(0.3 * math.pi * t if literal else math.pi * (t - 10.0))
    elif t < 20.0:
        shape = 2.0
    else:
        shape = 1.0 + math.cos(0.3 * math.pi * t if literal else math.pi * (t - 20.0))
    return shape * amplitude
