"""The analogues of the paper's figures, written as PNG files.

Each figure is first described by a :class:`~rplik.reproduce.render.FigureSpec` (its lines already decimated to the
width of their axes in pixels by :func:`rplik.reproduce.display.envelope`, its axis limits
already chosen), then drawn by :func:`~rplik.reproduce.render.render` on a fixed layout (its own module, so that drawing workers import it alone). Specs are small and picklable,
so :func:`write_figures` can draw them in worker processes.
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from rplik._atomic import check_output_dir
from rplik.reproduce.display import envelope
from rplik.reproduce.render import FigureSpec, Line, Panel, render

if TYPE_CHECKING:
    from rplik.reproduce.experiment import ExperimentResult

__all__ = [
    "FigureSpec",
    "Line",
    "Panel",
    "figure_names",
    "figure_specs",
    "render",
    "write_figures",
]

# Plain Unicode, not mathtext: parsing TeX-like labels was a fifth of the drawing time.
JOINT_LABELS = ("θ₁ [rad]", "d₂ [m]", "d₃ [m]")
SPEED_LABELS = ("dθ₁/dt [rad/s]", "dd₂/dt [m/s]", "dd₃/dt [m/s]")
ACCEL_LABELS = ("d²θ₁/dt² [rad/s²]", "d²d₂/dt² [m/s²]", "d²d₃/dt² [m/s²]")
TORQUE_LABELS = ("τ₁ [N·m]", "f₂ [N]", "f₃ [N]")

#: The one-step-ahead predictions of RLS start from x0 = 0; their first second is a start-up
#: transient whose derivatives dwarf the rest. Axes are scaled to the signals after it.
SETTLE_S = 1.0


def _settled_ylim(
    t: NDArray, signals: list[NDArray]
) -> tuple[tuple[float, float] | None, str | None]:
    """Y limits of the signals after :data:`SETTLE_S` when the start-up transient dwarfs them."""
    late = t > min(SETTLE_S, 0.1 * t[-1])
    full = np.concatenate([np.ravel(x) for x in signals])
    settled = np.concatenate([np.ravel(x[late]) for x in signals])
    low, high = float(np.nanmin(settled)), float(np.nanmax(settled))
    span = max(high - low, 1e-12)
    if np.nanmax(full) - np.nanmin(full) > 3 * span:
        note = f"start-up transient (t < {SETTLE_S:g} s) clipped"
        return (low - 0.15 * span, high + 0.15 * span), note
    return None, None


def _coincide(a: NDArray, b: NDArray, span: float) -> bool:
    """The two lines are closer than a thousandth of the panel's span everywhere."""
    return bool(np.nanmax(np.abs(a - b)) <= 1e-3 * max(span, 1e-300))


def _panel(
    t: NDArray, named: list[tuple[str, NDArray]], ylabel: str, bins: int, settle: bool = True
) -> Panel:
    ylim, note = _settled_ylim(t, [y for _, y in named]) if settle else (None, None)
    lines = [Line(*envelope(t, y, bins), label=name) for name, y in named]
    by_name = dict(named)
    if "RLS" in by_name and "RLSPSO" in by_name:
        span = float(np.nanmax(by_name["RLS"]) - np.nanmin(by_name["RLS"]))
        if _coincide(by_name["RLS"], by_name["RLSPSO"], span):
            note = ((note + "; ") if note else "") + "RLS and RLSPSO coincide"
    return Panel(lines, ylabel, ylim, note)


def figure_specs(
    result: ExperimentResult,
    folder: Path,
    cases: list[str] | None = None,
    helix: bool = True,
) -> list[FigureSpec]:
    """Describe the figures of :func:`write_figures`, decimated, in the order written.

    ``cases`` limits them to some noise cases (default all); ``helix=False`` leaves out
    ``helix.png``.
    """
    specs = [_helix(result, folder / "helix.png")] if helix else []
    for label in result.cases if cases is None else cases:
        case = result.cases[label]
        for name in case.methods:
            specs.append(_method(result, label, name, folder / f"{label}_{name}.png"))
        specs.append(_convergence(result, label, folder / f"{label}_pso_convergence.png"))
        for quantity in ("trajectories", "speeds", "accelerations", "torques"):
            path = folder / f"{label}_compare_{quantity}.png"
            specs.append(_compare(result, label, quantity, path))
    return specs


def figure_names(result: ExperimentResult) -> tuple[str, ...]:
    """The file names :func:`write_figures` writes for ``result``."""
    names = ["helix.png"]
    for label, case in result.cases.items():
        names += [f"{label}_{name}.png" for name in case.methods]
        names += [f"{label}_pso_convergence.png"]
        names += [
            f"{label}_compare_{q}.png"
            for q in ("trajectories", "speeds", "accelerations", "torques")
        ]
    return tuple(names)


def write_figures(
    result: ExperimentResult, folder: Path, workers: int = 1, *, overwrite: bool = False
) -> list[Path]:
    """Write every figure into ``folder`` (created if needed); returns the paths.

    * ``helix.png`` — the Cartesian trajectory (the paper's Fig. 5);
    * ``<case>_<method>.png`` — joints real vs identified, their errors, speeds,
      accelerations and torques (correct dynamics and the paper's Eq. 17-19)
      (Figs. 6-15, 17-31, 33-37);
    * ``<case>_pso_convergence.png`` — best cost per PSO iteration (Figs. 16, 32);
    * ``<case>_compare_<quantity>.png`` — the methods side by side (Figs. 38-45).

    Parameters
    ----------
    result : ExperimentResult
        What :func:`~rplik.reproduce.run_experiment` returned.
    folder : pathlib.Path
        Output folder.
    workers : int, default 1
        Draw in this many worker processes (1: in this process).
    overwrite : bool, default False
        Each file is written atomically; if any exists, nothing is drawn unless ``overwrite``.

    Returns
    -------
    list of pathlib.Path
        The PNG files written.
    """
    from rplik.reproduce.parallel import FigureWriter

    if not overwrite:
        check_output_dir(folder, figure_names(result))
    folder.mkdir(parents=True, exist_ok=True)
    with FigureWriter(workers, overwrite=overwrite) as writer:
        writer.submit(figure_specs(result, folder))
        return writer.close()


def _helix(result: ExperimentResult, path: Path) -> FigureSpec:
    p = result.trajectory.p
    step = max(1, len(p) // 1000)  # a smooth curve: 1000 points draw it exactly
    keep = np.unique(np.r_[np.arange(0, len(p), step), len(p) - 1])
    return FigureSpec(
        path,
        "Helical trajectory (Fig. 5)",
        [],
        1,
        1,
        (5.0, 5.0),
        kind="helix",
        extra={"p": p[keep]},
    )


def _method(result: ExperimentResult, label: str, name: str, path: Path) -> FigureSpec:
    traj = result.trajectory
    res = result.cases[label].methods[name]
    t = traj.t
    spec = FigureSpec(path, "", [], 5, 3, (12.0, 11.0))
    bins = spec.axes_width_px()
    rows = [
        ("position", traj.q, res.q_hat, JOINT_LABELS),
        ("error", None, traj.q - res.q_hat, JOINT_LABELS),
        ("speed", traj.qd, res.qd_hat, SPEED_LABELS),
        ("acceleration", traj.qdd, res.qdd_hat, ACCEL_LABELS),
        ("torque", result.tau_true, res.tau, TORQUE_LABELS),
    ]
    for kind, real, ident, labels in rows:
        for j in range(3):
            named: list[tuple[str, NDArray]] = []
            if real is not None:
                named.append(("real", real[:, j]))
            named.append(("identified", ident[:, j]))  # the error row: real - identified
            if kind == "torque":
                named.append(("paper Eq. 17-19", res.tau_paper[:, j]))
            ylabel = f"{kind} {labels[j]}" if real is not None else f"real − ident. {labels[j]}"
            spec.panels.append(_panel(t, named, ylabel, bins))
    described = result.cases[label].noise.describe()
    spec.title = f"{name}, {label}" + ("" if described == label else f": {described}")
    return spec


def _convergence(result: ExperimentResult, label: str, path: Path) -> FigureSpec:
    history = np.asarray(result.cases[label].methods["RLSPSO"].pso_history, dtype=float)
    it = np.arange(1, len(history) + 1, dtype=float)
    gain = history[0] - history[-1]
    note = (
        f"J falls by {gain:.3g} from iteration 1 to {len(history)}"
        if gain > 0
        else "no improvement after iteration 1"
    )
    panel = Panel([Line(it, history, "best cost", marker="o")], "best cost J = 1 − mean(R²)")
    panel.note = note
    panel.note_top = True
    return FigureSpec(
        path,
        f"PSO convergence, {label} (Figs. 16, 32)",
        [panel],
        1,
        1,
        (6.0, 4.0),
        xlabel="iteration",
        integer_x=True,
        margins=(1.05, 0.2, 0.5, 0.55),
    )


def _compare(result: ExperimentResult, label: str, quantity: str, path: Path) -> FigureSpec:
    traj = result.trajectory
    case = result.cases[label]
    real, attr, labels = {
        "trajectories": (traj.q, "q_hat", JOINT_LABELS),
        "speeds": (traj.qd, "qd_hat", SPEED_LABELS),
        "accelerations": (traj.qdd, "qdd_hat", ACCEL_LABELS),
        "torques": (result.tau_true, "tau", TORQUE_LABELS),
    }[quantity]
    spec = FigureSpec(
        path,
        f"{quantity.capitalize()}, {label} (Figs. 38-45)",
        [],
        3,
        1,
        (8.0, 8.0),
        margins=(0.95, 0.2, 0.75, 0.55),
    )
    bins = spec.axes_width_px()
    for j in range(3):
        named = [("real", real[:, j])]
        named += [(name, getattr(res, attr)[:, j]) for name, res in case.methods.items()]
        spec.panels.append(_panel(traj.t, named, labels[j], bins))
    return spec
