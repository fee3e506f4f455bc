"""Sphinx configuration of the safeadmit_drake site.

Build: ``python -m sphinx -W --keep-going -b html docs docs/_build/html``. The
``safeadmit_site`` extension (``_ext/``) runs the named scenarios and a
campaign first, so the figures and tables are the code's of this build.
"""

import os
import pathlib
import sys

DOCS = pathlib.Path(__file__).resolve().parent
sys.path.insert(0, str(DOCS / "_ext"))

from safeadmit_site import code_key  # noqa: E402

project = "safeadmit_drake"
author = "safeadmit_drake developers"
copyright = "the safeadmit_drake developers, BSD-3-Clause"
release = version = "0.1.0"

extensions = [
    "myst_nb",
    "sphinx.ext.autodoc",
    "sphinx.ext.autosummary",
    "sphinx.ext.mathjax",
    "numpydoc",
    "safeadmit_site",
]

exclude_patterns = ["_build", "_generated", "_ext", "notebooks/results", "**.ipynb_checkpoints"]
templates_path = ["_templates"]

# MyST: Markdown pages, and the notebooks executed at build time through jupyter-cache. The cache
# folder is keyed by the library's code, so a notebook re-runs when it or the code changed.
myst_enable_extensions = ["colon_fence", "dollarmath", "attrs_block", "substitution"]
myst_heading_anchors = 3
nb_execution_mode = "cache"
nb_execution_cache_path = str(DOCS / "_build" / ".jupyter_cache" / code_key()[:16])
nb_execution_timeout = 900
nb_execution_raise_on_error = True
nb_merge_streams = True
nb_render_markdown_format = "gfm"  # the notebooks' Markdown outputs are tables
# The notebooks write their run folders here, not beside themselves; the sweeps use both cores.
os.environ["SAFEADMIT_NB_OUT"] = str(DOCS / "_build" / "notebook-outputs")
os.environ.setdefault("SAFEADMIT_NB_WORKERS", "2")
os.environ.setdefault("MPLBACKEND", "module://matplotlib_inline.backend_inline")

# API reference: autosummary pages of the public modules, numpydoc docstrings.
autosummary_generate = True
autosummary_imported_members = False
autodoc_default_options = {"members": True, "show-inheritance": False}
autodoc_member_order = "bysource"
autodoc_typehints = "none"
numpydoc_show_class_members = False
numpydoc_xref_param_type = False
numpydoc_validation_checks = set()

html_theme = "pydata_sphinx_theme"
html_title = "safeadmit_drake"
html_static_path = ["_static"]
html_css_files = ["site.css"]
html_extra_path = ["_generated/extra"]
html_theme_options = {
    "navigation_with_keys": False,
    "show_toc_level": 2,
    "navbar_align": "left",
    "header_links_before_dropdown": 6,
    "secondary_sidebar_items": ["page-toc"],
    "footer_start": ["copyright"],
    "footer_end": ["sphinx-version"],
}
html_show_sourcelink = False
