"""The controllers: one module each, registered by name in :data:`CONTROLLER_NAMES`.

A controller module owns its whole path from the scenario to the diagram:
``design(scenario)`` validates its section and returns its design;
``add_continuous(builder, scenario, env)`` adds it for a continuous arm
(:class:`~safeadmit_drake.environment.Environment`); ``add_sampled(builder,
scenario, env)``, where it exists, adds its sampled version for the
single-link testbed (:class:`~safeadmit_drake.environment.SampledEnvironment`);
``add_sampled_arm(builder, scenario, env)``, where it exists, its sampled
version for a URDF arm with ``control.sampled``
(:class:`~safeadmit_drake.environment.SampledArmEnvironment`).
Each returns the :class:`~safeadmit_drake.environment.ControllerParts` to log.
"""

import importlib

from safeadmit_drake.errors import ScenarioError

CONTROLLER_NAMES = (
    "proposed",
    "invariance",
    "ablf",
    "ppc",
    "cbf",
)
"""The registry: each name is the module ``safeadmit_drake.controllers.NAME``."""


def controller_module(name):
    """The module of the controller ``name``.

    Raises
    ------
    ScenarioError
        Naming ``controllers`` when no controller has that name.
    """
    if name not in CONTROLLER_NAMES:
        raise ScenarioError("controllers", f"unknown controller {name!r}; known: {sorted(CONTROLLER_NAMES)}")
    return importlib.import_module(f"{__name__}.{name}")
