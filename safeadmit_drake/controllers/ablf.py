"""ABLF backstepping (Tee, Yan and Li 2010, reconstructed) on a soft-clipped admittance reference.

:func:`design` validates the ``ablf`` section; :func:`add_continuous` adds an
:class:`AblfController`; :func:`add_sampled` runs :func:`ablf_command` at the testbed's rate.
"""

import dataclasses

from safeadmit_drake.controllers.baseline_parts import (
    BaselineDesign,
    add_sampled_baseline,
    admittance_arguments,
    connect_continuous,
)
from safeadmit_drake.laws.ablf import ablf_command
from safeadmit_drake.scenario_domains import FRACTION, GAIN, bounded, nonnegative, positive
from safeadmit_drake.systems.ablf_controller import AblfController
from safeadmit_drake.validation import require_inner_box, validate_common


@dataclasses.dataclass
class Config:
    """The ``ablf`` section: the ABLF baseline (Tee, Yan and Li 2010, reconstructed).

    Gains ``kappa1, kappa2, beta``; the admittance reference is soft-clipped
    into ``k_c - margin`` with band ``band``; ``clip`` is the fraction of the
    barrier distance beyond which ``z₁`` is clipped.
    """

    kappa1: float = bounded(5.0, GAIN)
    kappa2: float = bounded(20.0, GAIN)
    beta: float = bounded(1e-3, GAIN)
    margin: float = bounded(0.01, nonnegative(1e3))
    band: float = bounded(0.05, positive(1e3))
    clip: float = bounded(0.999, FRACTION)


def design(scenario):
    """Validate the ``ablf`` section; returns a :class:`BaselineDesign`."""
    bound = validate_common(scenario)
    cfg = scenario.ablf
    require_inner_box(scenario, bound, cfg.margin, "ablf.margin")
    require_inner_box(scenario, bound, cfg.margin + cfg.band, "ablf.band")
    return BaselineDesign(bound, float(cfg.margin))


def add_continuous(builder, scenario, env):
    """Asymmetric-BLF backstepping on a clipped reference (:class:`AblfController`)."""
    parameters = design(scenario)
    cfg = scenario.ablf
    controller = AblfController(
        env.arm.task_model(env.initial_positions),
        *admittance_arguments(scenario),
        parameters.bound,
        kappa1=cfg.kappa1,
        kappa2=cfg.kappa2,
        beta=cfg.beta,
        margin=cfg.margin,
        band=cfg.band,
        clip=cfg.clip,
    )
    logs = ("barrier_argument", "clip_count")
    return connect_continuous(builder, env, "ablf_controller", controller, parameters, logs)


def add_sampled(builder, scenario, env):
    """ABLF backstepping on the soft-clipped admittance reference, on the link."""
    parameters = design(scenario)
    cfg = scenario.ablf

    def clip_bound(t):
        k, k_dot, k_ddot = parameters.bound.evaluate(t)
        return k - cfg.margin, k_dot, k_ddot

    def law(t, xi, xi_dot, reference, force):
        k, k_dot, k_ddot = parameters.bound.evaluate(t)
        return ablf_command(
            xi, xi_dot, *reference, k, k_dot, k_ddot, cfg.kappa1, cfg.kappa2, cfg.beta, cfg.clip
        ).u

    return add_sampled_baseline(builder, scenario, env, "ablf", parameters, law, clip_bound, cfg.band)
