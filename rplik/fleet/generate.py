"""A simulated fleet: N RPP arms with seeded parameter spreads and faults, as encoder logs.

Every robot runs the same excitation program (one :func:`~rplik.identification.design_excitation`
for the nominal arm). Each robot's link masses and friction coefficients are the nominal ones
times ``1 + spread * N(0, 1)``; its efforts carry white noise of its own seed. Faults:

* ``"worn-axis"`` -- joint ``worn_joint``'s viscous and Coulomb friction times ``worn_factor``;
* ``"wrong-payload"`` -- ``payload_kg`` more mass on the last link (at its centre of mass).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

from rplik._atomic import atomic_write
from rplik.exceptions import ParameterError

__all__ = ["FAULTS", "simulate_fleet"]

#: The faults a simulated robot can have.
FAULTS: tuple[str, ...] = ("worn-axis", "wrong-payload")

#: Nominal friction of the fleet's arms: viscous (N·m·s/rad, N·s/m, N·s/m), Coulomb (N·m, N, N).
NOMINAL_VISCOUS = (1.0, 2.0, 3.0)
NOMINAL_COULOMB = (0.5, 1.0, 1.0)


def _default_faults(n: int, rng: np.random.Generator) -> dict[int, str]:
    if n < 2:
        return {}
    picked = rng.choice(n, size=2, replace=False)
    return {int(picked[0]): "worn-axis", int(picked[1]): "wrong-payload"}


def _robot(
    rng: np.random.Generator,
    spread: float,
    fault: str | None,
    worn_joint: int,
    worn_factor: float,
    payload_kg: float,
) -> Any:
    from rplik.manipulator import CylindricalManipulator

    base = CylindricalManipulator()
    scale = 1.0 + spread * rng.standard_normal(3 + 3 + 3)
    links = [
        dataclasses.replace(link, mass=float(link.mass * s))
        for link, s in zip(base.links, scale[:3], strict=True)
    ]
    fv = np.asarray(NOMINAL_VISCOUS) * scale[3:6]
    fc = np.asarray(NOMINAL_COULOMB) * scale[6:9]
    if fault == "worn-axis":
        fv[worn_joint - 1] *= worn_factor
        fc[worn_joint - 1] *= worn_factor
    elif fault == "wrong-payload":
        links[2] = dataclasses.replace(links[2], mass=float(links[2].mass + payload_kg))
    return CylindricalManipulator(links=tuple(links), viscous_friction=fv, coulomb_friction=fc)


def simulate_fleet(
    folder: str | Path,
    n_robots: int,
    *,
    seed: int = 0,
    duration: float = 20.0,
    rate_hz: float = 100.0,
    spread: float = 0.02,
    faults: Mapping[int, str] | None = None,
    worn_joint: int = 1,
    worn_factor: float = 3.0,
    payload_kg: float = 5.0,
    effort_noise_std: tuple[float, float, float] = (0.05, 0.5, 0.5),
) -> Any:
    """Write ``n_robots`` simulated logs ``robot-0000.csv`` ... into a new folder.

    Parameters
    ----------
    folder : str or Path
        Destination; must not exist yet or be empty (nothing is overwritten).
    n_robots : int
        Number of robots (>= 1).
    seed : int, default 0
        Seed of everything: the excitation, the spreads, the default faults, the noise.
    duration : float, default 20
        Length of each log, s (``duration * rate_hz`` rows).
    rate_hz : float, default 100
        Sample rate, Hz.
    spread : float, default 0.02
        Relative standard deviation of the masses and friction coefficients across the fleet.
    faults : mapping int -> str, optional
        Robot index -> fault (:data:`FAULTS`). Default: one worn axis and one wrong payload on
        two robots drawn with ``seed`` (none for a single robot).
    worn_joint : int, default 1
        The worn joint (1-3).
    worn_factor : float, default 3
        Friction factor of the worn joint.
    payload_kg : float, default 5
        Extra mass of the wrong payload, kg.
    effort_noise_std : (float, float, float)
        White effort noise (N·m, N, N).

    Returns
    -------
    pandas.DataFrame
        The manifest (also written as ``manifest.json``, so that the
        folder holds only logs): ``robot, file, fault`` and each
        robot's true base parameters.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> d = pathlib.Path(tempfile.mkdtemp()) / "fleet"
    >>> m = simulate_fleet(d, 3, seed=1, duration=2.0, faults={2: "wrong-payload"})
    >>> m[["file", "fault"]].values.tolist()
    [['robot-0000.csv', ''], ['robot-0001.csv', ''], ['robot-0002.csv', 'wrong-payload']]
    """
    import pandas as pd

    from rplik.datasets import save_encoder_log
    from rplik.identification import design_excitation, simulate_rpp_log
    from rplik.manipulator import CylindricalManipulator

    if isinstance(n_robots, bool) or not isinstance(n_robots, (int, np.integer)) or n_robots < 1:
        raise ParameterError(
            f"The 'n_robots' parameter of simulate_fleet must be an int >= 1. Got {n_robots!r}."
        )
    if worn_joint not in (1, 2, 3):
        raise ParameterError(
            f"The 'worn_joint' parameter of simulate_fleet must be 1, 2 or 3. Got {worn_joint!r}."
        )
    folder = Path(folder)
    if folder.exists() and any(folder.iterdir()):
        raise FileExistsError(f"{folder} is not empty; simulate_fleet writes into a new folder.")
    rng = np.random.default_rng(seed)
    faults = dict(_default_faults(int(n_robots), rng) if faults is None else faults)
    for k, f in faults.items():
        if f not in FAULTS or not 0 <= int(k) < n_robots:
            raise ParameterError(
                f"The 'faults' parameter of simulate_fleet maps robot indices in "
                f"[0, {n_robots}) to one of {list(FAULTS)}. Got {k!r}: {f!r}."
            )
    nominal = CylindricalManipulator(
        viscous_friction=NOMINAL_VISCOUS, coulomb_friction=NOMINAL_COULOMB
    )
    trajectory = design_excitation(nominal, seed=seed, maxiter=5).trajectory
    folder.mkdir(parents=True, exist_ok=True)
    noise_seeds = rng.integers(0, 2**31 - 1, size=int(n_robots))
    rows = []
    for i in range(int(n_robots)):
        fault = faults.get(i)
        arm = _robot(rng, spread, fault, worn_joint, worn_factor, payload_kg)
        df = simulate_rpp_log(
            arm,
            trajectory,
            duration=duration,
            rate_hz=rate_hz,
            effort_noise_std=effort_noise_std,
            seed=int(noise_seeds[i]),
        )
        df.attrs["simulation"]["fault"] = fault or ""
        name = f"robot-{i:04d}.csv"
        save_encoder_log(df, folder / name)
        rows.append(
            {
                "robot": i,
                "file": name,
                "fault": fault or "",
                **df.attrs["simulation"]["base_parameters"],
            }
        )
    manifest = pd.DataFrame(rows)
    atomic_write(folder / "manifest.json", manifest.to_json(orient="records", indent=1))
    return manifest
