"""Robot models named on the command line: ``urdf:FILE`` or ``dh:FILE.yaml``.

* ``urdf:FILE`` -- a URDF file or an example-robot-data name (``urdf:panda``);
  ``urdf:FILE?lock=J1,J2`` freezes joints at 0 (the Panda's fingers); ``&inertia=warn`` (or
  ``?inertia=warn``) accepts a moving link whose nominal inertia is physically impossible, with
  a warning, where the work does not use it.
* ``dh:FILE.yaml`` -- a DH table in YAML (read by :func:`rplik._strict.strict_yaml`: a safe
  loader without aliases or duplicate keys, from a regular file of bounded size)::

      convention: modified        # or standard
      gravity: 9.81               # m/s², along -z of the base (optional)
      friction: [viscous, coulomb, offset]   # optional (this is the default)
      reduction: [[...], ...]     # optional, q_m = R q
      joints:                     # one row per joint; type R, P or F (a fixed tool row)
        - {a: 0, alpha: 0, d: 0.333, theta: 0, type: R, name: q1, qlim: [-2.9, 2.9]}
        - ...
      links:                      # optional: mass (kg), com (m), inertia (3x3, kg m²) per joint

Errors name the file and the key.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from rplik.exceptions import DataFormatError, ParameterError

__all__ = ["is_robot_spec", "load_model_spec"]

_DH_KEYS = {"convention", "gravity", "friction", "reduction", "joints", "links", "base", "name"}


def is_robot_spec(text: str) -> bool:
    """True for ``urdf:...`` and ``dh:...`` model names."""
    return text.startswith(("urdf:", "dh:"))


def load_model_spec(text: str, *, inertia: str = "error") -> Any:
    """The :class:`SerialManipulator` a ``urdf:`` or ``dh:`` spec names.

    ``inertia`` is what a physically impossible nominal inertia of a moving URDF link is by
    default (``"error"``; ``"warn"`` for work that does not use the inertials, such as
    geometric calibration); an ``inertia=`` option in ``text`` overrides it.

    Raises
    ------
    DataFormatError
        If the file is missing or malformed (the message names it and the key).
    ParameterError
        If the spec has neither prefix.
    """
    from rplik.robots.model import SerialManipulator

    if text.startswith("urdf:"):
        body = text[len("urdf:") :]
        path, _, query = body.partition("?")
        locked: dict[str, float] = {}
        for option in query.split("&") if query else []:
            key, _, value = option.partition("=")
            if key == "lock" and value:
                locked = {name: 0.0 for name in value.split(",") if name}
            elif key == "inertia" and value in ("error", "warn"):
                inertia = value
            else:
                raise ParameterError(
                    f"Unknown option {option!r} in {text!r}; the options are ?lock=J1,J2 and "
                    "&inertia=warn (accept impossible nominal inertias with a warning)."
                )
        return SerialManipulator.from_urdf(path, locked_joints=locked or None, inertia=inertia)
    if text.startswith("dh:"):
        return _from_yaml(Path(text[len("dh:") :]))
    raise ParameterError(f"A robot model is 'urdf:FILE' or 'dh:FILE.yaml'. Got {text!r}.")


def _from_yaml(path: Path) -> Any:
    from rplik._strict import StrictInputError, strict_yaml
    from rplik.robots.checks import read_model_text
    from rplik.robots.model import SerialManipulator

    text = read_model_text(path, "DH model file")
    try:
        spec = strict_yaml(text, str(path))
    except StrictInputError as exc:
        raise DataFormatError(f"The DH model file {exc}") from None
    if not isinstance(spec, dict) or not isinstance(spec.get("joints"), list):
        raise DataFormatError(
            f"The DH model file {str(path)!r} needs a 'joints' list (one row per joint)."
        )
    unknown = set(spec) - _DH_KEYS
    if unknown:
        raise DataFormatError(
            f"The DH model file {str(path)!r} has unknown keys {sorted(unknown)}; "
            f"allowed: {sorted(_DH_KEYS)}."
        )
    kwargs: dict[str, Any] = {"name": str(spec.get("name", path.stem))}
    for key in ("friction", "reduction"):
        if key in spec:
            kwargs[key] = spec[key]
    try:
        return SerialManipulator.from_dh(
            spec["joints"],
            str(spec.get("convention", "standard")),
            links=spec.get("links"),
            base=spec.get("base"),
            g=float(spec.get("gravity", 9.81)),
            **kwargs,
        )
    except (ParameterError, TypeError, ValueError) as exc:
        raise DataFormatError(f"In the DH model file {str(path)!r}: {exc}") from exc
