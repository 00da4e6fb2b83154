"""Commissioning logs: what each test must contain, read and checked before anything is fitted.

A commissioning log is an encoder log (:mod:`rplik.datasets`) of one test with the phase
voltages and currents of the motor (``ua1_V, ub1_V, uc1_V, ia1_A, ib1_A, ic1_A``), its encoder
angle ``qm1_rad`` and speed ``w1_rad_s``, and in its metadata the test's name
(``commissioning_test``), its schedule (``segments``) and the motor's ``nameplate``.

Every problem is a :class:`~rplik.exceptions.CommissioningError` that names the test and the
signal: a missing column, a schedule window outside the log, a current beyond the motor's
rating (:data:`~rplik.commissioning.nameplate.OVERLOAD_FACTOR` times its rated peak).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
from numpy.typing import NDArray

from rplik.commissioning.nameplate import OVERLOAD_FACTOR, Nameplate
from rplik.commissioning.procedures import TEST_NAMES
from rplik.commissioning.sensors import clarke
from rplik.datasets import load_encoder_log
from rplik.exceptions import CommissioningError, DataFormatError

__all__ = ["REQUIRED_SIGNALS", "TestLog", "check_log", "read_test_logs"]

_PHASES = ("ua1_V", "ub1_V", "uc1_V", "ia1_A", "ib1_A", "ic1_A")

#: The columns each test's identification reads.
REQUIRED_SIGNALS: dict[str, tuple[str, ...]] = {
    "dc_injection": _PHASES,
    "standstill_ac": _PHASES,
    "no_load": (*_PHASES, "qm1_rad"),
    "speed_steps": (*_PHASES, "qm1_rad"),
    "coast_down": ("qm1_rad",),
}

_WHAT = {
    "ua1_V": "the phase-a voltage",
    "ub1_V": "the phase-b voltage",
    "uc1_V": "the phase-c voltage",
    "ia1_A": "the phase-a current",
    "ib1_A": "the phase-b current",
    "ic1_A": "the phase-c current",
    "qm1_rad": "the encoder angle",
    "w1_rad_s": "the speed",
}


@dataclass(frozen=True)
class TestLog:
    """One checked commissioning log.

    Attributes
    ----------
    test : str
        The test's name (one of :data:`~rplik.commissioning.procedures.TEST_NAMES`).
    source : str
        Where it came from (a file name, or ``"<memory>"``).
    t : numpy.ndarray, shape (n,)
        Sample times, s.
    signals : dict of str to numpy.ndarray
        The log's columns.
    segments : list of dict
        The test's schedule (times in s).
    nameplate : Nameplate
        The motor's nameplate.
    metadata : dict
        The log's whole metadata.

    Examples
    --------
    >>> from rplik.commissioning import DcInjection, motor_under_test, run_test
    >>> log = check_log(run_test(DcInjection(hold_s=0.2), motor_under_test("Imc112M04"), seed=0))
    >>> log.test, len(log.segments)
    ('dc_injection', 2)
    """

    __test__ = False  # not a pytest test class

    test: str
    source: str
    t: NDArray[np.float64]
    signals: dict[str, NDArray[np.float64]]
    segments: list[dict[str, float]]
    nameplate: Nameplate
    metadata: dict[str, Any] = field(repr=False)

    def alpha_beta(self, quantity: str) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """The stationary-frame components of ``"u"`` (voltage, V) or ``"i"`` (current, A)."""
        a, b, c = (self.signals[f"{quantity}{p}1_{'V' if quantity == 'u' else 'A'}"] for p in "abc")
        return clarke(a, b, c)

    def window(self, start: float, end: float, signal: str, what: str) -> NDArray[np.bool_]:
        """Samples with ``start <= t <= end``; an error naming ``signal`` if there are too few.

        Parameters
        ----------
        start, end : float
            The window, s.
        signal : str
            The column the window is read from (named in the error).
        what : str
            What the window is for (named in the error).
        """
        mask = (self.t >= start) & (self.t <= end)
        if mask.sum() < 20 or end > self.t[-1] + 0.5 * _dt(self.t):
            raise CommissioningError(
                f"test {self.test!r} ({self.source}): the log of {signal!r} ends at "
                f"{self.t[-1]:.6g} s, before the window {start:.6g}-{end:.6g} s {what}; "
                "the test is too short (record the whole schedule).",
                test=self.test,
                signal=signal,
            )
        return mask


def _dt(t: NDArray[np.float64]) -> float:
    return float((t[-1] - t[0]) / max(t.size - 1, 1))


def _fail(test: str, source: str, signal: str, message: str) -> CommissioningError:
    return CommissioningError(f"test {test!r} ({source}): {message}", test=test, signal=signal)


def check_log(df: pd.DataFrame, test: str | None = None, source: str = "<memory>") -> TestLog:
    """Check one commissioning log and return it ready for the identification.

    Parameters
    ----------
    df : pandas.DataFrame
        A log as :func:`~rplik.commissioning.run_test` returns it or
        :func:`rplik.datasets.load_encoder_log` reads it (index ``t_s``, metadata in ``attrs``).
    test : str, optional
        The test it must be (default: the one its metadata names).
    source : str, optional
        Where it came from, for the messages.

    Returns
    -------
    TestLog

    Raises
    ------
    CommissioningError
        If the metadata does not name a test, the schedule or the nameplate is missing, a
        signal the test needs is missing, or a phase current exceeds the motor's rating
        (``OVERLOAD_FACTOR`` times its rated peak current).

    Examples
    --------
    >>> from rplik.commissioning import DcInjection, motor_under_test, run_test
    >>> df = run_test(DcInjection(hold_s=0.2), motor_under_test("Imc112M04"), seed=0)
    >>> try:
    ...     check_log(df.drop(columns="ib1_A"))
    ... except CommissioningError as exc:
    ...     print(exc.test, exc.signal)
    dc_injection ib1_A
    """
    meta = dict(df.attrs)
    named = meta.get("commissioning_test")
    name = named if test is None else test
    if name not in TEST_NAMES:
        raise _fail(
            str(name),
            source,
            "commissioning_test",
            f"the metadata names no commissioning test ('commissioning_test': {named!r}; "
            f"one of {list(TEST_NAMES)})",
        )
    if test is not None and named is not None and named != test:
        raise _fail(test, source, "commissioning_test", f"the log is of test {named!r}")
    for key in ("segments", "nameplate"):
        if key not in meta:
            raise _fail(name, source, key, f"the metadata has no {key!r} (the drive's record)")
    try:
        plate = Nameplate.from_dict(meta["nameplate"], f"{source}: nameplate")
    except DataFormatError as exc:
        raise _fail(name, source, "nameplate", str(exc)) from exc
    segments = meta["segments"]
    if not isinstance(segments, list) or not all(isinstance(s, dict) for s in segments):
        raise _fail(name, source, "segments", "the 'segments' metadata must be a list of mappings")
    for signal in REQUIRED_SIGNALS[name]:
        if signal not in df.columns:
            raise _fail(
                name,
                source,
                signal,
                f"the log has no signal {signal!r} ({_WHAT[signal]}), which this test's "
                "identification needs",
            )
    t = np.asarray(df.index, dtype=float)
    values = df.to_numpy(dtype=float)  # one copy (a column access copies the attrs each time)
    signals = {c: values[:, k].copy() for k, c in enumerate(df.columns)}
    limit = OVERLOAD_FACTOR * plate.I_peak_A
    for phase in ("ia1_A", "ib1_A", "ic1_A"):
        if phase not in signals:
            continue
        k = int(np.argmax(np.abs(signals[phase])))
        peak = abs(signals[phase][k])
        if peak > limit:
            raise _fail(
                name,
                source,
                phase,
                f"{phase!r} reaches {peak:.4g} A at t = {t[k]:.6g} s, beyond the motor's rating "
                f"({OVERLOAD_FACTOR:g} x the rated peak {plate.I_peak_A:.4g} A = {limit:.4g} A); "
                "lower the test's current",
            )
    if t.size < 2 or not math.isfinite(t[-1]):
        raise _fail(name, source, "t_s", "the log has fewer than two samples")
    return TestLog(name, source, t, signals, list(segments), plate, meta)


def read_test_logs(folder: str | Path) -> dict[str, TestLog]:
    """Read and check every commissioning log (``*.csv``) in a folder.

    Parameters
    ----------
    folder : str or Path
        A folder as ``rplik motor test`` writes it (one CSV per test).

    Returns
    -------
    dict of str to TestLog
        By test name, in the order the tests run.

    Raises
    ------
    DataFormatError
        If the folder holds no commissioning log, two logs of one test, or a malformed file
        (the loader's located errors).
    CommissioningError
        As :func:`check_log`.

    Examples
    --------
    >>> import tempfile
    >>> from rplik.commissioning import DcInjection, motor_under_test, run_test
    >>> from rplik.datasets import save_encoder_log
    >>> folder = Path(tempfile.mkdtemp())
    >>> df = run_test(DcInjection(hold_s=0.2), motor_under_test("Imc112M04"), seed=0)
    >>> _ = save_encoder_log(df, folder / "dc_injection.csv")
    >>> list(read_test_logs(folder))
    ['dc_injection']
    """
    folder = Path(folder)
    if not folder.is_dir():
        raise DataFormatError(f"{folder}: not a folder of commissioning logs")
    found: dict[str, TestLog] = {}
    for path in sorted(folder.glob("*.csv")):
        df = load_encoder_log(path)
        if "commissioning_test" not in df.attrs:
            continue
        log = check_log(df, source=path.name)
        if log.test in found:
            raise DataFormatError(
                f"{folder}: two logs of test {log.test!r} ({found[log.test].source} and "
                f"{path.name}); keep one"
            )
        found[log.test] = log
    if not found:
        raise DataFormatError(
            f"{folder}: no commissioning log (a CSV whose metadata names its "
            "'commissioning_test'); write them with `rplik motor test`"
        )
    return {name: found[name] for name in TEST_NAMES if name in found}
