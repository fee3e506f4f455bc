"""The task acceleration an end-effector force gives an arm: ``ξ̈ = Λ⁻¹ f``, ``Λ⁻¹ = J M⁻¹ Jᵀ``.

The computed torque (eq.controlinput) cancels the arm's known dynamics and the measured force;
a force it does not know, the disturbance ``d`` at the end effector, enters the tracking error's
dynamics as the acceleration ``J M⁻¹ Jᵀ d``: what the design's ``D``
(``proposed.disturbance_bound``, m/s², eq.errorset) must bound. A light end effector (a small
``Λ``) turns a small force into a large acceleration.
"""

import numpy as np
from pydrake.multibody.tree import JacobianWrtVariable


def max_force_acceleration(model, plant_state, force):
    """``max_k ‖J M⁻¹ Jᵀ f_k‖∞`` over the states ``x_k = [q; v]`` at which ``f_k ≠ 0``; 0 if none.

    Parameters
    ----------
    model : TaskSpaceModel
        The arm: its plant, private context, frame and task axes.
    plant_state : (N, n_q + n_v) ndarray
    force : (N, m) ndarray
        The end-effector force on the task axes (N).

    Returns
    -------
    float
        m/s² (the task's unit per second squared).
    """
    plant, context, frame, world = model.plant, model.context, model.frame, model.world
    n_q, origin, largest = plant.num_positions(), np.zeros(3), 0.0
    for x, f in zip(plant_state, np.asarray(force, dtype=float), strict=True):
        if not np.any(f):
            continue
        plant.SetPositions(context, x[:n_q])
        kV = JacobianWrtVariable.kV
        J = plant.CalcJacobianTranslationalVelocity(context, kV, frame, origin, world, world)[model.axes]
        acceleration = J @ np.linalg.solve(plant.CalcMassMatrix(context), J.T @ f)
        largest = max(largest, float(np.max(np.abs(acceleration))))
    return largest
