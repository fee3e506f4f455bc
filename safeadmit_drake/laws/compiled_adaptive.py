"""The continuous adaptive gain's laws, compiled (numba): eq.Kuplaw's rates and the applied gain.

:func:`gain_rates` is :func:`~safeadmit_drake.laws.adaptive.switched_gain_rates` and
:func:`applied_gain` :func:`~safeadmit_drake.laws.adaptive.active_gain`, each in one
call on the flat, row-major ``[K_1, K_2]`` that
:class:`~safeadmit_drake.systems.adaptive_gain.AdaptiveGain` keeps as its state.
"""

import numpy as np

from safeadmit_drake.laws.compiled_cache import compiled


@compiled
def gain_rates(adaptation, E, reference, modes):
    """``K̇ = -Γ B_aᵀ 𝒫 e_a Eᵀ`` (eq.Kuplaw) on each axis's active row, zero on the others.

    Parameters
    ----------
    adaptation : (m, 2m) ndarray
        ``Γ B_aᵀ 𝒫`` (:func:`~safeadmit_drake.laws.adaptive.adaptation_matrix`).
    E, reference : (2m,) ndarray
        The arm's error state and the reference ``E_r``; ``e_a = E - E_r``.
    modes : (m,) ndarray
        ``p_i ∈ {1.0, 2.0}``.

    Returns
    -------
    (2·m·2m,) ndarray
        The rates of ``[K_1, K_2]``, row-major.
    """
    m, w = adaptation.shape
    rates = np.zeros(2 * m * w)
    for i in range(m):
        rate = 0.0
        for j in range(w):
            rate += adaptation[i, j] * -(E[j] - reference[j])
        row = (int(modes[i]) - 1) * m * w + i * w
        for j in range(w):
            rates[row + j] = rate * E[j]
    return rates


@compiled
def applied_gain(estimates, modes):
    """The applied gain ``K``, row ``i`` of ``K_{p_i}``, row-major (m·2m) from the flat ``[K_1, K_2]``."""
    m = modes.size
    w = 2 * m
    gain = np.empty(m * w)
    for i in range(m):
        row = (int(modes[i]) - 1) * m * w + i * w
        for j in range(w):
            gain[i * w + j] = estimates[row + j]
    return gain
