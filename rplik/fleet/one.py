"""Identify one log and return a flat record: the unit of work of a fleet run."""

from __future__ import annotations

import warnings
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any

import numpy as np

from rplik.exceptions import ParameterError
from rplik.fleet.models import ModelSpec, flat_result, parse_model

__all__ = ["Validate", "identify_log"]

#: A ``validate=`` argument: None, a hold-out fraction, or the validation log of each log.
Validate = float | Mapping[str, str] | Callable[[str], Any] | None

#: Leading columns of every record, in this order.
META_COLUMNS: tuple[str, ...] = (
    "index",
    "log",
    "file",
    "status",
    "error_type",
    "error",
    "warnings",
    "model",
    "method",
)


def check_validate(validate: Validate, owner: str) -> Validate:
    """Refuse a ``validate=`` argument that is none of the accepted forms."""
    if validate is None or callable(validate) or isinstance(validate, Mapping):
        return validate
    if isinstance(validate, (float, int)) and not isinstance(validate, bool):
        if 0.0 < float(validate) < 1.0:
            return float(validate)
    raise ParameterError(
        f"The 'validate' parameter of {owner} must be None, a hold-out fraction in (0, 1), a "
        f"mapping log -> validation log or a callable. Got {validate!r} instead."
    )


def _load(path: str | Path, column_map: Any) -> tuple[Any, list[str]]:
    from rplik.datasets import load_encoder_log

    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        df = load_encoder_log(path, column_map=column_map)
    return df, [str(w.message) for w in caught]


def _window(df: Any, window: float | None) -> Any:
    if window is None:
        return df
    t = np.asarray(df.index, dtype=float)
    return df[t < t[0] + float(window)]


def _validation_path(validate: Validate, path: str) -> str | None:
    if validate is None or isinstance(validate, float):
        return None
    if isinstance(validate, Mapping):
        v = validate.get(path, validate.get(Path(path).name))
        return None if v is None else str(v)
    v = validate(path)  # type: ignore[operator]
    return None if v is None else str(v)


def _identify(
    spec: ModelSpec,
    path: str,
    method: str,
    validate: Validate,
    options: Mapping[str, Any],
    column_map: Any,
    notes: list[str],
) -> dict[str, Any]:
    df, caught = _load(path, column_map)
    notes.extend(caught)
    df = _window(df, options.get("window"))
    if spec.fit is not None:
        if validate is not None:
            raise ParameterError(
                "identify_many: validate= needs a named model; a callable model validates "
                "itself (return the validation errors in its mapping)."
            )
        res = spec.fit(df, method=method, **options)
        if isinstance(res, Mapping):
            return {str(k): v for k, v in res.items()}
        return flat_result(res)
    if spec.is_robot:
        return _identify_robot(spec, df, path, method, validate, options, column_map, notes)
    sig = spec.signals(df, options)
    val_sig = None
    if isinstance(validate, float):
        n = sig[0].shape[0]
        cut = round(n * (1.0 - validate))
        val_sig = tuple(a[cut:] for a in sig[:5])
        sig = (*tuple(a[:cut] for a in sig[:5]), sig[5])
    else:
        vpath = _validation_path(validate, path)
        if vpath is not None:
            vdf, caught = _load(vpath, column_map)
            notes.extend(f"{Path(vpath).name}: {m}" for m in caught)
            val_sig = spec.signals(vdf, options)[:5]
    res = spec.identify(sig, method, options)
    out = flat_result(res)
    if val_sig is not None:
        val = res.validate(*val_sig[1:5])
        for lab, err in zip(res.model.joint_labels, val.rel_error, strict=True):
            out[f"val_rel_error_{lab}"] = float(err)
    return out


def _identify_robot(
    spec: ModelSpec,
    df: Any,
    path: str,
    method: str,
    validate: Validate,
    options: Mapping[str, Any],
    column_map: Any,
    notes: list[str],
) -> dict[str, Any]:
    from rplik.identification import validate_robot

    vdf = None
    if isinstance(validate, float):
        cut = round(len(df) * (1.0 - validate))
        df, vdf = df.iloc[:cut], df.iloc[cut:]
    else:
        vpath = _validation_path(validate, path)
        if vpath is not None:
            vdf, caught = _load(vpath, column_map)
            notes.extend(f"{Path(vpath).name}: {m}" for m in caught)
    res = spec.identify(spec.signals(df, options), method, options)
    out = flat_result(res)
    if vdf is not None:
        val = validate_robot(res, spec.signals(vdf, options)[0])
        for lab, err in zip(res.model.joint_labels, val.rel_error, strict=True):
            out[f"val_rel_error_{lab}"] = float(err)
    return out


def identify_log(
    path: str | Path,
    *,
    model: str | Callable[..., Any] | ModelSpec = "rpp",
    method: str = "ls",
    validate: Validate = None,
    column_map: Any = None,
    index: int = 0,
    **options: Any,
) -> dict[str, Any]:
    """Identify one log file; every failure becomes the record's error, never an exception.

    Parameters
    ----------
    path : str or Path
        The encoder log (read with :func:`rplik.datasets.load_encoder_log`).
    model : str or callable, default "rpp"
        See :func:`rplik.fleet.parse_model`.
    method : {"ls", "rls", "rlspso", "rls-sqrt"}, default "ls"
        Estimator.
    validate : float, mapping or callable, optional
        A fraction in (0, 1): identify on the first part of the log, validate on the last
        fraction. A mapping or callable: the validation log of each log (by path or file name).
    column_map : optional
        Passed to :func:`rplik.datasets.load_encoder_log`.
    index : int, default 0
        Position of the log in its fleet (kept in the record, used to sort).
    **options
        Options of the identification (``velocity_threshold``, ``lam``, ``P0``, ``pso``,
        ``seed``, ``offsets``/``offset``, ``weighting``, ``gravity``, ``joint``) and of the
        signals: ``cutoff_hz`` (Hz), ``window`` (s from the log's start).

    Returns
    -------
    dict
        ``index, log, file, status ("ok" or "error"), error_type, error, warnings, model,
        method``, then the estimates, ``<name>_std``, ``condition_number``,
        ``condition_number_scaled``, ``sigma2``, ``n_rows``, ``rel_error_<joint>`` and with
        ``validate`` ``val_rel_error_<joint>`` (dimensionless).

    Examples
    --------
    >>> rec = identify_log("no/such/log.csv")
    >>> rec["status"], rec["file"], rec["error_type"]
    ('error', 'log.csv', 'DataFormatError')
    """
    path = str(path)
    spec = parse_model(model, "identify_log")
    notes: list[str] = []
    rec: dict[str, Any] = {
        "index": int(index),
        "log": path,
        "file": Path(path).name,
        "status": "ok",
        "error_type": "",
        "error": "",
        "warnings": "",
        "model": spec.name,
        "method": method,
    }
    try:
        spec.check_options(options, "identify_log")
        validate = check_validate(validate, "identify_log")
        rec.update(_identify(spec, path, method, validate, options, column_map, notes))
    except Exception as exc:  # a failing log is a row, never the end of the run
        rec["status"] = "error"
        rec["error_type"] = type(exc).__name__
        rec["error"] = str(exc)
    rec["warnings"] = " | ".join(notes)
    return rec
