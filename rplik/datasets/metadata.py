"""Log metadata: the ``# key: value`` header block, sidecar files, merging and writing.

The header block is the run of lines at the top of the CSV file that start with ``#``; with the
``#`` (and one following space) removed they form a YAML mapping, parsed with
``yaml.safe_load`` (never a loader that builds Python objects). A sidecar ``<stem>.meta.yaml`` or
``<stem>.meta.json`` next to ``<stem>.csv`` holds the same mapping. Both may be present; a key
given in both must have the same value.

Encoder resolution lives under ``joints``, keyed by joint number::

    # joints:
    #   1: {counts_per_rev: 4096, gear_ratio: 100}
    #   2: {counts_per_rev: 2000, gear_ratio: 5, lead_m: 0.005}

Joint keys are normalised to ``int`` (JSON only has string keys).

Examples
--------
>>> meta, n = parse_header_block(["# robot: rpp", "# dt: 0.001", "t_s,q1_rad"], "log.csv")
>>> meta, n
({'robot': 'rpp', 'dt': 0.001}, 2)
"""

from __future__ import annotations

import json
import math
import os
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from rplik._atomic import atomic_write
from rplik._strict import (
    EXPONENT_FLOAT,
    MAX_DEPTH,
    StrictInputError,
    decode_utf8,
    read_regular_file,
    strict_json,
    strict_yaml,
)
from rplik.exceptions import DataFormatError

__all__ = [
    "dump_header_block",
    "merge_metadata",
    "normalise_metadata",
    "parse_header_block",
    "read_sidecar",
    "sidecar_paths",
]


class MetadataProblem(DataFormatError):
    """A metadata problem with a location (the loader collects these into one error)."""


#: Deepest nesting of lists / mappings a metadata block may have (deeper is refused before
#: Python's recursion limit is near).
MAX_YAML_DEPTH = MAX_DEPTH


def _safe_yaml(text: str, where: str, line_offset: int = 0) -> Any:
    """:func:`rplik._strict.strict_yaml` (no aliases, no deep nesting, no duplicate keys, no
    YAML 1.1-only numbers or booleans), its failures as :class:`MetadataProblem`."""
    try:
        return strict_yaml(text, where, line_offset)
    except StrictInputError as exc:
        raise MetadataProblem(str(exc)) from None


def parse_header_block(lines: Sequence[str], path: str | Path) -> tuple[dict[str, Any], int]:
    """Parse the leading ``#`` lines of a CSV file.

    Parameters
    ----------
    lines : sequence of str
        The file's first lines (without line endings); parsing stops at the first line that
        does not start with ``#``.
    path : str or Path
        File name for error messages.

    Returns
    -------
    metadata : dict
        The parsed mapping (empty when there is no header block).
    n_lines : int
        Number of header lines.

    Raises
    ------
    MetadataProblem
        If the block is not valid YAML or not a mapping; the message names the line.
    """
    body = []
    for line in lines:
        if not line.startswith("#"):
            break
        text = line[1:]
        body.append(text[1:] if text.startswith(" ") else text)
    n = len(body)
    if n == 0 or not "".join(body).strip():
        return {}, n
    try:
        meta = _safe_yaml("\n".join(body), str(path))
    except MetadataProblem as exc:
        text = str(exc).replace(": not valid YAML:", ": header block is not valid YAML:", 1)
        raise MetadataProblem(text) from None
    if meta is None:
        return {}, n
    if not isinstance(meta, dict):
        raise MetadataProblem(
            f"{path}, lines 1-{n}: header block must be a 'key: value' mapping, "
            f"got a {type(meta).__name__}"
        )
    return normalise_metadata(meta, path), n


def sidecar_paths(csv_path: str | Path) -> list[Path]:
    """The sidecar files that exist next to ``csv_path`` (``<stem>.meta.yaml|.yml|.json``)."""
    p = Path(csv_path)
    stem = p.name[: -len(p.suffix)] if p.suffix else p.name
    found = [p.with_name(f"{stem}.meta{ext}") for ext in (".yaml", ".yml", ".json")]
    # every name that exists, a FIFO, a folder or a dangling link included: reading one that is
    # not a regular file is an error that names it, never a silent skip
    return [f for f in found if os.path.lexists(f)]


def read_sidecar(path: str | Path, max_bytes: int = 1 << 20) -> dict[str, Any]:
    """Read a sidecar metadata file (YAML with a safe loader, or JSON).

    A regular file of at most ``max_bytes`` bytes (default 1 MiB); YAML anchors and aliases are
    refused.

    Raises
    ------
    MetadataProblem
        If it cannot be parsed or is not a mapping; the message names the file and line.
    """
    return parse_sidecar(read_sidecar_bytes(path, max_bytes), path)


def read_sidecar_bytes(path: str | Path, max_bytes: int = 1 << 20) -> bytes:
    """The bytes of a sidecar file: a regular file of at most ``max_bytes`` bytes, read once.

    A loader that checks a sidecar's digest hashes and parses these same bytes, so a sidecar
    replaced between the check and the parse cannot be paired with the wrong log.

    Raises
    ------
    MetadataProblem
        If it is not a regular file, is too large or cannot be read.
    """
    try:
        return read_regular_file(path, max_bytes, "sidecar")
    except StrictInputError as exc:
        raise MetadataProblem(str(exc)) from None


def parse_sidecar(raw: bytes, path: str | Path) -> dict[str, Any]:
    """Parse the bytes of sidecar ``path`` (YAML with a safe loader, or JSON by its suffix).

    Raises
    ------
    MetadataProblem
        If it is not UTF-8, cannot be parsed or is not a mapping; the message names the file.
    """
    path = Path(path)
    try:
        text = decode_utf8(raw, f"{path}: cannot read sidecar")
    except StrictInputError as exc:
        raise MetadataProblem(str(exc)) from None
    if path.suffix == ".json":
        try:
            meta = strict_json(text, str(path))
        except StrictInputError as exc:
            raise MetadataProblem(str(exc)) from None
    else:
        meta = _safe_yaml(text, str(path))
    if meta is None:
        return {}
    if not isinstance(meta, dict):
        raise MetadataProblem(f"{path}: sidecar must hold a mapping, got {type(meta).__name__}")
    return normalise_metadata(meta, path)


def normalise_metadata(meta: Mapping[str, Any], path: str | Path = "<metadata>") -> dict[str, Any]:
    """Copy a metadata mapping with string top-level keys and ``int`` joint keys.

    Raises
    ------
    MetadataProblem
        If a top-level key is not a string or a ``joints`` key is not a joint number.
    """
    out: dict[str, Any] = {}
    for key, value in meta.items():
        if not isinstance(key, str):
            raise MetadataProblem(f"{path}: metadata keys must be strings, got {key!r}")
        out[key] = value
    joints = out.get("joints")
    if joints is not None:
        if not isinstance(joints, Mapping):
            raise MetadataProblem(f"{path}: 'joints' must map joint numbers to settings")
        fixed: dict[int, Any] = {}
        for key, value in joints.items():
            text = str(key)
            if isinstance(key, bool) or not text.isdigit() or int(text) < 1:
                raise MetadataProblem(
                    f"{path}: 'joints' keys must be joint numbers from 1, got {key!r}"
                )
            if not isinstance(value, Mapping):
                raise MetadataProblem(f"{path}: joints.{key} must be a mapping of settings")
            fixed[int(text)] = dict(value)
        out["joints"] = fixed
    return out


def merge_metadata(
    sources: Sequence[tuple[str, Mapping[str, Any]]],
) -> dict[str, Any]:
    """Merge metadata mappings; nested mappings merge, leaves must agree.

    Parameters
    ----------
    sources : sequence of (str, mapping)
        ``(label, metadata)`` pairs; the label names the source in error messages.

    Returns
    -------
    dict

    Raises
    ------
    MetadataProblem
        Listing every key whose values differ between sources.

    Examples
    --------
    >>> merge_metadata([("header", {"a": 1, "j": {"x": 1}}), ("sidecar", {"j": {"y": 2}})])
    {'a': 1, 'j': {'x': 1, 'y': 2}}
    """
    merged: dict[Any, Any] = {}
    origin: dict[tuple[Any, ...], str] = {}
    conflicts: list[str] = []

    def put(target: dict[Any, Any], src: Mapping[Any, Any], label: str, prefix: tuple) -> None:
        for key, value in src.items():
            keypath = (*prefix, key)
            if key not in target:
                target[key] = _copy(value)
                origin[keypath] = label
            elif isinstance(target[key], dict) and isinstance(value, Mapping):
                put(target[key], value, label, keypath)
            elif not _same(target[key], value):
                dotted = ".".join(str(k) for k in keypath)
                conflicts.append(
                    f"'{dotted}' is {target[key]!r} in {origin.get(keypath, 'an earlier source')}"
                    f" but {value!r} in {label}"
                )

    for label, meta in sources:
        put(merged, meta, label, ())
    if conflicts:
        raise MetadataProblem("conflicting metadata: " + "; ".join(conflicts))
    return merged


def _copy(value: Any) -> Any:
    if isinstance(value, Mapping):
        return {k: _copy(v) for k, v in value.items()}
    if isinstance(value, list):
        return [_copy(v) for v in value]
    return value


def _same(a: Any, b: Any) -> bool:
    if isinstance(a, float) and isinstance(b, float) and math.isnan(a) and math.isnan(b):
        return True
    return bool(a == b)


def _plain(value: Any, where: str) -> Any:
    """Check that metadata holds only YAML/JSON-representable plain values."""
    if isinstance(value, (np.bool_, np.integer, np.floating)):
        return value.item()  # numpy scalars are written (and read back) as Python scalars
    if value is None or isinstance(value, (bool, int, float, str)):
        return value
    if isinstance(value, (list, tuple)):
        return [_plain(v, f"{where}[{i}]") for i, v in enumerate(value)]
    if isinstance(value, Mapping):
        out = {}
        for k, v in value.items():
            joint_key = where == "metadata.joints" and isinstance(k, (int, np.integer))
            if not isinstance(k, str) and not joint_key:
                raise TypeError(
                    f"metadata key {k!r} in {where} is a {type(k).__name__}; keys must be "
                    "strings (only the joint numbers under 'joints' are integers)"
                )
            out[int(k) if joint_key else k] = _plain(v, f"{where}.{k}")
        return out
    raise TypeError(
        f"metadata value {where} = {value!r} is a {type(value).__name__}; only None, bool, int, "
        "float, str, lists and mappings of them can be written"
    )


def dump_header_block(meta: Mapping[str, Any]) -> str:
    """Render metadata as ``# `` prefixed YAML lines (ending with a newline, or ``''``).

    Examples
    --------
    >>> print(dump_header_block({"robot": "rpp", "joints": {1: {"gear_ratio": 100}}}), end="")
    # robot: rpp
    # joints:
    #   1:
    #     gear_ratio: 100
    """
    if not meta:
        return ""
    plain = _plain(dict(meta), "metadata")
    text = _dump_yaml(plain, default_flow_style=False)
    return "".join(f"# {line}\n" if line else "#\n" for line in text.rstrip("\n").split("\n"))


class _Dumper(yaml.SafeDumper):
    """``safe_dump`` without anchors/aliases, with YAML's other line breaks escaped."""

    def ignore_aliases(self, data: Any) -> bool:
        return True


# the strict loader reads 1e100 as a number (YAML 1.2): the dumper must quote such a string
_Dumper.add_implicit_resolver("tag:yaml.org,2002:float", EXPONENT_FLOAT, list("-+0123456789."))


def _represent_str(dumper: yaml.SafeDumper, data: str) -> yaml.Node:
    # U+0085, U+2028 and U+2029 are line breaks to YAML: unescaped they come back as spaces.
    if any(c in data for c in "\x85\u2028\u2029"):
        return dumper.represent_scalar("tag:yaml.org,2002:str", data, style='"')
    return dumper.represent_str(data)


_Dumper.add_representer(str, _represent_str)


def _dump_yaml(plain: Any, **kwargs: Any) -> str:
    return yaml.dump(plain, Dumper=_Dumper, sort_keys=False, allow_unicode=True, **kwargs)


def render_sidecar(meta: Mapping[str, Any], suffix: str) -> bytes:
    """The bytes of a ``.json`` or ``.yaml`` sidecar holding ``meta``."""
    plain = _plain(dict(meta), "metadata")
    if suffix == ".json":
        if "joints" in plain:
            plain["joints"] = {str(k): v for k, v in plain["joints"].items()}
        return (json.dumps(plain, indent=2, allow_nan=True) + "\n").encode("utf-8")
    return _dump_yaml(plain).encode("utf-8")


def dump_sidecar(meta: Mapping[str, Any], path: str | Path, *, overwrite: bool = False) -> None:
    """Write metadata to a ``.json`` or ``.yaml`` sidecar file (atomically)."""
    path = Path(path)
    atomic_write(path, render_sidecar(meta, path.suffix), overwrite=overwrite)
