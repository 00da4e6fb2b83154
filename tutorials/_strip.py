"""Strip the outputs of the tutorial notebooks before committing them.

Run ``python tutorials/_strip.py`` to strip every ``tutorials/*.ipynb`` in place, or
``python tutorials/_strip.py --check`` to list the notebooks that still hold outputs (exit 1).
``tests/test_tutorials.py`` runs the same check, so notebooks with outputs never land.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import nbformat

HERE = Path(__file__).resolve().parent
#: Cell metadata that an editor adds while running a notebook.
VOLATILE_METADATA = ("execution", "collapsed", "scrolled")


def notebooks() -> list[Path]:
    """The tutorial notebooks, in order."""
    return sorted(HERE.glob("*.ipynb"))


def has_outputs(nb: nbformat.NotebookNode) -> bool:
    """True when a code cell of ``nb`` holds outputs, an execution count or run metadata."""
    return any(
        cell.cell_type == "code"
        and (
            cell.get("outputs")
            or cell.get("execution_count") is not None
            or any(key in cell.get("metadata", {}) for key in VOLATILE_METADATA)
        )
        for cell in nb.cells
    )


def strip(nb: nbformat.NotebookNode) -> nbformat.NotebookNode:
    """Remove outputs, execution counts and run metadata from every code cell (in place)."""
    for cell in nb.cells:
        if cell.cell_type == "code":
            cell.outputs = []
            cell.execution_count = None
        for key in VOLATILE_METADATA:
            cell.get("metadata", {}).pop(key, None)
    nb.metadata.pop("widgets", None)
    return nb


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--check", action="store_true", help="only report, do not modify")
    args = parser.parse_args(argv)
    dirty = []
    for path in notebooks():
        nb = nbformat.read(path, as_version=4)
        if not has_outputs(nb):
            continue
        dirty.append(path.name)
        if not args.check:
            nbformat.write(strip(nb), path)
    if args.check and dirty:
        print("notebooks with outputs: " + ", ".join(dirty))
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
