"""Readers for whole-robot logs that the column maps of :mod:`rplik.datasets.maps` cannot express.

* :func:`load_tx40_figaroh` -- the Stäubli TX40 motor-side logs of the FIGAROH examples: two
  header-only CSV files without a time column (``pos_read_data.csv``, motor encoder positions
  in rad; ``curr_data.csv``, the motor current signal) and ``TX40_config.yaml`` with the
  sampling interval, the reduction ratios, the coupled wrist and the authors' prior friction and
  actuator inertia. Pure I/O: the joint positions follow from ``q = R^-1 q_m`` and the joint
  offsets of the README (``q2 -= pi/2``, ``q3 += pi/2``); nothing is filtered.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from rplik.exceptions import DataFormatError

__all__ = ["TX40_JOINT_OFFSETS", "load_tx40_figaroh", "tx40_reduction"]

#: Added to the converted joint positions (rad): the README's ``q2 -= pi/2``, ``q3 += pi/2``.
TX40_JOINT_OFFSETS = (0.0, -np.pi / 2, np.pi / 2, 0.0, 0.0, 0.0)


def tx40_reduction(ratios: Any) -> np.ndarray:
    """``R`` with ``q_m = R q``: ``diag(N)`` and the coupled wrist ``R[5, 4] = N6``.

    Examples
    --------
    >>> tx40_reduction([32, 32, 45, -48, 45, 32])[5].tolist()
    [0.0, 0.0, 0.0, 0.0, 32.0, 32.0]
    """
    n = np.asarray(ratios, dtype=float)
    if n.shape != (6,):
        raise DataFormatError(f"The TX40 needs six reduction ratios. Got {n.tolist()}.")
    red = np.diag(n)
    red[5, 4] = n[5]
    return red


def load_tx40_figaroh(folder: str | Path) -> Any:
    """The TX40 logs of ``folder`` as an encoder-log DataFrame (index ``t_s``).

    Parameters
    ----------
    folder : str or pathlib.Path
        The folder with ``pos_read_data.csv``, ``curr_data.csv`` and ``TX40_config.yaml``.

    Returns
    -------
    pandas.DataFrame
        ``qm{j}_rad`` (motor encoders), ``q{j}_rad`` (joints, ``R^-1 q_m`` + offsets) and
        ``i{j}_A`` (the current signal as logged; FIGAROH reads it as motor currents, its
        scale is not documented). ``attrs["robot_params"]`` holds the YAML's identification
        parameters (``fv``, ``fs``, ``Ia``, ``offset``, ``Iam6``, ``fvm6``, ``fsm6``,
        ``reduction_ratio``), ``attrs["reduction"]`` the matrix ``R``.

    Raises
    ------
    DataFormatError
        If a file is missing, malformed, or the two CSV files differ in length.
    """
    import pandas as pd
    import yaml

    root = Path(folder)
    paths = {k: root / f for k, f in (("pos", "pos_read_data.csv"), ("cur", "curr_data.csv"))}
    cfg_path = root / "TX40_config.yaml"
    for p in [*paths.values(), cfg_path]:
        if not p.is_file():
            raise DataFormatError(f"The TX40 log folder {str(root)!r} has no {p.name}.")
    try:
        cfg = yaml.safe_load(cfg_path.read_text(encoding="utf-8"))
        ident = cfg["identification"]
        params = dict(ident["robot_params"][0])
        ts = float(ident["processing_params"][0]["ts"])
    except (yaml.YAMLError, KeyError, IndexError, TypeError, ValueError) as exc:
        raise DataFormatError(f"{cfg_path}: no identification.robot_params/ts ({exc}).") from exc
    frames = {}
    for key, p in paths.items():
        df = pd.read_csv(p)
        want = [f"Joint_{j}" for j in range(1, 7)]
        if list(df.columns) != want:
            raise DataFormatError(f"{p}: expected the columns {want}, got {list(df.columns)}.")
        frames[key] = df.to_numpy(float)
    if len(frames["pos"]) != len(frames["cur"]):
        raise DataFormatError(
            f"{paths['pos'].name} has {len(frames['pos'])} rows, {paths['cur'].name} "
            f"{len(frames['cur'])}: they must be sampled together."
        )
    red = tx40_reduction(params["reduction_ratio"])
    qm = frames["pos"]
    q = np.linalg.solve(red, qm.T).T + np.asarray(TX40_JOINT_OFFSETS)
    data = {f"qm{j + 1}_rad": qm[:, j] for j in range(6)}
    data.update({f"q{j + 1}_rad": q[:, j] for j in range(6)})
    data.update({f"i{j + 1}_A": frames["cur"][:, j] for j in range(6)})
    t = ts * np.arange(len(qm))
    out = pd.DataFrame(data, index=pd.Index(t, name="t_s"))
    out.attrs["robot"] = "Staubli TX40"
    out.attrs["source"] = "FIGAROH examples (Nguyen et al., Humanoids 2023)"
    out.attrs["robot_params"] = params
    out.attrs["reduction"] = red.tolist()
    return out
