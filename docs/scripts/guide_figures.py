"""Draw the figures the topic guides show, by running the commands and code their text shows.

Run: ``python docs/scripts/guide_figures.py [--out DIR]`` (default ``docs/_generated``,
git-ignored; PNGs are never committed).

Each job runs, in a scratch folder, the very command a guide shows (through
:func:`rplik.cli.main`, which is what ``rplik ...`` runs) or its code (the public API), with the
same arguments and seeds, and copies the PNG that command writes to ``--out`` under the name
the guide uses. Nothing is re-plotted here. The jobs, the page that shows each figure and the
command that draws it are in ``JOBS``; ``FIGURES`` lists every file written.

The calibration job needs the FIGAROH examples' files: it fetches them with
:func:`rplik.datasets.fetch` (``$RPLIK_DATA_DIR`` or the per-user cache, downloaded once;
``$RPLIK_DATA_URL`` for a mirror). Where they cannot be fetched (offline, or a CI machine that
reaches only the package registries) the job says so and draws nothing, its figure is listed in
``--out``'s ``unavailable.txt``, and the guide is built without it (``docs/conf.py``); that is
not a failure. A job that fails otherwise is reported, the others still run, and the exit code
is then 1.

``docs/conf.py`` runs this script at ``builder-inited`` when a figure in ``--out`` is missing
or older than the newest file under ``rplik/`` (``__pycache__`` aside) or than this script
(:func:`stale`); ``RPLIK_DOCS_FIGURES=0`` skips it. Importing this module is cheap: rplik is
imported only when a job runs.

Measured on the 2-core development machine with a test run beside it (load average 3-5), the
dataset already in the cache: 23 s with numba's caches filled (adaptive 6.3 s, identification
4.7 s, calibration 7.8 s, fleet 3.7 s, CUSUM 0.4 s), 48 s on the first run after a checkout,
which compiles the kernels (the CUSUM job alone then 20 s).
"""

from __future__ import annotations

import argparse
import contextlib
import io
import os
import shutil
import sys
import tempfile
import time
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
DEFAULT_OUT = ROOT / "docs" / "_generated"


@dataclass(frozen=True)
class Job:
    """One guide's figures: the page, the commands it shows, the PNGs they write."""

    page: str
    command: str
    figures: dict[str, str]  # name in --out -> path the command writes (relative to its folder)
    run: Callable[[], None]
    #: The dataset (:func:`rplik.datasets.fetch`) the job reads; a job whose data cannot be
    #: fetched is "unavailable", not failed.
    needs: str | None = None


@contextlib.contextmanager
def _inside(folder: Path) -> Iterator[None]:
    """Run the block with ``folder`` as the working directory (the guides' relative paths)."""
    before = Path.cwd()
    os.chdir(folder)
    try:
        yield
    finally:
        os.chdir(before)


def _rplik(command: str) -> None:
    """Run ``rplik COMMAND`` in this process, as the ``rplik`` entry point does."""
    import shlex

    from rplik.cli import main

    code = main(shlex.split(command))
    if code != 0:
        raise RuntimeError(f"`rplik {command}` exited with {code}")


ADAPTIVE = (
    "simulate --adapt rls --lam 0.9995 --scenario payload --duration 10 --seed 0 --out payload.csv"
)
EXCITATION = (
    "simulate --trajectory excitation --duration 10 --out log.csv --noise-torque 0.2 --seed 0"
)
IDENTIFY = "identify log.csv --model rpp --method ls --out fit"
CALIBRATE = (
    "calibrate {csv} --model urdf:ur10 --column-map ur10-figaroh --measure pose --folds 5 "
    "--fold-seeds 0 1 2 3 4 --out ur10"
)
FLEET = "identify 'logs/*.csv' --model rpp --out fleet/"


def _adaptive() -> None:
    _rplik(ADAPTIVE)


def _identification() -> None:
    _rplik(EXCITATION)
    _rplik(IDENTIFY)


def _calibration() -> None:
    from rplik.datasets import fetch

    ds = fetch("figaroh_tiago_tx40")  # what `rplik datasets fetch figaroh_tiago_tx40` runs
    _rplik(CALIBRATE.format(csv=ds.folder / "ur10_calibration" / "calibration.csv"))


def _fleet() -> None:
    from rplik.fleet import simulate_fleet

    simulate_fleet("logs", 8, seed=3, duration=15.0, faults={2: "worn-axis", 5: "wrong-payload"})
    _rplik(FLEET)


#: The code docs/estimators.md shows above its CUSUM figure (run from the checkout's root).
CUSUM_CODE = """\
import numpy as np
from rplik.filters import RecursiveStatistics, SquareRootRLS, plot_cusum

data = np.genfromtxt("tests/data/rls_reference_R.csv", delimiter=",", names=True)
Hs = np.column_stack([np.ones(len(data)), data["m1"]])  # cpi ~ 1 + m1
est = SquareRootRLS(2, P0="diffuse")
stats = RecursiveStatistics(est.batch_filter(data["cpi"], Hs), est.P)
plot_cusum(stats, "cusum.png")
"""


def _cusum() -> None:
    data = ROOT / "tests" / "data" / "rls_reference_R.csv"
    exec(CUSUM_CODE.replace('"tests/data/rls_reference_R.csv"', repr(str(data))), {})


JOBS: dict[str, Job] = {
    "adaptive": Job(
        "docs/adaptive.md",
        f"rplik {ADAPTIVE}",
        {
            "payload_tracking.png": "payload_tracking.png",
            "payload_estimates.png": "payload_estimates.png",
        },
        _adaptive,
    ),
    "identification": Job(
        "docs/identification.md",
        f"rplik {EXCITATION} && rplik {IDENTIFY}",
        {"torques.png": "fit/torques.png"},
        _identification,
    ),
    "calibration": Job(
        "docs/calibration.md",
        "rplik datasets fetch figaroh_tiago_tx40 && rplik " + CALIBRATE.format(csv="CSV"),
        {"residuals.png": "ur10/residuals.png"},
        _calibration,
        needs="figaroh_tiago_tx40",
    ),
    "fleet": Job(
        "docs/fleet.md",
        f"simulate_fleet('logs', 8, seed=3, ...) && rplik {FLEET}",
        {"parameters.png": "fleet/parameters.png"},
        _fleet,
    ),
    "cusum": Job(
        "docs/estimators.md", "plot_cusum(stats, 'cusum.png')", {"cusum.png": "cusum.png"}, _cusum
    ),
}

#: The file in --out that lists, a name a line, the figures whose data could not be fetched.
UNAVAILABLE_LIST = "unavailable.txt"

#: Every file this script writes to --out.
FIGURES: tuple[str, ...] = tuple(name for job in JOBS.values() for name in job.figures)


def sources_mtime() -> float:
    """The newest modification time of this script and the files under ``rplik/``.

    ``__pycache__`` folders are left out: numba writes its caches there while the jobs run.
    """
    times = [Path(__file__).stat().st_mtime]
    for folder, dirs, files in os.walk(ROOT / "rplik"):
        dirs[:] = [d for d in dirs if d != "__pycache__"]
        times += [(Path(folder) / f).stat().st_mtime for f in files]
    return max(times)


def stale(out: Path = DEFAULT_OUT) -> list[str]:
    """The figures of ``FIGURES`` that are missing from ``out`` or older than the sources."""
    newest = sources_mtime()
    return [
        name
        for name in FIGURES
        if not (out / name).is_file() or (out / name).stat().st_mtime < newest
    ]


def run(out: Path) -> list[str]:
    """Run every job, copy its figures to ``out``; return the names of the failed jobs."""
    from rplik.exceptions import DownloadError

    out.mkdir(parents=True, exist_ok=True)
    failed = []
    unavailable: list[str] = []
    start = time.perf_counter()
    for key, job in JOBS.items():
        t0 = time.perf_counter()
        said = io.StringIO()  # what the commands print: shown only when the job fails
        try:
            with (
                tempfile.TemporaryDirectory(prefix=f"rplik-{key}-") as tmp,
                _inside(Path(tmp)),
                contextlib.redirect_stdout(said),
                contextlib.redirect_stderr(said),
            ):
                job.run()
                for name, written in job.figures.items():
                    part = out / f".{name}.part"
                    shutil.copyfile(written, part)
                    os.replace(part, out / name)
        except DownloadError as exc:
            if job.needs is None:
                raise
            unavailable.extend(job.figures)
            print(f"{key}: not drawn, {job.needs} could not be fetched ({exc})", flush=True)
            continue
        except Exception as exc:  # reported, and the other jobs still run
            failed.append(key)
            tail = said.getvalue()[-1500:]
            print(f"{key}: FAILED ({type(exc).__name__}: {exc})\n{tail}", file=sys.stderr)
            continue
        names = ", ".join(job.figures)
        print(f"{key}: {names} ({time.perf_counter() - t0:.1f} s)", flush=True)
    listed = out / UNAVAILABLE_LIST
    part = out / f".{UNAVAILABLE_LIST}.part"
    part.write_text("".join(f"{name}\n" for name in unavailable))
    os.replace(part, listed)
    print(
        f"guide figures: {len(JOBS) - len(failed) - len(unavailable)} of {len(JOBS)} jobs to {out} "
        f"in {time.perf_counter() - start:.1f} s",
        flush=True,
    )
    return failed


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=DEFAULT_OUT, help="output folder")
    args = parser.parse_args(argv)
    sys.path.insert(0, str(ROOT))  # rplik from this checkout, installed or not
    return 1 if run(args.out.resolve()) else 0


if __name__ == "__main__":
    raise SystemExit(main())
