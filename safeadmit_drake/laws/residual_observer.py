"""Generalized-momentum residual observer of the single link (eq.hardwareeq).

With momentum ``p = J ω`` and eq.hardwareeq, ``ṗ = A_m V - B ω + τ_ext``. The
residual (De Luca style; Magrini, Flacco, De Luca 2014)

    r(t) = K_O [J (ω(t) - ω(0)) - ∫₀ᵗ (A_m V - B ω + r) ds]

obeys ``ṙ = K_O (τ_ext - r)``: a first-order lag of the external torque
with time constant ``1/K_O``, needing no acceleration. The tip force
estimate is ``f̂ = r / l``.

Sampled every ``T`` with ``V`` held over the interval (zero-order hold), the
voltage term integrates exactly, the damping term by the trapezoid rule and
the residual term by the left-point rule. With ``z = r / K_O``,

    z_k = (1 - K_O T) z_{k-1} + J (ω_k - ω_{k-1}) - T (A_m V_{k-1} - B (ω_{k-1} + ω_k)/2),

so ``r_k = (1 - K_O T) r_{k-1} + K_O T τ̄_k`` up to O(T³), with ``τ̄_k`` the
mean of ``τ_ext`` over the interval: stable and free of ringing for
``0 < K_O T < 1``.
"""

import numpy as np

from safeadmit_drake.laws.compiled_cache import compiled


def residual_update(z, omega_last, omega, motor_torque, elapsed, inertia, damping, observer_gain):
    """Unscaled residual ``z = r/K_O`` after ``elapsed`` seconds of one sample interval.

    Parameters
    ----------
    z, omega_last : array_like
        ``z_{k-1}`` and the measured ``ω_{k-1}`` at the start of the interval.
    omega : array_like
        Measured ``ω`` now.
    motor_torque : array_like
        ``A_m V`` applied over the interval (held).
    elapsed : float
        Time since the start of the interval; ``T`` gives ``z_k``, 0 gives ``z_{k-1}``.
    inertia, damping, observer_gain : array_like
        ``J_eq``, ``B_eq`` and ``K_O``.
    """
    z = np.asarray(z, dtype=float)
    omega_last = np.asarray(omega_last, dtype=float)
    omega = np.asarray(omega, dtype=float)
    integrand = motor_torque - 0.5 * damping * (omega_last + omega)
    return (1.0 - observer_gain * elapsed) * z + inertia * (omega - omega_last) - elapsed * integrand


@compiled
def packed_residual_update(memory, omega, motor_torque, t, inertia, damping, observer_gain):
    """:func:`residual_update` on the packed memory of the last sample, compiled (numba).

    Parameters
    ----------
    memory : (2n + 1,) ndarray
        ``[z_{k-1}, ω_{k-1}, t_{k-1}]``.
    omega, motor_torque : (n,) ndarray
        Measured ``ω`` now and ``A_m V`` held over the interval.
    t : float
        Now; the elapsed time is ``t - t_{k-1}``.
    inertia, damping, observer_gain : (n,) ndarray
        ``J_eq``, ``B_eq`` and ``K_O``.

    Returns
    -------
    (n,) ndarray
        ``z`` now.
    """
    n = omega.size
    elapsed = t - memory[2 * n]
    z = np.empty(n)
    for i in range(n):
        integrand = motor_torque[i] - 0.5 * damping[i] * (memory[n + i] + omega[i])
        z[i] = (1.0 - observer_gain[i] * elapsed) * memory[i] + inertia[i] * (omega[i] - memory[n + i]) - (
            elapsed * integrand
        )
    return z


def ramp_lag(observer_gain, period):
    """Steady-state delay of the sampled residual behind a torque ramp, ``1/K_O - T/2``.

    The first-order lag ``1/K_O`` of the continuous observer, less half a
    sample because ``r_k`` tracks the interval mean ``τ̄_k = τ(t_k - T/2)``.
    """
    return 1.0 / observer_gain - 0.5 * period
