"""Regenerate rplik's shipped datasets: ``python tools/build_datasets.py NAME ... --out DIR``.

Not part of the installed package: :mod:`rplik.datasets` is pure I/O and imports nothing above
it, while these builders need the trajectory, noise, simulation and identification modules.

Each builder makes a DataFrame; :func:`build` writes ``<name>.csv`` (+ sidecar) into
``DIR/<name>/``, then ``SHA256SUMS`` and a ``README.md`` that states how the log was made, the
exact command and the checksums. Nothing is written into the checkout unless ``--in-place`` is
given (then ``DIR`` is the checkout's ``datasets/``). Builders are registered in
:data:`BUILDERS` (``@register_builder(name, description)``).

Values are rounded to 12 significant digits before writing, so a platform's last bits reach
the files only where a value sits at the edge of its 12th digit (a handful of the 20,001 rows
of ``helix`` on numpy 2.4); tests/datasets/test_registry.py compares a regeneration by value, at
the tolerances docs/explanations/tolerances.md gives. The ``generator`` entries of the logs' metadata keep the
names these functions had when the logs were first shipped (``rplik.datasets.build`` and
``rplik.datasets.helix_logs``), so the shipped bytes and their checksums stay as they were.

* ``sine_sweep_example`` -- a known sinusoidal joint trajectory with analytic derivatives;
* ``helix`` -- the noise-free reference: the default :func:`rplik.trajectory.helix`
  (1 kHz, 20 s) with tip positions, joint values, their exact derivatives and the
  joint torques/forces of the correct dynamics of the default arm;
* ``helix_noisy``, ``helix_outliers`` -- the measurements of the reproduction's ``"noisy"`` and
  ``"outliers"`` cases at seed 0, with the exact joint values as references (``q{j}_ref_*``),
  bit for bit (to 12 significant digits) what ``rplik reproduce --seed 0`` feeds its estimators,
  because both draw the noise from :func:`rplik.noise.case_seed` by the case's name;
* ``helix_closed_loop``, ``excitation_closed_loop`` -- closed-loop logs of
  :func:`rplik.simulate.simulate`.
"""

from __future__ import annotations

import argparse
import hashlib
import sys
import textwrap
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))  # build with this checkout's rplik, installed or not

from rplik._atomic import atomic_write  # noqa: E402
from rplik.datasets import save_encoder_log  # noqa: E402
from rplik.datasets.registry import CHECKSUM_FILE  # noqa: E402
from rplik.exceptions import ParameterError  # noqa: E402
from rplik.identification import design_excitation  # noqa: E402
from rplik.manipulator import CylindricalManipulator  # noqa: E402
from rplik.noise import PAPER_NOISE_CASES, SensorNoise, case_seed, measure  # noqa: E402
from rplik.simulate import simulate  # noqa: E402
from rplik.trajectory import helix  # noqa: E402

__all__ = [
    "BUILDERS",
    "build",
    "closed_loop_log",
    "helix_log",
    "measured_helix_log",
    "sine_sweep_log",
]

COMMAND = "python tools/build_datasets.py"


@dataclass(frozen=True)
class Builder:
    """A registered dataset builder."""

    name: str
    description: str
    make: Callable[[], pd.DataFrame]
    sidecar: str = "yaml"


BUILDERS: dict[str, Builder] = {}


def register_builder(name: str, description: str, sidecar: str = "yaml"):
    """Register ``make() -> DataFrame`` as the builder of dataset ``name``."""

    def deco(make: Callable[[], pd.DataFrame]) -> Callable[[], pd.DataFrame]:
        BUILDERS[name] = Builder(name, textwrap.dedent(description).strip(), make, sidecar)
        return make

    return deco


def _round12(x: np.ndarray) -> np.ndarray:
    """Round to 12 significant digits (platform-independent text)."""
    x = np.asarray(x, dtype=np.float64)
    out = np.zeros_like(x)
    nz = x != 0
    mag = np.floor(np.log10(np.abs(x[nz])))
    scale = 10.0 ** (11 - mag)
    out[nz] = np.round(x[nz] * scale) / scale
    return out


def sine_sweep_log(
    duration_s: float = 2.0,
    dt_s: float = 1e-3,
    counts_per_rev: int = 4096,
    gear_ratio: float = 50.0,
) -> pd.DataFrame:
    """A noise-free sinusoidal joint trajectory of a 3-joint RPP arm with analytic derivatives.

    Joint 1 (revolute) is logged as encoder counts, joints 2 and 3 (prismatic) in metres:

    * ``q1 = 0.8 sin(2 pi 0.5 t) + 0.3 sin(2 pi 1.5 t)`` [rad] -> ``enc1_counts``
    * ``q2 = 0.25 + 0.1 sin(2 pi 0.75 t)`` [m]
    * ``q3 = 0.20 + 0.05 cos(2 pi 1.25 t)`` [m]

    with their exact first and second derivatives (``qd*``, ``qdd*``).

    Parameters
    ----------
    duration_s : float, optional
        Length of the log [s].
    dt_s : float, optional
        Sampling interval [s].
    counts_per_rev : int, optional
        Motor encoder resolution of joint 1 [counts / motor revolution].
    gear_ratio : float, optional
        Motor revolutions per joint-1 revolution.

    Returns
    -------
    pandas.DataFrame
        Schema columns indexed by ``t_s``; ``attrs`` holds the resolution and the formulas.

    Examples
    --------
    >>> df = sine_sweep_log(duration_s=0.01)
    >>> list(df.columns)[:3]
    ['enc1_counts', 'q2_m', 'q3_m']
    """
    n = round(duration_s / dt_s) + 1
    t = _round12(np.arange(n) * dt_s)
    w = 2 * np.pi * np.array([0.5, 1.5, 0.75, 1.25])
    q1 = 0.8 * np.sin(w[0] * t) + 0.3 * np.sin(w[1] * t)
    qd1 = 0.8 * w[0] * np.cos(w[0] * t) + 0.3 * w[1] * np.cos(w[1] * t)
    qdd1 = -0.8 * w[0] ** 2 * np.sin(w[0] * t) - 0.3 * w[1] ** 2 * np.sin(w[1] * t)
    q2 = 0.25 + 0.1 * np.sin(w[2] * t)
    qd2 = 0.1 * w[2] * np.cos(w[2] * t)
    qdd2 = -0.1 * w[2] ** 2 * np.sin(w[2] * t)
    q3 = 0.20 + 0.05 * np.cos(w[3] * t)
    qd3 = -0.05 * w[3] * np.sin(w[3] * t)
    qdd3 = -0.05 * w[3] ** 2 * np.cos(w[3] * t)
    enc1 = np.round(q1 * counts_per_rev * gear_ratio / (2 * np.pi)).astype(np.int64)
    cols = {
        "enc1_counts": enc1,
        "q2_m": q2,
        "q3_m": q3,
        "qd1_rad_s": qd1,
        "qd2_m_s": qd2,
        "qd3_m_s": qd3,
        "qdd1_rad_s2": qdd1,
        "qdd2_m_s2": qdd2,
        "qdd3_m_s2": qdd3,
    }
    df = pd.DataFrame(
        {k: (v if k.startswith("enc") else _round12(v)) for k, v in cols.items()},
        index=pd.Index(t, name="t_s"),
    )
    df.attrs = {
        "robot": "RPP cylindrical arm (joint 1 revolute, joints 2-3 prismatic)",
        "generator": "rplik.datasets.build.sine_sweep_log",
        "dt_s": dt_s,
        "joints": {
            1: {"type": "revolute", "counts_per_rev": counts_per_rev, "gear_ratio": gear_ratio}
        },
        "trajectory": {
            "q1_rad": "0.8 sin(2 pi 0.5 t) + 0.3 sin(2 pi 1.5 t)",
            "q2_m": "0.25 + 0.1 sin(2 pi 0.75 t)",
            "q3_m": "0.20 + 0.05 cos(2 pi 1.25 t)",
        },
    }
    return df


register_builder(
    "sine_sweep_example",
    """
    A noise-free, known sinusoidal joint trajectory of a 3-joint RPP (cylindrical) arm, 2 s at
    1 kHz (2001 rows), made by `sine_sweep_log()` of `tools/build_datasets.py` with its defaults.
    Joint 1 (revolute) is logged as raw motor-encoder counts (4096 counts/rev, gear ratio 50,
    resolution in the sidecar); the loader adds `q1_rad`. Joints 2 and 3 (prismatic) are in
    metres. Velocities and accelerations are the exact analytic derivatives (not of the
    quantised counts), so differentiation methods can be checked against them. All floats are
    rounded to 12 significant digits.
    """,
)(sine_sweep_log)


_JOINT = ("q1_rad", "q2_m", "q3_m")
_CASES = dict(PAPER_NOISE_CASES)


def _frame(columns: dict[str, np.ndarray], t: np.ndarray, attrs: dict) -> pd.DataFrame:
    df = pd.DataFrame(
        {k: _round12(v) for k, v in columns.items()}, index=pd.Index(_round12(t), name="t_s")
    )
    df.attrs = attrs
    return df


def _attrs(kind: str) -> dict:
    return {
        "robot": "RPP cylindrical arm of the RLSPSO paper, geometry 'paper', Table 1 masses",
        "generator": f"rplik.datasets.helix_logs.{kind}",
        "trajectory": "rplik.trajectory.helix() with its defaults (see rplik.trajectory.HelixSpec)",
    }


def helix_log() -> pd.DataFrame:
    """The noise-free helix of the reproduction with exact derivatives and torques.

    Returns
    -------
    pandas.DataFrame
        Index ``t_s``; columns ``px_m, py_m, pz_m``, ``q1_rad, q2_m, q3_m``, their
        velocities and accelerations, and ``tau1_Nm, f2_N, f3_N`` from the correct dynamics.

    Examples
    --------
    >>> df = helix_log()
    >>> len(df), float(df.index[-1])
    (20001, 20.0)
    """
    arm = CylindricalManipulator()
    traj = helix(arm)
    tau = arm.inverse_dynamics(traj.q, traj.qd, traj.qdd)
    frame = traj.to_frame()
    columns = {c: frame[c].to_numpy() for c in frame.columns}
    columns.update({"tau1_Nm": tau[:, 0], "f2_N": tau[:, 1], "f3_N": tau[:, 2]})
    return _frame(columns, traj.t, _attrs("helix_log"))


def measured_helix_log(case: str, seed: int = 0) -> pd.DataFrame:
    """The measured tip positions and joint values of one noise case of the reproduction.

    Parameters
    ----------
    case : str
        A label of :data:`rplik.noise.PAPER_NOISE_CASES` (e.g. ``"noisy"``).
    seed : int
        The reproduction's seed.

    Returns
    -------
    pandas.DataFrame
        Index ``t_s``; measured ``px_m, py_m, pz_m, q1_rad, q2_m, q3_m`` and the exact
        joint values as ``q1_ref_rad, q2_ref_m, q3_ref_m``.

    Examples
    --------
    >>> df = measured_helix_log("noisy")
    >>> round(float((df["q2_m"] - df["q2_ref_m"]).std()), 2)
    0.05
    """
    spec = _CASES[case]
    traj = helix(CylindricalManipulator())
    noise_seed, _ = case_seed(seed, case).spawn(2)
    p_meas, q_meas = measure(traj.p, traj.q, spec, "both", np.random.default_rng(noise_seed))
    columns = {"px_m": p_meas[:, 0], "py_m": p_meas[:, 1], "pz_m": p_meas[:, 2]}
    columns.update({name: q_meas[:, j] for j, name in enumerate(_JOINT)})
    columns.update({name.replace("_", "_ref_", 1): traj.q[:, j] for j, name in enumerate(_JOINT)})
    attrs = _attrs("measured_helix_log")
    attrs.update({"noise": spec.describe(), "noise_on": "both", "seed": seed, "case": case})
    return _frame(columns, traj.t, attrs)


register_builder(
    "helix",
    """
    The noise-free helical trajectory of the paper's experiment as rplik defines it
    (`rplik.trajectory.helix()` defaults: radius 0.2 m about a vertical axis 0.7 m from the
    base, 3 turns rising 0.3 m in 20 s with 1 s smooth ramps, 1 kHz, 20,001 rows), for the
    default `CylindricalManipulator()`: tip positions, joint values with their exact
    velocities and accelerations, and the joint torque/forces of the correct dynamics.
    `rplik reproduce` reads it by default. Floats rounded to 12 significant digits.
    """,
)(helix_log)

register_builder(
    "helix_noisy",
    """
    The measurements of `rplik reproduce`'s "noisy" case at seed 0 (the paper's Table 4):
    white Gaussian noise of standard deviation 0.05 on the tip positions (m) and on the joint
    values (rad, m), drawn with `rplik.noise.case_seed(0, "noisy")`. The exact joint values are
    kept as the references `q{j}_ref_*`. Floats rounded to 12 significant digits.
    """,
)(lambda: measured_helix_log("noisy"))

register_builder(
    "helix_outliers",
    """
    The measurements of `rplik reproduce`'s "outliers" case at seed 0: the noise of
    `helix_noisy` plus impulses of ±0.5 (10 σ) on 2 % of the samples of each channel, drawn
    with `rplik.noise.case_seed(0, "outliers")`. The exact joint values are kept as the
    references `q{j}_ref_*`. Floats rounded to 12 significant digits.
    """,
)(lambda: measured_helix_log("outliers"))


#: Sensor noise of the shipped closed-loop logs: N·m on joint 1, N on joints 2-3, A.
CLOSED_LOOP_TORQUE_NOISE = (0.2, 1.0, 0.5)
CLOSED_LOOP_CURRENT_NOISE = 0.01


def closed_loop_log(reference: str) -> pd.DataFrame:
    """An encoder log of the arm and its induction-motor drives in closed loop.

    Computed-torque feedforward plus PD (:func:`rplik.simulate.simulate`, reduced
    drives, 8192-count motor encoders) following ``reference``: ``"helix"`` (the
    reproduction's helix) or ``"excitation"`` (the Fourier excitation of
    :func:`rplik.identification.design_excitation` with seed 0, two periods).
    White sensor noise on the logged torques/forces and currents, seed 0.

    Returns
    -------
    pandas.DataFrame
        The simulation's log (:meth:`rplik.simulate.SimulationResult.to_frame`), floats
        rounded to 12 significant digits.

    Examples
    --------
    >>> df = closed_loop_log("helix")
    >>> [c for c in df.columns if c.startswith("enc")]
    ['enc1_counts', 'enc2_counts', 'enc3_counts']
    """
    arm = CylindricalManipulator()
    if reference == "helix":
        traj = helix(arm)
        t, q, qd, qdd = traj.t, traj.q, traj.qd, traj.qdd
    elif reference == "excitation":
        fourier = design_excitation(arm, seed=0).trajectory
        t = np.linspace(0.0, 2 * fourier.period, round(2 * fourier.period * 1000) + 1)
        q, qd, qdd = fourier.evaluate(t)
    else:
        raise ParameterError(
            f"The 'reference' argument of closed_loop_log must be 'helix' or 'excitation'. "
            f"Got {reference!r} instead."
        )
    noise = SensorNoise(torque=CLOSED_LOOP_TORQUE_NOISE, current=CLOSED_LOOP_CURRENT_NOISE)
    result = simulate(t, q, qd, qdd, arm=arm, controller="ff+pd", noise=noise, seed=0)
    frame = result.to_frame()
    rounded = {
        c: (frame[c].to_numpy() if c.startswith("enc") else _round12(frame[c].to_numpy()))
        for c in frame.columns
    }
    df = pd.DataFrame(rounded, index=pd.Index(_round12(frame.index.to_numpy()), name="t_s"))
    df.attrs = dict(frame.attrs)
    df.attrs["generator"] = f"rplik.datasets.helix_logs.closed_loop_log({reference!r})"
    return df


_CLOSED_LOOP_TEXT = """
    The default arm with its three induction-motor drives (reduced drive model, 4 kW motors,
    50:1 gear on joint 1, 50 mm/rev ball screws on joints 2-3; see docs/drives.md) in closed
    loop with computed-torque feedforward plus PD, made by `rplik.simulate.simulate(...,
    controller="ff+pd", seed=0)`. Positions are 8192-count motor-encoder readings (the loader
    adds `q1_rad, q2_m, q3_m`); torques/forces carry white noise of 0.2 N·m, 1 N, 0.5 N and the
    q-axis currents 0.01 A; the position references are kept as `q{j}_ref_*`.
    """

register_builder(
    "helix_closed_loop",
    "Closed-loop log of the reproduction's helix (20 s, 1 kHz). " + _CLOSED_LOOP_TEXT,
)(lambda: closed_loop_log("helix"))

register_builder(
    "excitation_closed_loop",
    "Closed-loop log of an identification excitation: the Fourier trajectory of "
    "`rplik.identification.design_excitation(seed=0)`, two 10 s periods at 1 kHz. "
    + _CLOSED_LOOP_TEXT,
)(lambda: closed_loop_log("excitation"))


def _sha256(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def build(name: str, out: str | Path) -> Path:
    """Regenerate one dataset folder ``out/name`` (CSV, sidecar, ``SHA256SUMS``, ``README.md``).

    Parameters
    ----------
    name : str
        A key of :data:`BUILDERS`.
    out : str or Path
        Parent folder (``REPO / "datasets"`` rewrites the shipped copy).

    Returns
    -------
    Path
        The dataset folder.
    """
    if name not in BUILDERS:
        raise ParameterError(
            f"The 'name' argument of build must be one of {sorted(BUILDERS)}. Got {name!r} instead."
        )
    builder = BUILDERS[name]
    folder = Path(out) / name
    folder.mkdir(parents=True, exist_ok=True)
    df = builder.make()
    save_encoder_log(df, folder / f"{name}.csv", metadata=builder.sidecar, overwrite=True)
    files = sorted(p for p in folder.iterdir() if p.name.endswith((".csv", ".yaml", ".json")))
    sums = "".join(f"{_sha256(p)}  {p.name}\n" for p in files)
    atomic_write(folder / CHECKSUM_FILE, sums, overwrite=True)
    columns = ", ".join(f"`{c}`" for c in ["t_s", *df.columns])
    readme = f"""# {name}

{builder.description}

- Rows: {len(df)}; columns: {columns}
- Made by rplik's own code; no external data.

## Regenerate

```
{COMMAND} {name} --in-place
```

(run from the repository root; it rewrites this folder, including this README and
`{CHECKSUM_FILE}`; `--out DIR` writes the folder under `DIR` instead, to compare).

## Checksums (SHA-256, verified by `rplik.datasets.load_dataset`)

```
{sums}```
"""
    atomic_write(folder / "README.md", readme, overwrite=True)
    return folder


def main(argv: list[str] | None = None) -> int:
    """Command line: ``python tools/build_datasets.py NAME [NAME ...] (--out DIR | --in-place)``."""
    parser = argparse.ArgumentParser(prog=COMMAND, description=__doc__.split("\n")[0])
    parser.add_argument("names", nargs="+", choices=sorted(BUILDERS))
    where = parser.add_mutually_exclusive_group(required=True)
    where.add_argument("--out", type=Path, help="parent folder of the dataset folders")
    where.add_argument(
        "--in-place", action="store_true", help=f"rewrite the checkout's {REPO / 'datasets'}"
    )
    args = parser.parse_args(argv)
    out = REPO / "datasets" if args.in_place else args.out
    for name in args.names:
        folder = build(name, out)
        sys.stdout.write(f"wrote {folder}\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
