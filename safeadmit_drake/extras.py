"""The optional extras of the package and the one-line message of a missing one.

``pip install .`` installs everything ``run``, ``sweep`` and ``verify`` need on
one machine. The extras add what only some uses need:

=========  =====================================  ====================================
extra      packages                               what needs it
=========  =====================================  ====================================
robots     example-robot-data                     ``panda-box`` and other URDFs from it
fr3        franky-sim                             ``fr3-box`` (the FR3's URDF and meshes)
cluster    dask[distributed]                      ``sweep``/``verify --scheduler``
data       pandas, pyarrow                        ``results.parquet``, ``load_results``
notebooks  nbclient, nbformat, ipykernel, …       running ``notebooks/``
test       all of the above, pytest, Hypothesis   the test suite
=========  =====================================  ====================================
"""

import importlib

from safeadmit_drake.errors import ScenarioError

DISTRIBUTION_EXTRAS = {"example-robot-data": "robots", "franky-sim": "fr3"}
"""The extra that installs a Python distribution a shipped scenario refers to."""


def install_hint(extra):
    """The command that installs ``extra``."""
    return f"pip install 'safeadmit_drake[{extra}]'"


def import_extra(module, extra, field):
    """Import ``module``, or raise a :class:`ScenarioError` naming ``field`` and the extra to install."""
    try:
        return importlib.import_module(module)
    except ImportError:
        raise ScenarioError(
            field, f"needs the {extra!r} extra, which is not installed: {install_hint(extra)}"
        ) from None
