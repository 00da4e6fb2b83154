"""Every public name of rplik has a numpydoc docstring with the sections it needs.

Public modules: the top-level package, each of its modules and subpackages whose name does not
start with an underscore (except the command line, ``rplik.cli``, documented by ``--help``), and
the public submodules listed in ``EXTRA_PUBLIC``. For each class and function in a public
module's ``__all__``:

* a docstring that numpydoc parses, with a summary line;
* an ``Examples`` section with at least one doctest line (``>>>``), run by
  ``python -m pytest --doctest-modules rplik``;
* functions: every parameter documented under ``Parameters``, and a ``Returns`` (or ``Yields``)
  section unless the function returns None;
* classes: every constructor parameter documented under ``Parameters`` or ``Attributes``;
  every public method and property has a docstring.

Each public module must also have a page in the API reference (an ``automodule`` directive in
``docs/api/*.rst``).
"""

from __future__ import annotations

import importlib
import inspect
import pkgutil
import re
import warnings
from pathlib import Path

import pytest

docscrape = pytest.importorskip("numpydoc.docscrape")

import rplik  # noqa: E402

REPO_ROOT = Path(__file__).resolve().parents[1]
API_DIR = REPO_ROOT / "docs" / "api"
NOT_API = {"rplik.cli"}  # the command line: documented by `rplik --help` and the docs pages
EXTRA_PUBLIC = ("rplik.datasets.maps",)


def public_modules() -> list[str]:
    names = ["rplik"]
    for info in pkgutil.iter_modules(rplik.__path__, "rplik."):
        leaf = info.name.rsplit(".", 1)[1]
        if not leaf.startswith("_") and info.name not in NOT_API:
            names.append(info.name)
    return names + list(EXTRA_PUBLIC)


def public_objects() -> list[tuple[str, object]]:
    """``(qualified name, object)`` of every class and function, each object once."""
    seen: dict[int, str] = {}
    out = []
    for modname in public_modules():
        module = importlib.import_module(modname)
        for name in getattr(module, "__all__", ()):
            obj = getattr(module, name)
            if not (inspect.isclass(obj) or inspect.isfunction(obj)) or id(obj) in seen:
                continue
            seen[id(obj)] = f"{modname}.{name}"
            out.append((f"{modname}.{name}", obj))
    return out


OBJECTS = public_objects()


def parse(obj: object) -> docscrape.NumpyDocString:
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # an unknown section or a malformed one is a failure
        return docscrape.NumpyDocString(inspect.getdoc(obj) or "")


def documented_names(section: list) -> set[str]:
    names: set[str] = set()
    for entry in section:
        for part in entry.name.split(","):
            names.add(part.strip().lstrip("*"))
    return names


def signature_parameters(func: object) -> list[str]:
    try:
        params = inspect.signature(func).parameters.values()  # type: ignore[arg-type]
    except (TypeError, ValueError):
        return []
    return [
        p.name
        for p in params
        if p.name not in ("self", "cls")
        and p.kind not in (inspect.Parameter.VAR_POSITIONAL, inspect.Parameter.VAR_KEYWORD)
    ]


@pytest.mark.parametrize("modname", public_modules())
def test_public_module_has_all_and_an_api_page(modname: str) -> None:
    module = importlib.import_module(modname)
    assert isinstance(getattr(module, "__all__", None), list | tuple), f"{modname} has no __all__"
    assert inspect.getdoc(module), f"{modname} has no module docstring"
    pages = "\n".join(p.read_text(encoding="utf-8") for p in API_DIR.glob("*.rst"))
    assert re.search(rf"^\.\. automodule:: {re.escape(modname)}\s*$", pages, re.M), (
        f"{modname} has no page in docs/api/"
    )


@pytest.mark.parametrize(("qualname", "obj"), OBJECTS, ids=[q for q, _ in OBJECTS])
def test_numpydoc_docstring(qualname: str, obj: object) -> None:
    doc = parse(obj)
    problems = []
    if not doc["Summary"]:
        problems.append("no summary line")
    if not any(">>>" in line for line in doc["Examples"]):
        problems.append("no Examples section with a doctest")
    if inspect.isfunction(obj):
        missing = set(signature_parameters(obj)) - documented_names(doc["Parameters"])
        if missing:
            problems.append(f"parameters not documented: {sorted(missing)}")
        returns = inspect.signature(obj).return_annotation
        if returns not in (None, "None") and not (doc["Returns"] or doc["Yields"]):
            problems.append("no Returns section")
    else:
        init = obj.__init__ if "__init__" in vars(obj) else None  # type: ignore[misc]
        params = signature_parameters(init) if init is not None else []
        names = documented_names(doc["Parameters"]) | documented_names(doc["Attributes"])
        missing = set(params) - names
        if missing:
            problems.append(f"constructor parameters not documented: {sorted(missing)}")
    assert not problems, f"{qualname}: " + "; ".join(problems)


def _public_members(cls: type) -> list[tuple[str, object]]:
    members = []
    for name, value in vars(cls).items():
        if name.startswith("_"):
            continue
        if isinstance(value, property | staticmethod | classmethod) or inspect.isfunction(value):
            members.append((name, value))
    return members


METHODS = [
    (f"{q}.{name}", member)
    for q, obj in OBJECTS
    if inspect.isclass(obj)
    for name, member in _public_members(obj)
]


@pytest.mark.parametrize(("qualname", "member"), METHODS, ids=[q for q, _ in METHODS])
def test_public_method_has_a_docstring(qualname: str, member: object) -> None:
    target = member.fget if isinstance(member, property) else member  # type: ignore[union-attr]
    target = getattr(target, "__func__", target)
    assert inspect.getdoc(target), f"{qualname} has no docstring"
    parse(target)  # and numpydoc parses it
