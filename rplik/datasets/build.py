"""Regenerate the shipped datasets: ``python -m rplik.datasets.build <name> [--out DIR]``.

Each builder writes ``<name>.csv`` (+ sidecar) into its folder; :func:`build` then writes
``SHA256SUMS`` and a ``README.md`` that states how the log was made, the exact command and the
checksums. Builders are registered in :data:`BUILDERS` (``@register_builder(name, description)``).

Values are rounded to 12 significant digits before writing, so the files do not depend on the
last bit of a platform's ``sin``.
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

from rplik._atomic import atomic_write
from rplik.datasets.registry import CHECKSUM_FILE
from rplik.datasets.writer import save_encoder_log

__all__ = ["BUILDERS", "build", "register_builder", "sine_sweep_log"]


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
    1 kHz (2001 rows), made by `rplik.datasets.build.sine_sweep_log()` with its defaults.
    Joint 1 (revolute) is logged as raw motor-encoder counts (4096 counts/rev, gear ratio 50,
    resolution in the sidecar); the loader adds `q1_rad`. Joints 2 and 3 (prismatic) are in
    metres. Velocities and accelerations are the exact analytic derivatives (not of the
    quantised counts), so differentiation methods can be checked against them. All floats are
    rounded to 12 significant digits.
    """,
)(sine_sweep_log)


def _sha256(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def build(name: str, out: Path | None = None) -> Path:
    """Regenerate one dataset folder (CSV, sidecar, ``SHA256SUMS``, ``README.md``).

    Parameters
    ----------
    name : str
        A key of :data:`BUILDERS`.
    out : Path, optional
        Parent folder; default the checkout's ``datasets/``.

    Returns
    -------
    Path
        The dataset folder.
    """
    builder = BUILDERS[name]
    root = Path(__file__).resolve().parents[2] / "datasets" if out is None else Path(out)
    folder = root / name
    folder.mkdir(parents=True, exist_ok=True)
    df = builder.make()
    csv = save_encoder_log(df, folder / f"{name}.csv", metadata=builder.sidecar, overwrite=True)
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
python -m rplik.datasets.build {name}
```

(run from the repository root; it rewrites this folder, including this README and
`{CHECKSUM_FILE}`).

## Checksums (SHA-256, verified by `rplik.datasets.load_dataset`)

```
{sums}```
"""
    atomic_write(folder / "README.md", readme, overwrite=True)
    del csv
    return folder


def main(argv: list[str] | None = None) -> int:
    """Command line: ``python -m rplik.datasets.build NAME [NAME ...] [--out DIR]``."""
    # Under ``python -m`` this file runs as __main__; the registered builders live in the
    # imported module rplik.datasets.build.
    from rplik.datasets import build as registry

    parser = argparse.ArgumentParser(prog="python -m rplik.datasets.build", description=__doc__)
    parser.add_argument("names", nargs="+", choices=sorted(registry.BUILDERS))
    parser.add_argument("--out", type=Path, default=None, help="parent folder (default datasets/)")
    args = parser.parse_args(argv)
    for name in args.names:
        folder = registry.build(name, args.out)
        sys.stdout.write(f"wrote {folder}\n")
    return 0


# The helix logs' builders need the trajectory and noise modules; registering them here keeps
# BUILDERS complete for every user of this module.
from rplik.datasets import helix_logs  # noqa: E402, F401

if __name__ == "__main__":
    raise SystemExit(main())
