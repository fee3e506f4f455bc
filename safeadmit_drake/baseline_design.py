"""From a scenario to the parameters of the baseline controllers, validated.

Every check names the scenario field at fault (:class:`ScenarioError`).
Each design carries ``envelope``, the distance its tracked reference is
guaranteed to keep from the box (what the metrics compare the reference
against): 0 where the reference is the unclipped admittance.
"""

import dataclasses

import numpy as np

from safeadmit_drake.design import validate_common
from safeadmit_drake.errors import ScenarioError
from safeadmit_drake.laws.box_bound import BoxBound
from safeadmit_drake.systems.ppc_controller import PPC_REFERENCES


@dataclasses.dataclass
class BaselineDesign:
    """The validated box and the reference's guaranteed distance from it."""

    bound: BoxBound
    envelope: float


def design_invariance(scenario):
    """Validate the ``invariance`` section; returns a :class:`BaselineDesign`."""
    bound = validate_common(scenario)
    cfg = scenario.invariance
    _require_inner_box(scenario, bound, cfg.margin, "invariance.margin")
    return BaselineDesign(bound, 0.0)


def design_ablf(scenario):
    """Validate the ``ablf`` section; returns a :class:`BaselineDesign`."""
    bound = validate_common(scenario)
    cfg = scenario.ablf
    _require_inner_box(scenario, bound, cfg.margin, "ablf.margin")
    _require_inner_box(scenario, bound, cfg.margin + cfg.band, "ablf.band")
    return BaselineDesign(bound, float(cfg.margin))


def design_ppc(scenario):
    """Validate the ``ppc`` section; returns a :class:`BaselineDesign`."""
    bound = validate_common(scenario)
    cfg = scenario.ppc
    _require(
        cfg.rho_initial >= cfg.rho_final,
        "ppc.rho_initial",
        f"must be at least ppc.rho_final ({cfg.rho_final}), got {cfg.rho_initial}",
    )
    _require(
        cfg.reference in PPC_REFERENCES,
        "ppc.reference",
        f"expected one of {list(PPC_REFERENCES)}, got {cfg.reference!r}",
    )
    if cfg.reference == "raw":
        return BaselineDesign(bound, 0.0)
    _require_inner_box(scenario, bound, cfg.margin, "ppc.margin")
    _require_inner_box(scenario, bound, cfg.rho_initial + cfg.margin + cfg.band, "ppc.band")
    return BaselineDesign(bound, float(cfg.rho_final + cfg.margin))


def _require(condition, field, message):
    if not condition:
        raise ScenarioError(field, message)


def _require_inner_box(scenario, bound, inset, field):
    """``ξ_d`` strictly inside the box shrunk by ``inset`` (``≥ 0`` by the field domains)."""
    room = bound.minimum() - inset - np.abs(np.asarray(scenario.desired_position, dtype=float))
    if np.any(room <= 0):
        i = int(np.argmin(room))
        raise ScenarioError(
            field,
            f"leaves no room on axis {i}: ξ_d = {scenario.desired_position[i]} is not inside "
            f"k_c - {inset:.4g} = {bound.minimum()[i] - inset:.4g}",
        )
