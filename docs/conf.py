"""Sphinx configuration of the rplik documentation.

Build (warnings are errors, as in CI)::

    python -m sphinx -W --keep-going -b html docs docs/_build/html

The tutorials (``tutorials/*.ipynb``, reached through the ``docs/tutorials`` symlink) are
committed without outputs and executed by ``tests/test_tutorials.py``, not here: myst-nb's
``nb_execution_mode`` is ``"off"`` so that the site builds in seconds. Set
``RPLIK_DOCS_EXECUTE=1`` to execute them during the build (``"cache"`` mode, about a minute each
at most) and get their figures on the pages.
"""

from __future__ import annotations

import os
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))  # rplik is imported from the checkout (no install needed)

import rplik  # noqa: E402

project = "rplik"
author = "rplik developers"
copyright = "rplik developers"
release = rplik.__version__
version = rplik.__version__

extensions = [
    "sphinx.ext.autodoc",
    "sphinx.ext.mathjax",
    "numpydoc",
    "myst_nb",
]

source_suffix = {".rst": "restructuredtext", ".md": "myst-nb", ".ipynb": "myst-nb"}
root_doc = "index"
exclude_patterns = ["_build", "scripts", "tutorials/README.md", "**/.ipynb_checkpoints"]

# -- myst / myst-nb ----------------------------------------------------------------------------
myst_enable_extensions = ["dollarmath", "colon_fence"]
myst_heading_anchors = 3
# "off": notebooks are executed by the test suite (nbclient), never by the site build.
nb_execution_mode = "cache" if os.environ.get("RPLIK_DOCS_EXECUTE") == "1" else "off"
if nb_execution_mode != "off":  # the kernels import this checkout's rplik, installed or not
    os.environ["PYTHONPATH"] = os.pathsep.join(
        p for p in (str(ROOT), os.environ.get("PYTHONPATH", "")) if p
    )
nb_execution_timeout = 120
nb_execution_raise_on_error = True

# -- autodoc / numpydoc ------------------------------------------------------------------------
autodoc_default_options = {"members": True, "member-order": "bysource"}
autodoc_typehints = "none"  # the numpydoc sections state types and units
autodoc_inherit_docstrings = False
numpydoc_show_class_members = False
numpydoc_class_members_toctree = False
numpydoc_xref_param_type = False
numpydoc_validation_checks: set[str] = set()

# -- HTML --------------------------------------------------------------------------------------
html_theme = "sphinx_rtd_theme"
html_title = f"rplik {release}"
html_static_path: list[str] = []
