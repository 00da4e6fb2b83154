"""Reading a user's small text files strictly: model files, metadata blocks, sidecars.

Every file a user names is data, and every reader of rplik's small files goes through here:

* :func:`read_regular_file` reads a regular file of bounded size: a FIFO (which would block), a
  device (``/dev/zero`` never ends), a folder, a dangling link or a file under ``/proc`` (whose
  size the system does not know) is refused before a byte is read, and nothing larger than the
  cap is ever held.
* :func:`strict_yaml` parses YAML with a safe loader and refuses what a safe loader still lets
  through: anchors and aliases (the "billion laughs"), nesting deeper than
  :data:`MAX_DEPTH`, a key given twice (the last would silently win), and the scalars that YAML
  1.1 (which PyYAML implements) and YAML 1.2 read differently: ``1:30`` is 90 to YAML 1.1,
  ``010`` is 8, ``1_000`` is 1000 and ``yes``/``no``/``on``/``off`` are booleans; a modern reader
  sees a string, 10, a string and strings. Such a value is refused with a hint (quote it, or
  write the number or ``true``/``false`` plainly), never guessed. ``1e3`` and ``1.5e3``, text to
  YAML 1.1, are the numbers YAML 1.2 reads.
* :func:`strict_json` refuses a key given twice.

Failures are :class:`StrictInputError` (a ``ValueError``) naming the file and line; callers wrap
them into their own errors. Imports only the standard library, PyYAML and
:mod:`rplik.exceptions`.
"""

from __future__ import annotations

import json
import os
import re
import stat
from pathlib import Path
from typing import Any

import yaml

__all__ = [
    "EXPONENT_FLOAT",
    "MAX_DEPTH",
    "StrictInputError",
    "decode_utf8",
    "read_regular_file",
    "strict_json",
    "strict_yaml",
]

#: Deepest nesting of mappings and sequences accepted in a YAML or JSON document.
MAX_DEPTH = 64


class StrictInputError(ValueError):
    """A small input file that rplik refuses to read; the message names the file and line."""


def read_regular_file(path: str | Path, max_bytes: int, what: str = "file") -> bytes:
    """The bytes of ``path``, a regular file of at most ``max_bytes`` bytes.

    Symlinks are followed to their target, which is checked like any file; a file whose target
    lies under ``/proc`` or ``/sys`` (sizes unknown, contents the system's) is refused.

    Parameters
    ----------
    path : str or Path
        The file.
    max_bytes : int
        The cap; a larger file is refused before it is read.
    what : str, optional
        What the file is, for the message (``"model file"``, ``"sidecar"``).

    Returns
    -------
    bytes

    Raises
    ------
    StrictInputError
        Missing, not a regular file, too large, or unreadable.

    Examples
    --------
    >>> read_regular_file("/dev/zero", 100, "model file")
    Traceback (most recent call last):
    ...
    rplik._strict.StrictInputError: /dev/zero: the model file is a character device, not a regular file
    """
    path = Path(path)
    try:
        target = Path(os.path.realpath(path))
        info = os.stat(path)
    except FileNotFoundError:
        kind = "a dangling symlink" if os.path.islink(path) else "missing"
        raise StrictInputError(f"{path}: the {what} is {kind}") from None
    except OSError as exc:
        raise StrictInputError(f"{path}: cannot read the {what}: {exc.strerror}") from None
    if not stat.S_ISREG(info.st_mode):
        raise StrictInputError(f"{path}: the {what} is {_kind(info.st_mode)}, not a regular file")
    if target.parts[:2] in (("/", "proc"), ("/", "sys")):
        raise StrictInputError(f"{path}: the {what} is a system file ({target}), not data")
    if info.st_size > max_bytes:
        raise StrictInputError(
            f"{path}: the {what} has {info.st_size} bytes, larger than the limit of {max_bytes}"
        )
    try:
        fd = os.open(path, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0))
    except OSError as exc:
        raise StrictInputError(f"{path}: cannot read the {what}: {exc.strerror}") from None
    with os.fdopen(fd, "rb") as fh:
        if not stat.S_ISREG(os.fstat(fh.fileno()).st_mode):  # swapped since the stat
            raise StrictInputError(f"{path}: the {what} is not a regular file")
        data = fh.read(max_bytes + 1)
    if len(data) > max_bytes:
        raise StrictInputError(f"{path}: the {what} grew past the limit of {max_bytes} bytes")
    return data


def _kind(mode: int) -> str:
    if stat.S_ISDIR(mode):
        return "a folder"
    if stat.S_ISFIFO(mode):
        return "a FIFO (named pipe)"
    if stat.S_ISCHR(mode):
        return "a character device"
    if stat.S_ISBLK(mode):
        return "a block device"
    if stat.S_ISSOCK(mode):
        return "a socket"
    return "not a regular file"


def decode_utf8(data: bytes, where: str) -> str:
    """``data`` as UTF-8 text (a leading BOM dropped), or a :class:`StrictInputError`.

    Examples
    --------
    >>> decode_utf8(b"\\xef\\xbb\\xbfa: 1", "m.yaml")
    'a: 1'
    """
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise StrictInputError(
            f"{where}: not UTF-8 text (byte {exc.start} is 0x{data[exc.start]:02x})"
        ) from None
    return text.removeprefix("\ufeff")


# -- YAML ----------------------------------------------------------------------------------------
_BASE_LOADER = getattr(yaml, "CSafeLoader", yaml.SafeLoader)

#: Plain scalars that YAML 1.1 (PyYAML) reads as something YAML 1.2 does not, with the hint.
_AMBIGUOUS = [
    (re.compile(r"[-+]?[0-9][0-9_]*(?::[0-5]?[0-9])+(?:\.[0-9_]*)?", re.ASCII),
     "YAML 1.1 reads it as a base-60 number ({value} -> {read!r}); quote it for text, or "
     "write the number out"),
    (re.compile(r"[-+]?0[0-7_]+", re.ASCII),
     "YAML 1.1 reads a leading 0 as octal ({value} -> {read!r}); write the number without it"),
    (re.compile(r"[-+]?0b[0-1_]+", re.ASCII),
     "YAML 1.1 reads it as binary ({value} -> {read!r}); write the number in decimal"),
    (re.compile(r"[-+]?[0-9][0-9]*_[0-9_]*(?:\.[0-9_]*)?(?:[eE][-+]?[0-9]+)?", re.ASCII),
     "YAML 1.1 drops the underscores ({value} -> {read!r}), YAML 1.2 reads text; write the "
     "number without them"),
    (re.compile(r"y|Y|yes|Yes|YES|n|N|no|No|NO|on|On|ON|off|Off|OFF"),
     "YAML 1.1 reads it as a boolean ({value} -> {read!r}), YAML 1.2 as text; write true or "
     "false, or quote it"),
]  # fmt: skip


class _Refused(yaml.constructor.ConstructorError):
    """A value this module refuses (a duplicate key, a YAML 1.1-only reading)."""


class _StrictLoader(_BASE_LOADER):  # type: ignore[misc, valid-type]
    """A safe loader that refuses duplicate keys and YAML 1.1-only readings of scalars."""


def _construct_mapping(loader: Any, node: yaml.MappingNode, deep: bool = False) -> dict:
    loader.flatten_mapping(node)
    out: dict = {}
    for key_node, value_node in node.value:
        key = loader.construct_object(key_node, deep=deep)
        try:
            hash(key)
        except TypeError:
            raise yaml.constructor.ConstructorError(
                None, None, "a mapping key must be a plain value", key_node.start_mark
            ) from None
        if key in out:
            raise _Refused(
                None, None, f"the key {key!r} is given twice (the last would win)",
                key_node.start_mark,
            )  # fmt: skip
        out[key] = loader.construct_object(value_node, deep=deep)
    return out


def _checked(tag: str) -> Any:
    """The constructor of ``tag`` that first refuses a YAML 1.1-only reading of the scalar."""
    base = _BASE_LOADER.yaml_constructors[tag]

    def construct(loader: Any, node: yaml.ScalarNode) -> Any:
        read = base(loader, node)
        if not node.style:  # a plain (unquoted) scalar (the C parser says "", the Python one None)
            for pattern, hint in _AMBIGUOUS:
                if pattern.fullmatch(node.value):
                    raise _Refused(
                        None, None, f"'{node.value}': " + hint.format(value=node.value, read=read),
                        node.start_mark,
                    )  # fmt: skip
        return read

    return construct


# YAML 1.2 reads 1e3 and 1.5e3 as numbers; PyYAML's 1.1 resolver wants a sign in the exponent
# (1.5e+3) and reads them as text
#: (A writer's dumper adds the same resolver, so it quotes a string such as "1e100".)
EXPONENT_FLOAT = re.compile(r"[-+]?(?:\.[0-9]+|[0-9]+(?:\.[0-9]*)?)[eE][-+]?[0-9]+", re.ASCII)
_StrictLoader.add_implicit_resolver(
    "tag:yaml.org,2002:float", EXPONENT_FLOAT, list("-+0123456789.")
)
_StrictLoader.add_constructor(yaml.resolver.BaseResolver.DEFAULT_MAPPING_TAG, _construct_mapping)
for _tag in ("tag:yaml.org,2002:int", "tag:yaml.org,2002:float", "tag:yaml.org,2002:bool"):
    _StrictLoader.add_constructor(_tag, _checked(_tag))


def strict_yaml(text: str, where: str, line_offset: int = 0) -> Any:
    """Parse ``text`` (from ``where``) as YAML, strictly (see the module).

    Parameters
    ----------
    text : str
        The document.
    where : str
        The file (or block) it came from, for the message.
    line_offset : int, optional
        Added to YAML's line numbers (a block that starts further down a file).

    Returns
    -------
    object
        The document's value.

    Raises
    ------
    StrictInputError
        Naming ``where`` and the line.

    Examples
    --------
    >>> strict_yaml("gear_ratio: 30\\ncounts_per_rev: 4096", "m.yaml")
    {'gear_ratio': 30, 'counts_per_rev': 4096}
    >>> strict_yaml("a: 1\\na: 2", "m.yaml")
    Traceback (most recent call last):
    ...
    rplik._strict.StrictInputError: m.yaml, line 2: the key 'a' is given twice (the last would win)
    >>> strict_yaml("gear_ratio: 1:30", "m.yaml")  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    rplik._strict.StrictInputError: m.yaml, line 1: '1:30': YAML 1.1 reads it as a base-60 number ...
    """

    def fail(what: str, mark: Any = None) -> StrictInputError:
        loc = f"{where}, line {mark.line + 1 + line_offset}" if mark is not None else where
        return StrictInputError(f"{loc}: {what}")

    try:
        depth = 0
        for event in yaml.parse(text, Loader=_StrictLoader):
            if isinstance(event, yaml.AliasEvent) or getattr(event, "anchor", None):
                raise fail(
                    "YAML anchors and aliases (&name / *name) are not accepted; write the "
                    "values out",
                    event.start_mark,
                )
            if isinstance(event, (yaml.MappingStartEvent, yaml.SequenceStartEvent)):
                depth += 1
                if depth > MAX_DEPTH:
                    raise fail(f"nested deeper than {MAX_DEPTH} levels", event.start_mark)
            elif isinstance(event, (yaml.MappingEndEvent, yaml.SequenceEndEvent)):
                depth -= 1
        return yaml.load(text, Loader=_StrictLoader)  # a subclass of the safe loader
    except StrictInputError:
        raise
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        problem = getattr(exc, "problem", None) or str(exc).splitlines()[0]
        if isinstance(exc, _Refused):
            raise fail(problem, mark) from None
        raise fail(f"not valid YAML: {problem}", mark) from None
    except (ValueError, OverflowError, RecursionError, MemoryError) as exc:
        first = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
        raise fail(f"a value cannot be read: {first[:200]}") from None


def strict_json(text: str, where: str) -> Any:
    """Parse ``text`` as JSON, refusing a key given twice and nesting deeper than the cap.

    Examples
    --------
    >>> strict_json('{"a": 1, "a": 2}', "s.json")
    Traceback (most recent call last):
    ...
    rplik._strict.StrictInputError: s.json: the key 'a' is given twice (the last would win)
    """

    def pairs(items: list[tuple[str, Any]]) -> dict[str, Any]:
        out: dict[str, Any] = {}
        for key, value in items:
            if key in out:
                raise StrictInputError(
                    f"{where}: the key {key!r} is given twice (the last would win)"
                )
            out[key] = value
        return out

    try:
        value = json.loads(text, object_pairs_hook=pairs)
    except StrictInputError:
        raise
    except json.JSONDecodeError as exc:
        raise StrictInputError(
            f"{where}, line {exc.lineno}, column {exc.colno}: invalid JSON: {exc.msg}"
        ) from None
    except (ValueError, RecursionError) as exc:  # huge integers, deep nesting
        raise StrictInputError(f"{where}: invalid JSON: {str(exc)[:200]}") from None
    if _depth(value) > MAX_DEPTH:
        raise StrictInputError(f"{where}: nested deeper than {MAX_DEPTH} levels")
    return value


def _depth(value: Any, level: int = 0) -> int:
    if level > MAX_DEPTH:
        return level
    if isinstance(value, dict):
        return max((_depth(v, level + 1) for v in value.values()), default=level + 1)
    if isinstance(value, list):
        return max((_depth(v, level + 1) for v in value), default=level + 1)
    return level
