"""Sphinx configuration of the rplik documentation.

Build (warnings are errors, as in CI)::

    python -m sphinx -W --keep-going -b html docs docs/_build/html

The tutorials (``tutorials/*.ipynb``, reached through the ``docs/tutorials`` symlink) are
committed without outputs and executed once, by ``tests/test_tutorials.py``, which writes each
executed copy to ``docs/_build/executed/`` (``EXECUTED_DIR``). A tutorial page is rendered from
its executed copy when that copy is newer than the notebook and has the same cells (the hook
``use_executed_copy`` below); otherwise from the notebook itself, without outputs: myst-nb's
``nb_execution_mode`` is ``"off"``, so the site never executes a notebook a second time. Set
``RPLIK_DOCS_EXECUTE=1`` to execute the tutorials that have no up-to-date executed copy during
the build (``"cache"`` mode, at most 120 s a notebook).

Build times, measured on 2 shared cores (a CI run beside it) from an empty ``docs/_build/html``
with ``time python -m sphinx -W --keep-going -q -b html docs docs/_build/html``: 42 s and 31 s
(two runs) without executed copies, 40 s and 29 s with the 11 executed copies (rendering the
outputs costs nothing measurable), 132 s with ``RPLIK_DOCS_EXECUTE=1`` and no executed
copies; the tests that execute the 11 notebooks and keep the copies (``python -m pytest
tests/test_tutorials.py``) took 207 s. docs/howto/build-the-docs.md has the same table.

The topic guides' figures (``{figure}`` directives on ``_generated/NAME.png``) are drawn by
``docs/scripts/guide_figures.py``, which runs the commands the guides show, into the
git-ignored ``docs/_generated/``; the hook ``make_guide_figures`` below runs it when a figure
is missing or older than rplik's sources (about 25 s; ``RPLIK_DOCS_FIGURES=0`` skips it, and a
figure still missing is then a warning, so ``-W`` stops the build).

MathJax is served from the site (``_static/mathjax/``), never from a CDN: its files come from
the ``sphinx-mathjax-offline`` package on PyPI (MathJax 3.2.2, in the ``docs`` extra), and the
build stops with an error when that package is missing.
"""

from __future__ import annotations

import importlib.util
import os
import re
import subprocess
import sys
from pathlib import Path
from typing import Any

import nbformat
from sphinx.util import logging

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))  # rplik is imported from the checkout (no install needed)

import rplik  # noqa: E402

logger = logging.getLogger(__name__)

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
exclude_patterns = [
    "_build",
    "_generated",
    "scripts",
    "tutorials/README.md",
    "**/.ipynb_checkpoints",
]

# -- myst / myst-nb ----------------------------------------------------------------------------
myst_enable_extensions = ["dollarmath", "colon_fence"]
myst_heading_anchors = 3
# "off": notebooks are executed by the test suite (nbclient), which writes the executed copies
# that use_executed_copy renders; "cache" (RPLIK_DOCS_EXECUTE=1) executes those without one.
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

#: Where tests/test_tutorials.py writes each executed notebook (its EXECUTED); git-ignored.
EXECUTED_DIR = ROOT / "docs" / "_build" / "executed"


def _cells(nb: nbformat.NotebookNode) -> list[tuple[str, str]]:
    return [(cell.cell_type, cell.source) for cell in nb.cells]


def use_executed_copy(app: Any, docname: str, source: list[str]) -> None:
    """Render ``tutorials/NAME`` from ``EXECUTED_DIR/NAME.ipynb`` when that copy is up to date.

    Up to date: written after the notebook was last changed, with the same cells (types and
    sources). The copy is rendered as it is (``execution_mode`` ``"off"`` in its metadata, so
    ``RPLIK_DOCS_EXECUTE=1`` does not run it again) and becomes a dependency of the page, so an
    incremental build re-reads the page when the tests write a new copy.
    """
    if not docname.startswith("tutorials/"):
        return
    notebook = Path(app.env.doc2path(docname))
    executed = EXECUTED_DIR / notebook.name
    if notebook.suffix != ".ipynb" or not executed.is_file():
        return
    app.env.note_dependency(str(executed))
    if executed.stat().st_mtime < notebook.stat().st_mtime:
        logger.info("%s: the executed copy is older than the notebook, not used", docname)
        return
    copy = nbformat.read(executed, as_version=4)
    if _cells(copy) != _cells(nbformat.reads(source[0], as_version=4)):
        logger.info("%s: the executed copy has other cells than the notebook, not used", docname)
        return
    copy.metadata["mystnb"] = {"execution_mode": "off"}
    source[0] = nbformat.writes(copy)


# -- the guides' figures ------------------------------------------------------------------------
#: docs/scripts/guide_figures.py writes the figures the topic guides show here (git-ignored).
FIGURES_SCRIPT = ROOT / "docs" / "scripts" / "guide_figures.py"
GENERATED_DIR = ROOT / "docs" / "_generated"


def _figures_module() -> Any:
    spec = importlib.util.spec_from_file_location("guide_figures", FIGURES_SCRIPT)
    assert spec is not None and spec.loader is not None  # the script is part of the checkout
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module  # its dataclass looks its module up there
    spec.loader.exec_module(module)
    return module


#: Figures whose data could not be fetched (the script's unavailable.txt): their {figure}
#: blocks are taken out of the page (drop_unavailable_figures), so it builds without them.
UNAVAILABLE_FIGURES: set[str] = set()


def drop_unavailable_figures(app: Any, docname: str, source: list[str]) -> None:
    """Take out of a page the ``{figure}`` block of each figure in UNAVAILABLE_FIGURES."""
    for name in UNAVAILABLE_FIGURES:
        block = re.compile(r"```\{figure\} _generated/" + re.escape(name) + r"\n.*?\n```\n", re.S)
        source[0] = block.sub("", source[0])


def make_guide_figures(app: Any) -> None:
    """Run docs/scripts/guide_figures.py when a figure is missing or older than the sources.

    Older: than the newest file under ``rplik/`` or the script itself (its ``stale``).
    ``RPLIK_DOCS_FIGURES=0`` skips it. A figure that is still missing afterwards (the script
    failed, e.g. offline without the calibration data, or was skipped) is a warning that names
    it, so a ``-W`` build fails there instead of publishing a page with a broken image.
    """
    figures = _figures_module()
    todo = figures.stale(GENERATED_DIR)
    if not todo:
        return
    if os.environ.get("RPLIK_DOCS_FIGURES") == "0":
        logger.info("RPLIK_DOCS_FIGURES=0: guide figures not redrawn (%s)", ", ".join(todo))
    else:
        logger.info("drawing the guides' figures (%s stale or missing)", ", ".join(todo))
        env = dict(os.environ)
        env["PYTHONPATH"] = os.pathsep.join(p for p in (str(ROOT), env.get("PYTHONPATH")) if p)
        done = subprocess.run(
            [sys.executable, str(FIGURES_SCRIPT), "--out", str(GENERATED_DIR)],
            env=env,
            capture_output=True,
            text=True,
        )
        for line in done.stdout.splitlines():  # one line a job, then the total
            logger.info(line)
        if done.returncode != 0:
            logger.warning(
                "docs/scripts/guide_figures.py failed (exit %d):\n%s",
                done.returncode,
                done.stderr.strip()[-2000:],
            )
    listed = GENERATED_DIR / figures.UNAVAILABLE_LIST
    if listed.is_file():
        UNAVAILABLE_FIGURES.update(n for n in listed.read_text().split() if n in figures.FIGURES)
    for name in sorted(UNAVAILABLE_FIGURES):
        logger.info("guide figure %s not shown: its data could not be fetched", name)
    missing = [
        name
        for name in figures.FIGURES
        if not (GENERATED_DIR / name).is_file() and name not in UNAVAILABLE_FIGURES
    ]
    if missing:
        logger.warning(
            "guide figures missing from docs/_generated/: %s; make them with "
            "`python docs/scripts/guide_figures.py` (docs/howto/build-the-docs.md)",
            ", ".join(missing),
        )


def setup(app: Any) -> None:
    app.connect("builder-inited", make_guide_figures)
    app.connect("source-read", drop_unavailable_figures)
    app.connect("source-read", use_executed_copy)


# -- MathJax from the site, not a CDN ----------------------------------------------------------
_MATHJAX = importlib.util.find_spec("sphinx-mathjax-offline")  # its folder has a dash in the name
if _MATHJAX is None or _MATHJAX.origin is None:
    raise RuntimeError(
        "MathJax is served from the site: install the package that ships it with "
        '`python -m pip install -e ".[docs]"` (sphinx-mathjax-offline, from PyPI)'
    )
MATHJAX_STATIC = Path(_MATHJAX.origin).parent / "static"  # holds mathjax/ (MathJax 3.2.2)
if not (MATHJAX_STATIC / "mathjax" / "tex-chtml.js").is_file():
    raise RuntimeError(f"no MathJax in {MATHJAX_STATIC}: reinstall sphinx-mathjax-offline")
mathjax_path = "mathjax/tex-chtml.js"  # relative: served from the site's _static/

# -- HTML --------------------------------------------------------------------------------------
html_theme = "sphinx_rtd_theme"
html_title = f"rplik {release}"
# _static: rplik.css (code lines wrap instead of running out of their box); MATHJAX_STATIC's
# mathjax/ folder is copied to the site's _static/mathjax/.
html_static_path = ["_static", str(MATHJAX_STATIC)]
html_css_files = ["rplik.css"]
