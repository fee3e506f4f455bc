"""Computed voltage of the single link (eq.controlinput through eq.hardwareeq)."""


def computed_voltage(acceleration, velocity, torque_estimate, inertia, damping, torque_constant):
    """``V = (J_eq u + B_eq ω - τ̂_ext) / A_m``.

    Inverting eq.hardwareeq, ``J_eq ω̇ + B_eq ω = A_m V + τ_ext``, for
    ``ω̇ = u``: the single-link form of the computed torque of
    eq.controlinput, cancelling the estimated external torque ``τ̂_ext``.
    When ``τ̂_ext = τ_ext`` the link accelerates at exactly ``u``; the
    estimation error adds ``(τ_ext - τ̂_ext)/J_eq``.
    """
    return (inertia * acceleration + damping * velocity - torque_estimate) / torque_constant
