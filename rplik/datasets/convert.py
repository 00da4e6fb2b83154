"""Turn the downloaded originals of :mod:`rplik.datasets.remote` into logs rplik reads.

Two steps, both pure functions of the verified downloads:

* :func:`authors_tables` -- the tables the column maps of :mod:`rplik.datasets.maps` read
  (``rplik identify --column-map``): the Panda's four one-number-per-line text files joined
  into ``panda_exciting_traj1.csv``, each KUKA ``data.mat`` (struct ``rec`` and the model
  feed-forward ``tau_ff_all``) written as ``kr300_traj_{A,B,C}.csv``. The text is the same,
  byte for byte, as the conversion the docs and tests were written against (its SHA-256 is
  checked by :func:`rplik.datasets.fetch`).
* :func:`schema_logs` -- those tables (and the TIAGo and TX40 files) read with their column
  map or reader, as DataFrames in rplik's schema (``t_s``, ``q1_rad``, ``tau1_Nm``, ...).

Nothing downloaded is evaluated or unpickled: the text files are split into numbers, the MAT
files are read by :func:`scipy.io.loadmat` for two named numeric variables only.
"""

from __future__ import annotations

import logging
import warnings
from collections.abc import Callable
from pathlib import Path
from typing import Any

from rplik.exceptions import DataFormatError, DataFormatWarning

__all__ = ["AUTHORS_TABLE_SHA256", "authors_tables", "schema_logs"]

_log = logging.getLogger(__name__)

#: SHA-256 of each table :func:`authors_tables` makes (the conversion the docs were written on).
AUTHORS_TABLE_SHA256 = {
    "franka_panda_gaz2019": {
        "panda_exciting_traj1.csv": "39914134fcd43bdb737141b1c88ee049fdaef7cf52724a5ba037e8ecd1eca50f",
    },
    "kuka_kr300_weigand2021": {
        "kr300_traj_A.csv": "e376ea6d8e9470a1bce14c527c4d5e573125cb99427572e10be042f7b583da9d",
        "kr300_traj_B.csv": "9fbfd36450cb1d915ba132153a0d4c0fb324259e23bd1c26713312fd8e73ca9a",
        "kr300_traj_C.csv": "1e2eef3e4d2bcff44982a355a6651a2d0af2aff7e6e90073dd5620e4f2c0e0d9",
    },
}

_PANDA_JOINTS = 7
_KUKA_FIELDS = (
    "act_pos_mot_deg",
    "act_vel_mot_deg_per_s",
    "act_pos_se_deg",
    "act_vel_se_deg_per_s",
    "act_torque_abs_nm",
    "act_torque_rel_nm",
    "ref_pos_deg",
    "ref_vel_simple_deg_per_s",
)


def _numbers(path: Path) -> list[str]:
    """The lines of a one-number-per-line file, each checked to be a finite number."""
    tokens = path.read_text(encoding="ascii").split()
    for i, tok in enumerate(tokens):
        try:
            float(tok)
        except ValueError:
            raise DataFormatError(f"{path}: item {i + 1} is {tok!r}, not a number.") from None
    return tokens


def _panda_table(folder: Path) -> str:
    """``t, q1..q7, dq1..dq7, tau1..tau7`` from the four ``original/exciting_traj_*.txt``."""
    t = _numbers(folder / "original" / "exciting_traj_time.txt")
    n, nj = len(t), _PANDA_JOINTS
    parts = []
    for name in ("positions", "velocity", "torques"):
        path = folder / "original" / f"exciting_traj_{name}.txt"
        vals = _numbers(path)
        if len(vals) != n * nj:
            raise DataFormatError(
                f"{path}: {len(vals)} numbers; the time file has {n} samples, so {n * nj} "
                f"({nj} joints, sample-major) were expected."
            )
        parts.append(vals)
    head = ["t"] + [f"{p}{j}" for p in ("q", "dq", "tau") for j in range(1, nj + 1)]
    rows = [
        ",".join([t[i], *(v for vals in parts for v in vals[i * nj : (i + 1) * nj])])
        for i in range(n)
    ]
    return "\n".join([",".join(head), *rows]) + "\n"


def _kuka_table(path: Path) -> str:
    """The 55-column table of one KUKA ``data.mat``: ``t``, ``rec``'s signals, ``tau_ff_nm``."""
    import numpy as np
    from scipy.io import loadmat

    try:
        mat = loadmat(path, variable_names=["rec", "tau_ff_all"])
        rec = mat["rec"][0, 0]
        cols = {"t": np.asarray(rec["time_cont"], dtype=float).reshape(-1)}
        for name in _KUKA_FIELDS:
            sig = np.asarray(rec[name], dtype=float)
            cols.update({f"{name}_{j + 1}": sig[j] for j in range(6)})
        ff = np.asarray(mat["tau_ff_all"], dtype=float)
        cols.update({f"tau_ff_nm_{j + 1}": ff[j] for j in range(6)})
        data = np.column_stack(list(cols.values()))
    except (KeyError, IndexError, ValueError, TypeError, NotImplementedError) as exc:
        raise DataFormatError(f"{path}: not the KR300 recording layout ({exc}).") from exc
    rows = [",".join(f"{v:.9g}" for v in row) for row in data]
    return "\n".join([",".join(cols), *rows]) + "\n"


def authors_tables(name: str, folder: str | Path) -> dict[str, str]:
    """The column-map tables of dataset ``name``, made from its downloads in ``folder``.

    Parameters
    ----------
    name : str
        A name of :data:`rplik.datasets.remote.REMOTE_DATASETS`.
    folder : str or pathlib.Path
        The dataset's cache folder, holding its verified downloads.

    Returns
    -------
    dict of str to str
        File name -> CSV text; empty when the downloads are already tables.

    Examples
    --------
    >>> authors_tables("daisy_robot_arm", ".")
    {}
    """
    root = Path(folder)
    if name == "franka_panda_gaz2019":
        return {"panda_exciting_traj1.csv": _panda_table(root)}
    if name == "kuka_kr300_weigand2021":
        return {
            f"kr300_traj_{run}.csv": _kuka_table(
                root / "original" / f"rec_2020-10-21_10s_FF_{run}_08ms.mat"
            )
            for run in "ABC"
        }
    return {}


def _quiet(load: Callable[[], Any]) -> Any:
    """``load()``, its data-format warnings sent to the log (they are known for these logs)."""
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", DataFormatWarning)
        df = load()
    for w in caught:
        _log.info("%s", w.message)
    return df


def schema_logs(name: str, folder: str | Path) -> dict[str, Any]:
    """The logs of dataset ``name`` as rplik-schema DataFrames (index ``t_s``).

    Parameters
    ----------
    name : str
        A name of :data:`rplik.datasets.remote.REMOTE_DATASETS`.
    folder : str or pathlib.Path
        The dataset's cache folder: the verified downloads and the tables of
        :func:`authors_tables`.

    Returns
    -------
    dict of str to pandas.DataFrame
        Log file name (``.csv``) -> frame. The Panda and KR300 runs through their column maps
        (SI units: rad, rad/s, N m), the TIAGo's three files joined through ``TIAGO_FIGAROH``,
        the TX40 through :func:`rplik.datasets.robot_maps.load_tx40_figaroh`; empty for the
        DaISy table, which is no joint log (read it with :func:`rplik.datasets.read_daisy`).
    """
    from rplik.datasets import maps
    from rplik.datasets.loader import load_encoder_log
    from rplik.datasets.robot_maps import load_tx40_figaroh

    root = Path(folder)
    if name == "franka_panda_gaz2019":
        src = root / "panda_exciting_traj1.csv"
        return {src.name: _quiet(lambda: load_encoder_log(src, column_map=maps.PANDA_GAZ2019))}
    if name == "kuka_kr300_weigand2021":
        return {
            f"kr300_traj_{run}.csv": _quiet(
                lambda run=run: load_encoder_log(
                    root / f"kr300_traj_{run}.csv", column_map=maps.KUKA_KR300_WEIGAND2021
                )
            )
            for run in "ABC"
        }
    if name == "figaroh_tiago_tx40":
        tiago = [root / "tiago" / f"tiago_{k}.csv" for k in ("position", "velocity", "effort")]
        return {
            "tiago.csv": _quiet(lambda: load_encoder_log(tiago, column_map=maps.TIAGO_FIGAROH)),
            "staubli_tx40.csv": load_tx40_figaroh(root / "staubli_tx40"),
        }
    return {}
