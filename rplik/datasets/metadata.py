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
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import yaml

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
        meta = yaml.safe_load("\n".join(body))
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f"{path}, line {mark.line + 1}" if mark is not None else f"{path}, header"
        problem = getattr(exc, "problem", None) or str(exc).splitlines()[0]
        raise MetadataProblem(f"{where}: header block is not valid YAML: {problem}") from None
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
    return [f for f in found if f.is_file()]


def read_sidecar(path: str | Path) -> dict[str, Any]:
    """Read a sidecar metadata file (YAML with ``safe_load`` or JSON).

    Raises
    ------
    MetadataProblem
        If it cannot be parsed or is not a mapping; the message names the file and line.
    """
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise MetadataProblem(f"{path}: cannot read sidecar: {exc}") from None
    if path.suffix == ".json":
        try:
            meta = json.loads(text)
        except json.JSONDecodeError as exc:
            raise MetadataProblem(
                f"{path}, line {exc.lineno}, column {exc.colno}: invalid JSON: {exc.msg}"
            ) from None
    else:
        try:
            meta = yaml.safe_load(text)
        except yaml.YAMLError as exc:
            mark = getattr(exc, "problem_mark", None)
            where = f"{path}, line {mark.line + 1}" if mark is not None else str(path)
            problem = getattr(exc, "problem", None) or str(exc).splitlines()[0]
            raise MetadataProblem(f"{where}: invalid YAML: {problem}") from None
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
    if value is None or isinstance(value, (bool, int, float, str)):
        return value
    if isinstance(value, (list, tuple)):
        return [_plain(v, f"{where}[{i}]") for i, v in enumerate(value)]
    if isinstance(value, Mapping):
        return {k: _plain(v, f"{where}.{k}") for k, v in value.items()}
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
    text = yaml.safe_dump(plain, sort_keys=False, default_flow_style=False, allow_unicode=True)
    return "".join(f"# {line}\n" if line else "#\n" for line in text.splitlines())


def dump_sidecar(meta: Mapping[str, Any], path: str | Path) -> None:
    """Write metadata to a ``.json`` or ``.yaml`` sidecar file."""
    path = Path(path)
    plain = _plain(dict(meta), "metadata")
    if path.suffix == ".json":
        if "joints" in plain:
            plain["joints"] = {str(k): v for k, v in plain["joints"].items()}
        path.write_text(json.dumps(plain, indent=2, allow_nan=True) + "\n", encoding="utf-8")
    else:
        path.write_text(
            yaml.safe_dump(plain, sort_keys=False, allow_unicode=True), encoding="utf-8"
        )
