"""Invariance control (Kimmel and Hirche 2017, reconstructed): the switch acts on the plant input.

:func:`design` validates the ``invariance`` section; :func:`add_continuous` adds an
:class:`InvarianceController`; :func:`add_sampled` runs :func:`invariance_command` at the
testbed's rate.
"""

import numpy as np

from safeadmit_drake.controllers.baseline_parts import (
    BaselineDesign,
    add_sampled_baseline,
    admittance_arguments,
    connect_continuous,
)
from safeadmit_drake.laws.admittance import admittance_command
from safeadmit_drake.laws.invariance_control import invariance_command
from safeadmit_drake.systems.invariance_controller import InvarianceController
from safeadmit_drake.validation import require_inner_box, validate_common


def design(scenario):
    """Validate the ``invariance`` section; returns a :class:`BaselineDesign`."""
    bound = validate_common(scenario)
    cfg = scenario.invariance
    require_inner_box(scenario, bound, cfg.margin, "invariance.margin")
    return BaselineDesign(bound, 0.0)


def add_continuous(builder, scenario, env):
    """Invariance control of the plant input (:class:`InvarianceController`)."""
    parameters = design(scenario)
    cfg = scenario.invariance
    controller = InvarianceController(
        env.arm.task_model(env.initial_positions),
        *admittance_arguments(scenario),
        parameters.bound,
        gamma=cfg.gamma,
        pull_back=cfg.pull_back,
        margin=cfg.margin,
        sample_period=cfg.sample_period,
        blend_band=cfg.blend_band if cfg.blended else None,
    )
    logs = ("invariance_value",)
    return connect_continuous(builder, env, "invariance_controller", controller, parameters, logs)


def add_sampled(builder, scenario, env):
    """Invariance control of ``u`` on the link, sampled at ``hardware.control_rate``.

    ``invariance.sample_period`` does not apply: the law runs at the
    controller rate, as on the testbed.
    """
    parameters = design(scenario)
    cfg = scenario.invariance
    adm = scenario.admittance
    xi_d = np.asarray(scenario.desired_position, dtype=float)
    blend_band = cfg.blend_band if cfg.blended else None

    def law(t, xi, xi_dot, reference, force):
        u_nom = admittance_command(xi - xi_d, xi_dot, force, adm.mass, adm.damping, adm.stiffness)
        k, k_dot, k_ddot = parameters.bound.evaluate(t)
        return invariance_command(
            u_nom, xi, xi_dot, k - cfg.margin, k_dot, k_ddot, cfg.gamma, cfg.pull_back, blend_band
        ).u

    return add_sampled_baseline(builder, scenario, env, "invariance", parameters, law)
