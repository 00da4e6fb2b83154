"""Every file rplik writes goes through rplik._atomic (issue 27).

The scan reads rplik/ and tools/ with :mod:`ast` and fails on any call that writes a file
another way: ``open(..., "w")``, ``Path.write_text``/``write_bytes``, a pandas ``to_csv``/
``to_parquet``/... or numpy ``save*`` given a path, ``savefig`` given a path, ``shutil`` copies and
``os.rename``. A pandas or matplotlib writer is allowed where it writes into the file object of
``atomic_write``/``atomic_open`` (inside a ``lambda`` or a ``with atomic_open(...)`` block), and
``to_csv()`` with no target returns a string.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
#: The output layer itself.
LAYER = set((REPO / "rplik" / "_atomic").glob("*.py"))
#: Writers that take a path as their first argument (pandas, numpy, matplotlib).
PATH_WRITERS = {
    "to_csv", "to_parquet", "to_json", "to_excel", "to_feather", "to_pickle", "to_hdf",
    "to_html", "to_latex", "to_markdown", "to_stata", "savefig", "save", "savez",
    "savez_compressed", "savetxt", "tofile", "dump_to_file",
}  # fmt: skip
FORBIDDEN_METHODS = {"write_text", "write_bytes", "symlink_to", "hardlink_to", "touch"}
FORBIDDEN_FUNCTIONS = {
    ("shutil", "copy"), ("shutil", "copy2"), ("shutil", "copyfile"), ("shutil", "move"),
    ("shutil", "copytree"), ("os", "rename"), ("os", "replace"), ("os", "link"),
    ("os", "symlink"),
}  # fmt: skip


def _is_atomic_with(node: ast.With) -> bool:
    for item in node.items:
        call = item.context_expr
        if isinstance(call, ast.Call):
            f = call.func
            name = f.attr if isinstance(f, ast.Attribute) else getattr(f, "id", "")
            if name == "atomic_open":
                return True
    return False


_WRITE_FLAGS = {"O_WRONLY", "O_RDWR", "O_CREAT", "O_APPEND", "O_TRUNC"}


def _is_mode(value: object) -> bool:
    return isinstance(value, str) and 0 < len(value) <= 4 and set(value) <= set("rwabxt+")


def _write_mode(call: ast.Call, os_open: bool = False) -> bool:
    """Whether ``open``-like ``call`` opens for writing (``os.open``: by its flags)."""
    if os_open:
        names = {n.attr if isinstance(n, ast.Attribute) else getattr(n, "id", "")
                 for arg in call.args[1:2] for n in ast.walk(arg)}  # fmt: skip
        return bool(names & _WRITE_FLAGS)
    modes = [kw.value for kw in call.keywords if kw.arg == "mode"]
    modes += [a for a in call.args[:2] if isinstance(a, ast.Constant) and _is_mode(a.value)]
    if not modes and len(call.args) > 1:
        return True  # a computed mode: it cannot be shown to be read-only
    for mode in modes:
        if not isinstance(mode, ast.Constant):
            return True
        if any(c in mode.value for c in "wax+"):
            return True
    return False


def _memory_buffers(tree: ast.AST) -> set[str]:
    """Names assigned an in-memory buffer (``io.BytesIO()``, ``io.StringIO()``) in the module."""
    names = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Assign) and isinstance(node.value, ast.Call):
            f = node.value.func
            called = f.attr if isinstance(f, ast.Attribute) else getattr(f, "id", "")
            if called in ("BytesIO", "StringIO"):
                names.update(t.id for t in node.targets if isinstance(t, ast.Name))
    return names


def violations(source: str, filename: str = "<source>") -> list[str]:
    """``file:line: what`` for each write that bypasses the output layer."""
    tree = ast.parse(source, filename)
    buffers = _memory_buffers(tree)
    found: list[str] = []

    def visit(node: ast.AST, inside_writer: bool) -> None:
        if isinstance(node, ast.Lambda) or (isinstance(node, ast.With) and _is_atomic_with(node)):
            inside_writer = True
        if isinstance(node, ast.Call):
            f = node.func
            where = f"{filename}:{node.lineno}"
            if isinstance(f, ast.Name) and f.id == "open" and _write_mode(node):
                found.append(f"{where}: open() for writing")
            if isinstance(f, ast.Attribute):
                if f.attr in FORBIDDEN_METHODS:
                    found.append(f"{where}: .{f.attr}()")
                base = f.value.id if isinstance(f.value, ast.Name) else None
                if f.attr == "open" and _write_mode(node, os_open=base == "os"):
                    found.append(f"{where}: .open() for writing")
                if (base, f.attr) in FORBIDDEN_FUNCTIONS:
                    found.append(f"{where}: {base}.{f.attr}()")
                into_memory = bool(node.args) and (
                    isinstance(node.args[0], ast.Name) and node.args[0].id in buffers
                )
                if f.attr in PATH_WRITERS and not inside_writer and not into_memory:
                    takes_target = bool(node.args) or any(
                        kw.arg in ("path", "path_or_buf", "fname", "file", "buf", "fp")
                        for kw in node.keywords
                    )
                    if takes_target or f.attr in ("savefig", "save", "savez", "tofile"):
                        found.append(f"{where}: .{f.attr}() writes a file outside the layer")
        for child in ast.iter_child_nodes(node):
            visit(child, inside_writer)

    visit(tree, False)
    return found


def _sources() -> list[Path]:
    files = sorted((REPO / "rplik").rglob("*.py")) + sorted((REPO / "tools").rglob("*.py"))
    return [p for p in files if p not in LAYER]


def test_no_module_writes_a_file_outside_the_output_layer() -> None:
    found = []
    for path in _sources():
        found += violations(path.read_text(encoding="utf-8"), str(path.relative_to(REPO)))
    assert not found, "write these through rplik._atomic:\n" + "\n".join(found)


@pytest.mark.parametrize(
    "bad",
    [
        "open(p, 'w').write('x')",
        "Path(p).write_text('x')",
        "df.to_csv(p)",
        "df.to_parquet(path=p)",
        "fig.savefig(p, dpi=100)",
        "np.savez(p, a=1)",
        "shutil.copy(a, b)",
        "os.replace(a, b)",
        "with open(p, mode='a') as fh: pass",
        "Path(p).open('w')",
        "os.open(p, os.O_WRONLY | os.O_CREAT)",
    ],
)
def test_the_scan_finds_each_kind_of_direct_write(bad: str) -> None:
    assert violations(bad)


@pytest.mark.parametrize(
    "good",
    [
        "atomic_write(p, lambda fh: fig.savefig(fh, format='png'))",
        "atomic_write(p, df.to_csv(index=False))",
        "with atomic_open(p, 'w') as fh:\n    np.savetxt(fh, a)",
        "open(p).read()",
        "open(p, 'rb').read()",
        "buffer = io.BytesIO()\nfig.savefig(buffer, format='png')",
        "os.open(p, os.O_RDONLY | os.O_NONBLOCK)",
        "Path(p).open()",
    ],
)
def test_writes_through_the_layer_pass(good: str) -> None:
    assert not violations(good)
