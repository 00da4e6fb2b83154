"""What "identify one log" means: the ``model=`` spec and the per-log identification.

A model spec is one of

* ``"rpp"`` -- the RPP arm (:func:`rplik.identification.identify_rpp`);
* ``"revolute-axis"`` / ``"prismatic-axis"`` -- one joint
  (:func:`rplik.identification.identify_axis`; options ``joint``, ``gravity``);
* ``"urdf:FILE[?lock=J1,J2]"`` / ``"dh:FILE.yaml"`` -- any serial robot
  (:func:`rplik.identification.identify_robot`; options ``cutoff_hz`` (default 10 Hz),
  ``decimate``, ``order``, ``dt_s``; needs ``rplik[robots]``). Each worker process loads the
  model once and keeps it for the logs that follow;
* a callable ``model(df, *, method, **options)`` taking the loaded log (a DataFrame from
  :func:`rplik.datasets.load_encoder_log`) and returning an
  :class:`~rplik.identification.IdentificationResult` or a flat mapping of numbers. With
  Dask worker processes it must be importable by the workers (a module-level function).

The names are those of ``rplik identify --model``.
"""

from __future__ import annotations

import functools
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from rplik.exceptions import ParameterError

__all__ = ["MODELS", "ModelSpec", "parse_model"]

#: The model names understood as strings (those of ``rplik identify --model``).
MODELS: tuple[str, ...] = ("rpp", "revolute-axis", "prismatic-axis")

#: Options passed on to the identification functions, by model.
_OPTIONS = {
    "rpp": {"offsets", "velocity_threshold", "lam", "P0", "pso", "seed", "weighting", "arm"},
    "axis": {"offset", "velocity_threshold", "lam", "P0", "pso", "seed", "gravity", "g"},
    "robot": {"velocity_threshold", "lam", "P0", "pso", "seed", "weighting", "decimate", "order",
              "dt_s"},
}  # fmt: skip
#: Options used to build the signals (not passed to the identification).
_SIGNAL_OPTIONS = {"cutoff_hz", "joint", "window"}


@dataclass(frozen=True)
class ModelSpec:
    """A parsed ``model=`` spec.

    Attributes
    ----------
    name : str
        ``"rpp"``, ``"revolute-axis"``, ``"prismatic-axis"`` or the callable's name.
    fit : callable or None
        The user's callable, or None for a named model.

    Examples
    --------
    >>> ModelSpec("revolute-axis").kind, ModelSpec("rpp").kind
    ('revolute', None)
    """

    name: str
    fit: Callable[..., Any] | None = None

    @property
    def is_robot(self) -> bool:
        """Whether the spec names a whole robot (``urdf:`` / ``dh:``)."""
        return self.fit is None and self.name.startswith(("urdf:", "dh:"))

    @property
    def kind(self) -> str | None:
        """``"prismatic"`` / ``"revolute"`` for an axis model, else None."""
        return self.name.split("-")[0] if self.name.endswith("-axis") else None

    def check_options(self, options: Mapping[str, Any], owner: str) -> None:
        """Refuse options the model does not take (named models only)."""
        if self.fit is not None:
            return
        group = "robot" if self.is_robot else "rpp" if self.kind is None else "axis"
        allowed = _OPTIONS[group] | {"cutoff_hz", "window"}
        if self.kind is not None:
            allowed = allowed | {"joint"}
        unknown = sorted(set(options) - allowed)
        if unknown:
            raise ParameterError(
                f"{owner}: model {self.name!r} takes no option(s) {unknown}; it takes "
                f"{sorted(allowed)}."
            )

    def signals(self, df: Any, options: Mapping[str, Any]) -> tuple[Any, ...]:
        """``t, q, qd, qdd, tau, notes`` of the log for a named model."""
        from rplik.identification import axis_signals, rpp_signals

        cutoff = options.get("cutoff_hz")
        if self.is_robot:
            from rplik.identification.robot_log import log_from_frame

            source = df.attrs.get("rplik", {}).get("source")
            robot = _robot(self.name)
            return (
                log_from_frame(df, robot.n_joints, source=source, joint_kinds=robot.joint_kinds),
            )
        if self.kind is None:
            return rpp_signals(df, cutoff_hz=cutoff)
        return axis_signals(df, int(options.get("joint", 1)), self.kind, cutoff_hz=cutoff)

    def identify(self, sig: tuple[Any, ...], method: str, options: Mapping[str, Any]) -> Any:
        """Identify a named model on signals ``sig``."""
        from rplik.identification import identify_axis, identify_rpp

        kw = {k: v for k, v in options.items() if k not in _SIGNAL_OPTIONS}
        if self.is_robot:
            from rplik.identification import identify_robot

            cutoff = options.get("cutoff_hz", 10.0)
            return identify_robot(_robot(self.name), sig[0], method=method, cutoff_hz=cutoff, **kw)
        _, q, qd, qdd, tau, _ = sig
        if self.kind is None:
            return identify_rpp(q, qd, qdd, tau, method=method, **kw)
        return identify_axis(q, qd, qdd, tau, kind=self.kind, method=method, **kw)


@functools.lru_cache(maxsize=4)
def _robot(spec: str) -> Any:
    """The robot of a ``urdf:``/``dh:`` spec, loaded once per process."""
    from rplik.robots.spec import load_model_spec

    return load_model_spec(spec)


def parse_model(
    model: str | Callable[..., Any] | ModelSpec, owner: str = "identify_many"
) -> ModelSpec:
    """Check a ``model=`` argument.

    Parameters
    ----------
    model : str or callable
        See the module notes.
    owner : str
        Name used in error messages.

    Returns
    -------
    ModelSpec

    Examples
    --------
    >>> parse_model("revolute-axis").kind
    'revolute'
    >>> parse_model("scara")
    Traceback (most recent call last):
    ...
    rplik.exceptions.ParameterError: The 'model' parameter of identify_many must be one of ['rpp', 'revolute-axis', 'prismatic-axis'], 'urdf:FILE', 'dh:FILE.yaml' or a callable. Got 'scara' instead.
    """
    if isinstance(model, ModelSpec):
        return model
    if callable(model):
        return ModelSpec(getattr(model, "__name__", type(model).__name__), model)
    if isinstance(model, str) and (model in MODELS or model.startswith(("urdf:", "dh:"))):
        return ModelSpec(model)
    raise ParameterError(
        f"The 'model' parameter of {owner} must be one of {list(MODELS)}, 'urdf:FILE', "
        f"'dh:FILE.yaml' or a callable. Got {model!r} instead."
    )


def flat_result(res: Any, prefix: str = "") -> dict[str, Any]:
    """The numbers of an :class:`~rplik.identification.IdentificationResult`, flat."""
    out: dict[str, Any] = {}
    for n, e, s in zip(res.names, res.estimate, res.std, strict=True):
        out[f"{prefix}{n}"] = float(e)
        out[f"{prefix}{n}_std"] = float(s)
    out["condition_number"] = float(res.condition_number)
    out["condition_number_scaled"] = float(res.condition_number_scaled)
    out["sigma2"] = float(res.sigma2)
    out["n_rows"] = int(res.n_rows)
    labels = res.model.joint_labels
    for lab, err in zip(labels, np.asarray(res.identification.rel_error), strict=True):
        out[f"rel_error_{lab}"] = float(err)
    return out
