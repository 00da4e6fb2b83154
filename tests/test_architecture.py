"""The layers of rplik (docs/explanations/architecture.md), enforced on the import graph.

The graph is read from the source with :mod:`ast`, so an import inside a function (a lazy
import) counts like one at the top of a module; imports under ``if TYPE_CHECKING:`` are for
type checkers only and do not. A test fails on an import that goes up or sideways between
layers, and on any cycle between modules or between packages.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PACKAGE = ROOT / "rplik"

#: Layer of each part of rplik: a part may import only parts of strictly lower layers
#: (and, inside itself, its own modules). Keep in step with the architecture page.
LAYERS: dict[str, int] = {
    "rplik.exceptions": 0,
    "rplik._validation": 1,
    "rplik._atomic": 1,
    "rplik._jit": 1,
    "rplik._reduce": 1,
    "rplik._strict": 1,
    "rplik.model_protocol": 1,  # the one robot-model protocol (structural; numpy only)
    # foundations: each stands on the two above alone
    "rplik.filters": 2,
    "rplik.metrics": 2,
    "rplik.noise": 2,
    "rplik.manipulator": 2,
    "rplik.robots": 2,
    "rplik.drives": 2,
    "rplik.datasets": 2,
    # models built on one foundation
    "rplik.regressors": 3,
    "rplik.trajectory": 3,
    "rplik.ctrl": 3,
    "rplik.calibration": 3,  # geometric calibration of any serial robot (on rplik.robots)
    "rplik.polynomial": 3,  # recursive and batch polynomial models on the estimators
    "rplik.preprocess": 4,
    "rplik.commissioning": 4,  # motor commissioning tests and their identification
    # what joins them
    "rplik.simulate": 5,
    "rplik.identification": 5,
    "rplik.fleet": 6,  # many logs, sweeps, swarms (serially or on Dask)
    "rplik": 6,  # the package's own __init__ (its version, its short names)
    "rplik.reproduce": 7,
    "rplik.cli": 8,
    "rplik.__main__": 9,
}

#: Third-party packages a part must not import when it is imported.
FORBIDDEN_THIRD_PARTY = {"rplik.filters": {"pandas"}, "rplik.datasets": set()}


def _module_name(path: Path) -> str:
    parts = list(path.relative_to(ROOT).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts = parts[:-1]
    return ".".join(parts)


def _modules() -> dict[str, Path]:
    return {_module_name(p): p for p in sorted(PACKAGE.rglob("*.py"))}


def _type_checking_nodes(tree: ast.AST) -> set[int]:
    """ids of the nodes under ``if TYPE_CHECKING:``."""
    skip: set[int] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.If):
            test = node.test
            name = test.id if isinstance(test, ast.Name) else getattr(test, "attr", None)
            if name == "TYPE_CHECKING":
                skip |= {id(n) for stmt in node.body for n in ast.walk(stmt)}
    return skip


def _imports(name: str, path: Path, modules: dict[str, Path]) -> tuple[set[str], set[str]]:
    """rplik modules (lazy imports included) and third-party packages imported at import time.

    A third-party import inside a function (``pandas`` for an optional ``to_frame``) loads
    nothing until it is called, so only the import-time ones count for
    :data:`FORBIDDEN_THIRD_PARTY`; every rplik import counts.
    """
    tree = ast.parse(path.read_text(encoding="utf-8"), filename=str(path))
    skip = _type_checking_nodes(tree)
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    internal: set[str] = set()
    external: set[str] = set()
    lazy = {
        id(n)
        for f in ast.walk(tree)
        if isinstance(f, (ast.FunctionDef, ast.AsyncFunctionDef))
        for n in ast.walk(f)
    }
    for node in ast.walk(tree):
        if id(node) in skip:
            continue
        targets: list[str] = []
        if isinstance(node, ast.Import):
            targets = [alias.name for alias in node.names]
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")[: len(package.split(".")) - node.level + 1]
                origin = ".".join(base + ([node.module] if node.module else []))
            else:
                origin = node.module or ""
            # ``from pkg import submodule`` depends on the submodule
            subs = [f"{origin}.{a.name}" for a in node.names if f"{origin}.{a.name}" in modules]
            targets = subs or [origin]
        for target in targets:
            if target == "rplik" or target.startswith("rplik."):
                internal.add(target)
            elif id(node) not in lazy:
                external.add(target.split(".")[0])
    return internal, external


def _part(module: str) -> str:
    """The layered part a module belongs to (``rplik.ctrl.loop`` -> ``rplik.ctrl``)."""
    parts = module.split(".")
    return module if len(parts) == 1 else ".".join(parts[:2])


@pytest.fixture(scope="module")
def graph() -> dict[str, tuple[set[str], set[str]]]:
    modules = _modules()
    return {name: _imports(name, path, modules) for name, path in modules.items()}


def test_every_part_has_a_layer(graph) -> None:
    missing = sorted({_part(m) for m in graph} - set(LAYERS))
    assert not missing, f"add these parts of rplik to LAYERS and the architecture page: {missing}"


def test_no_import_goes_up_or_sideways(graph) -> None:
    bad = []
    for module, (internal, _) in graph.items():
        src = _part(module)
        for target in internal:
            dst = _part(target)
            if dst != src and not LAYERS[dst] < LAYERS[src]:
                bad.append(f"{module} -> {target} ({src} layer {LAYERS[src]}, {dst} {LAYERS[dst]})")
    assert not bad, "forbidden imports:\n" + "\n".join(sorted(bad))


def test_forbidden_third_party_imports(graph) -> None:
    bad = [
        f"{module} imports {pkg}"
        for module, (_, external) in graph.items()
        for pkg in external & FORBIDDEN_THIRD_PARTY.get(_part(module), set())
    ]
    assert not bad, "\n".join(bad)


def _cycle(edges: dict[str, set[str]]) -> list[str] | None:
    """One cycle of the directed graph ``edges``, or None."""
    state: dict[str, int] = {}  # 1 on the stack, 2 done
    stack: list[str] = []

    def visit(node: str) -> list[str] | None:
        state[node] = 1
        stack.append(node)
        for nxt in sorted(edges.get(node, ())):
            if state.get(nxt) == 1:
                return [*stack[stack.index(nxt) :], nxt]
            if nxt not in state and (found := visit(nxt)):
                return found
        stack.pop()
        state[node] = 2
        return None

    for node in sorted(edges):
        if node not in state and (found := visit(node)):
            return found
    return None


def test_no_cycle_between_modules(graph) -> None:
    edges = {
        m: {t for t in internal if t in graph and t != m} for m, (internal, _) in graph.items()
    }
    cycle = _cycle(edges)
    assert cycle is None, "import cycle: " + " -> ".join(cycle or [])


def test_no_cycle_between_packages(graph) -> None:
    edges: dict[str, set[str]] = {}
    for module, (internal, _) in graph.items():
        edges.setdefault(_part(module), set()).update(
            _part(t) for t in internal if _part(t) != _part(module)
        )
    cycle = _cycle(edges)
    assert cycle is None, "import cycle: " + " -> ".join(cycle or [])


def test_the_checks_catch_what_they_are_for() -> None:
    """The cycle finder and the layer rule on small graphs of known answer."""
    assert _cycle({"a": {"b"}, "b": {"c"}, "c": {"a"}}) == ["a", "b", "c", "a"]
    assert _cycle({"a": {"b"}, "b": {"c"}, "c": set()}) is None
    assert LAYERS["rplik.datasets"] < LAYERS["rplik.simulate"] < LAYERS["rplik.cli"]
    src = "import rplik.cli\nif TYPE_CHECKING:\n    import rplik.reproduce\n"
    tree = ast.parse(src)
    skipped = _type_checking_nodes(tree)
    kept = [n for n in ast.walk(tree) if isinstance(n, ast.Import) and id(n) not in skipped]
    assert [a.name for n in kept for a in n.names] == ["rplik.cli"]


def test_the_architecture_page_states_the_layers() -> None:
    page = (ROOT / "docs" / "explanations" / "architecture.md").read_text(encoding="utf-8")
    for part in LAYERS:
        assert f"`{part}`" in page, f"docs/explanations/architecture.md does not mention {part}"
