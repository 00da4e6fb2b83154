"""Joint logs of a whole robot and the IDIM-LS preprocessing (filter, differentiate, decimate).

A :class:`RobotLog` holds time, joint positions, joint torques (and optionally logged
velocities) of one run, time first. :func:`idim_signals` turns it into the uniformly
sampled, low-passed positions and their derivatives that the inverse dynamic identification
model needs, and :func:`parallel_decimate` applies the same low-pass to the torques and to
every regressor column before keeping one sample in ``factor`` (Gautier's parallel
filtering: the model equation stays exact while the noise above the cut-off goes).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from rplik._validation import as_finite_array
from rplik.exceptions import DataFormatError, ParameterError, ShapeError
from rplik.preprocess.differentiation import central_difference, lowpass

__all__ = ["RobotLog", "idim_signals", "log_from_frame", "parallel_decimate"]


@dataclass(frozen=True, eq=False)
class RobotLog:
    """One recorded run of a robot, time first.

    Parameters
    ----------
    t : array_like, shape (n,)
        Time stamps, s, strictly increasing (not necessarily uniform).
    q : array_like, shape (n, nj)
        Joint positions, rad or m (link side).
    tau : array_like, shape (n, nj)
        Joint torques/forces, N·m or N (link side; convert motor-side torques first).
    qd, qdd : array_like, shape (n, nj), optional
        Logged (or exact, for a simulated log) joint velocities and accelerations. The IDIM
        recipe differentiates ``q``; with ``cutoff_hz=None`` they are used as they are.
    joint_names : sequence of str, optional
        Names of the joints in column order; when given they must equal the model's.
    source : str
        Where the log came from (file name), used in error messages.

    Examples
    --------
    >>> import numpy as np
    >>> t = np.arange(0.0, 2.0, 0.01)
    >>> log = RobotLog(t, np.sin(t)[:, None], np.cos(t)[:, None], source="demo")
    >>> first, second = log.halves()
    >>> log.n_joints, len(first.t), len(second.t)
    (1, 100, 100)
    """

    t: NDArray[np.float64]
    q: NDArray[np.float64]
    tau: NDArray[np.float64]
    qd: NDArray[np.float64] | None = None
    qdd: NDArray[np.float64] | None = None
    joint_names: tuple[str, ...] | None = None
    source: str = "<log>"

    def __post_init__(self) -> None:
        owner = f"RobotLog({self.source})"
        t = as_finite_array(self.t, "t", (None,), owner)
        q = as_finite_array(self.q, "q", (t.shape[0], None), owner)
        tau = as_finite_array(self.tau, "tau", q.shape, owner)
        if t.shape[0] < 3 or np.any(np.diff(t) <= 0):
            bad = int(np.argmax(np.diff(t) <= 0)) + 1 if t.shape[0] >= 3 else 0
            raise DataFormatError(
                f"The time stamps of {self.source} must increase strictly (sample {bad})."
            )
        object.__setattr__(self, "t", t)
        object.__setattr__(self, "q", q)
        object.__setattr__(self, "tau", tau)
        for name in ("qd", "qdd"):
            if getattr(self, name) is not None:
                value = as_finite_array(getattr(self, name), name, q.shape, owner)
                object.__setattr__(self, name, value)
        if self.joint_names is not None:
            names = tuple(str(n) for n in self.joint_names)
            if len(names) != q.shape[1]:
                raise ShapeError(
                    f"{self.source} names {len(names)} joints but has {q.shape[1]} columns."
                )
            object.__setattr__(self, "joint_names", names)

    @property
    def n_joints(self) -> int:
        """Number of joints."""
        return int(self.q.shape[1])

    def window(self, start: float, stop: float) -> RobotLog:
        """The samples with ``start <= t < stop`` (s) as a new log."""
        keep = (self.t >= start) & (self.t < stop)
        return RobotLog(
            self.t[keep],
            self.q[keep],
            self.tau[keep],
            None if self.qd is None else self.qd[keep],
            None if self.qdd is None else self.qdd[keep],
            self.joint_names,
            f"{self.source}[{start:g} s, {stop:g} s)",
        )

    def halves(self) -> tuple[RobotLog, RobotLog]:
        """First and second half in time (identify on one, validate on the other)."""
        mid = 0.5 * (self.t[0] + self.t[-1])
        return self.window(self.t[0], mid), self.window(mid, self.t[-1] + 1.0)

    def check_joints(self, names: Sequence[str]) -> None:
        """Raise a :class:`ShapeError` naming the mismatch when the log is not for ``names``."""
        names = tuple(names)
        if self.n_joints != len(names):
            raise ShapeError(
                f"{self.source} has {self.n_joints} joint columns but the model has "
                f"{len(names)} joints ({', '.join(names)})."
            )
        if self.joint_names is not None and self.joint_names != names:
            k = next(
                i for i, (a, b) in enumerate(zip(self.joint_names, names, strict=True)) if a != b
            )
            raise ShapeError(
                f"Column {k + 1} of {self.source} is joint {self.joint_names[k]!r}; the model's "
                f"joint {k + 1} is {names[k]!r}."
            )


def idim_signals(
    log: RobotLog,
    cutoff_hz: float | None,
    order: int = 4,
    dt_s: float | None = None,
) -> tuple[NDArray[np.float64], ...]:
    """Uniform, low-passed positions and their derivatives, and the torques on the same grid.

    Parameters
    ----------
    log : RobotLog
        The run.
    cutoff_hz : float or None
        Cut-off of the zero-phase Butterworth low-pass applied to ``q``, Hz. ``None``: use
        the log's own ``qd`` and ``qdd`` unfiltered (a simulated log with exact derivatives).
    order : int
        Butterworth order.
    dt_s : float, optional
        Sampling interval of the uniform grid, s. Default: the median interval of the log
        (irregular logs are linearly interpolated onto it).

    Returns
    -------
    t, q, qd, qdd, tau : numpy.ndarray
        ``(m,)`` and ``(m, nj)`` arrays on the uniform grid (``tau`` not filtered).
    """
    dt = float(np.median(np.diff(log.t))) if dt_s is None else float(dt_s)
    if cutoff_hz is None:
        if log.qd is None or log.qdd is None:
            raise ParameterError(
                f"{log.source} has no logged qd and qdd: give a cutoff_hz to differentiate q."
            )
        if not np.allclose(np.diff(log.t), dt, rtol=1e-6, atol=0):
            raise ParameterError(f"{log.source} is not uniformly sampled: give a cutoff_hz.")
        return log.t, log.q, log.qd, log.qdd, log.tau
    if not dt > 0:
        raise ParameterError(f"The sampling interval must be positive. Got {dt!r} s.")
    t = log.t[0] + dt * np.arange(int(np.floor((log.t[-1] - log.t[0]) / dt + 1e-9)) + 1)
    uniform = np.allclose(np.diff(log.t), dt, rtol=1e-6, atol=0) and len(t) == len(log.t)

    def grid(x: NDArray[np.float64]) -> NDArray[np.float64]:
        if uniform:
            return x
        return np.column_stack([np.interp(t, log.t, x[:, j]) for j in range(x.shape[1])])

    q_f = lowpass(grid(log.q), dt, cutoff_hz, order, edges="extrapolate")
    qd = central_difference(q_f, dt)
    return t, q_f, qd, central_difference(qd, dt), grid(log.tau)


def parallel_decimate(
    arrays: Sequence[ArrayLike], dt_s: float, factor: int, cutoff_hz: float | None, order: int = 4
) -> list[NDArray[np.float64]]:
    """Low-pass every array along time (zero phase) and keep one sample in ``factor``.

    With ``factor == 1`` nothing is filtered. The cut-off is ``min(cutoff_hz, 0.8 x the
    decimated Nyquist frequency)`` so the kept samples are free of aliasing.
    """
    if int(factor) != factor or factor < 1:
        raise ParameterError(f"The decimation factor must be a positive integer. Got {factor!r}.")
    factor = int(factor)
    if factor == 1:
        return [np.asarray(a, dtype=float) for a in arrays]
    fc = 0.8 * 0.5 / (dt_s * factor)
    fc = fc if cutoff_hz is None else min(float(cutoff_hz), fc)
    out = []
    for a in arrays:
        arr = np.asarray(a, dtype=float)
        flat = arr.reshape(arr.shape[0], -1)
        out.append(lowpass(flat, dt_s, fc, order)[::factor].reshape((-1, *arr.shape[1:])))
    return out


def log_from_frame(
    df: Any,
    n_joints: int,
    *,
    torque: str = "tau",
    reduction: ArrayLike | None = None,
    source: str | None = None,
    joint_kinds: Sequence[str] | None = None,
) -> RobotLog:
    """A :class:`RobotLog` from an encoder-log DataFrame (``rplik.datasets.load_encoder_log``).

    Parameters
    ----------
    df : pandas.DataFrame
        Index ``t_s``; columns ``q{j}_rad`` / ``q{j}_m`` and ``tau{j}_Nm`` / ``f{j}_N`` (or
        ``tau_m{j}_Nm`` with ``torque="tau_m"``), optionally ``qd{j}_rad_s``.
    n_joints : int
        Joints the model has; every one must have its columns.
    torque : {"tau", "tau_m"}
        Link-side torques, or motor-side torques converted with ``tau = reduction.T @ tau_m``.
    reduction : array_like, shape (nj, nj), optional
        Motor positions ``q_m = reduction @ q`` (needed for ``torque="tau_m"``).
    source : str, optional
        Name for messages (default: the frame's ``attrs["rplik"]["source"]`` or ``"<frame>"``).
    joint_kinds : sequence of {"R", "P"}, optional
        The model's joint types (:attr:`SerialManipulator.joint_kinds`): a revolute joint reads
        ``q{j}_rad``, a prismatic one ``q{j}_m``, and a column in the other unit is refused.

    Returns
    -------
    RobotLog
        Time [s], positions, torques (and velocities when logged), time-first arrays.

    Raises
    ------
    DataFormatError
        If a column is missing, or in the unit of the other joint type; the message names it.

    Examples
    --------
    >>> import pandas as pd
    >>> df = pd.DataFrame({"q1_rad": [0.0, 0.1, 0.2], "tau1_Nm": [1.0, 1.5, 2.0]},
    ...                   index=pd.Index([0.0, 0.01, 0.02], name="t_s"))
    >>> log_from_frame(df, 1).q.shape
    (3, 1)
    """
    src = source or str(df.attrs.get("rplik", {}).get("path", "<frame>"))
    cols = set(df.columns)

    def pick(options: Sequence[str], j: int) -> str:
        for pattern in options:
            name = pattern.format(j=j)
            if name in cols:
                return name
        raise DataFormatError(
            f"{src} has no column {' or '.join(p.format(j=j) for p in options)} for joint {j} "
            f"of the model's {n_joints}."
        )

    joints = range(1, n_joints + 1)
    if joint_kinds is not None:
        for j, kind in zip(joints, joint_kinds, strict=True):
            want, other = ("rad", "m") if kind == "R" else ("m", "rad")
            if f"q{j}_{want}" not in cols and f"q{j}_{other}" in cols:
                raise DataFormatError(
                    f"{src}: joint {j} of the model is {'revolute' if kind == 'R' else 'prismatic'}"
                    f" but the log gives q{j}_{other}, a {'length' if other == 'm' else 'angle'}; "
                    "check the model or the log's columns"
                )
    q = np.column_stack([df[pick(["q{j}_rad", "q{j}_m"], j)].to_numpy(float) for j in joints])
    if torque == "tau":
        tau = np.column_stack(
            [df[pick(["tau{j}_Nm", "f{j}_N"], j)].to_numpy(float) for j in joints]
        )
    elif torque == "tau_m":
        if reduction is None:
            raise ParameterError("torque='tau_m' needs the 'reduction' matrix (q_m = R q).")
        red = np.asarray(reduction, dtype=float)
        tau_m = np.column_stack([df[pick(["tau_m{j}_Nm"], j)].to_numpy(float) for j in joints])
        tau = tau_m @ red
    else:
        raise ParameterError(f"The 'torque' parameter must be 'tau' or 'tau_m'. Got {torque!r}.")
    if f"q{n_joints + 1}_rad" in cols or f"q{n_joints + 1}_m" in cols:
        raise DataFormatError(
            f"{src} has a column q{n_joints + 1}_rad but the model has {n_joints} joints."
        )
    qd = None
    if all(f"qd{j}_rad_s" in cols for j in joints):
        qd = np.column_stack([df[f"qd{j}_rad_s"].to_numpy(float) for j in joints])
    t = np.asarray(df.index.to_numpy(), dtype=float) if "t_s" not in cols else df["t_s"].to_numpy()
    return RobotLog(t, q, tau, qd, None, None, src)
