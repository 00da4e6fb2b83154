"""The analogues of the paper's figures, written as PNG files.

Each figure is first described by a :class:`FigureSpec` (its lines already decimated to the
width of their axes in pixels by :func:`rplik.reproduce.display.envelope`, its axis limits
already chosen), then drawn by :func:`render` on a fixed layout. Specs are small and picklable,
so :func:`write_figures` can draw them in worker processes.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from rplik._atomic import atomic_write, check_output_dir
from rplik.reproduce.display import envelope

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
DPI = 90
#: zlib level of the PNGs: 1 writes them several times faster than matplotlib's 6, and larger
#: by a third.
PNG_COMPRESSION = 1

#: Line styles: RLS and RLSPSO often end at the same P0 and draw the same line, so RLSPSO is
#: dashed over a wider RLS and both stay visible.
STYLES: dict[str, dict[str, Any]] = {
    "real": {"color": "k", "lw": 1.1, "zorder": 3},  # on top of a noisy identified line
    "identified": {"color": "C0", "lw": 0.8},
    "paper Eq. 17-19": {"color": "C1", "lw": 0.8, "ls": ":"},
    "LS": {"color": "C0", "lw": 0.9},
    "RLS": {"color": "C1", "lw": 2.4, "alpha": 0.6},
    "RLSPSO": {"color": "C2", "lw": 1.0, "ls": (0, (4, 2))},
}

#: The one-step-ahead predictions of RLS start from x0 = 0; their first second is a start-up
#: transient whose derivatives dwarf the rest. Axes are scaled to the signals after it.
SETTLE_S = 1.0


@dataclass
class Line:
    """One decimated line: abscissa, ordinate and its legend label (its style by label)."""

    x: NDArray[np.float64]
    y: NDArray[np.float64]
    label: str
    marker: str | None = None


@dataclass
class Panel:
    """One axes: its lines, y label, y limits (None: automatic) and a note in its corner."""

    lines: list[Line]
    ylabel: str
    ylim: tuple[float, float] | None = None
    note: str | None = None
    note_top: bool = False  # the note in the upper right corner (data along the bottom)


@dataclass
class FigureSpec:
    """A figure of ``rows x cols`` panels sharing the x axis, with fixed margins in inches.

    Attributes
    ----------
    path : pathlib.Path
        Where the PNG goes.
    title : str
        Suptitle.
    panels : list of Panel
        Row-major.
    rows, cols : int
        Grid shape.
    size : (float, float)
        Figure size, in.
    xlabel : str
        Label of the bottom row's x axes.
    margins : (float, float, float, float)
        Left, right, top, bottom margins, in (the legend sits in the top one).
    gaps : (float, float)
        Horizontal and vertical gaps between panels, in.
    kind : str
        ``"grid"`` or ``"helix"`` (a 3-D line).
    integer_x : bool
        Ticks of the x axis at whole numbers only (iterations).
    extra : dict
        What a ``"helix"`` figure draws (``p``: tip positions, m).
    """

    path: Path
    title: str
    panels: list[Panel]
    rows: int
    cols: int
    size: tuple[float, float]
    xlabel: str = "t [s]"
    margins: tuple[float, float, float, float] = (0.95, 0.2, 0.85, 0.55)
    gaps: tuple[float, float] = (0.95, 0.3)
    kind: str = "grid"
    integer_x: bool = False
    extra: dict[str, Any] = field(default_factory=dict)

    def axes_width_px(self) -> int:
        """Width of one panel in pixels (the decimation's bin count)."""
        left, right, _, _ = self.margins
        width = (self.size[0] - left - right - (self.cols - 1) * self.gaps[0]) / self.cols
        return max(1, int(np.ceil(width * DPI)))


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
    with FigureWriter(workers) as writer:
        writer.submit(figure_specs(result, folder))
        return writer.close()


def _plain_axis(axis: Any, nbins: int = 5, integer: bool = False) -> None:
    """At most ``nbins`` ticks, plain numbers (no offset, no scientific notation)."""
    from matplotlib.ticker import MaxNLocator, ScalarFormatter

    formatter = ScalarFormatter(useOffset=False)
    formatter.set_scientific(False)
    axis.set_major_formatter(formatter)
    axis.set_major_locator(MaxNLocator(nbins=nbins, integer=integer))


#: Figures already laid out, by :func:`_layout_key`: a later figure of the same layout only
#: gets new data, limits and texts. Creating axes and their ticks was most of the drawing time.
_TEMPLATES: dict[tuple, tuple[Any, Any, list[list[Any]], list[Any], Any]] = {}


def _layout_key(spec: FigureSpec) -> tuple:
    lines = tuple(tuple((line.label, line.marker) for line in p.lines) for p in spec.panels)
    return (spec.rows, spec.cols, spec.size, spec.margins, spec.gaps, spec.xlabel, lines)


def _template(spec: FigureSpec) -> tuple[Any, Any, list[list[Any]], list[Any], Any]:
    """The figure, axes, line artists, note texts and suptitle of ``spec``'s layout."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    key = _layout_key(spec)
    if key in _TEMPLATES:
        return _TEMPLATES[key]
    fig = Figure(figsize=spec.size, dpi=DPI)
    FigureCanvasAgg(fig)
    width, height = spec.size
    left, right, top, bottom = spec.margins
    axes = fig.subplots(spec.rows, spec.cols, sharex=True, squeeze=False)
    axes_w = (width - left - right - (spec.cols - 1) * spec.gaps[0]) / spec.cols
    axes_h = (height - top - bottom - (spec.rows - 1) * spec.gaps[1]) / spec.rows
    fig.subplots_adjust(
        left=left / width,
        right=1 - right / width,
        top=1 - top / height,
        bottom=bottom / height,
        wspace=spec.gaps[0] / axes_w,
        hspace=spec.gaps[1] / axes_h,
    )
    handles: dict[str, Any] = {}
    artists: list[list[Any]] = []
    notes: list[Any] = []
    for ax, panel in zip(axes.flat, spec.panels, strict=True):
        row = []
        for line in panel.lines:
            style = dict(STYLES.get(line.label, {}))
            if line.marker:
                style.update(marker=line.marker, ms=4)
            (artist,) = ax.plot([], [], label=line.label, **style)
            handles.setdefault(line.label, artist)
            row.append(artist)
        artists.append(row)
        notes.append(
            ax.text(
                0.01,
                0.03,
                "",
                transform=ax.transAxes,
                fontsize=7,
                color="0.3",
                zorder=5,
                bbox={"facecolor": "white", "alpha": 0.8, "edgecolor": "none", "pad": 1.0},
            )
        )
        _plain_axis(ax.yaxis)
        _plain_axis(ax.xaxis, nbins=5, integer=spec.integer_x)
        ax.tick_params(labelsize=8)
        ax.grid(True, alpha=0.25, lw=0.5)
    for ax in axes[-1]:
        ax.set_xlabel(spec.xlabel, fontsize=9)
    if len(handles) > 1:  # one legend for the figure, above the panels: never over data
        fig.legend(
            list(handles.values()),
            list(handles),
            loc="upper center",
            bbox_to_anchor=(0.5, 1 - 0.42 / height),
            ncol=len(handles),
            fontsize=8,
            frameon=False,
        )
    title = fig.suptitle("", y=1 - 0.12 / height, va="top", fontsize=11)
    _TEMPLATES[key] = (fig, axes, artists, notes, title)
    return _TEMPLATES[key]


def render(spec: FigureSpec) -> Path:
    """Draw ``spec`` with matplotlib's Agg canvas (no pyplot state) and write its PNG."""
    if spec.kind == "helix":
        return _draw_helix(spec)
    fig, axes, artists, notes, title = _template(spec)
    for ax, panel, row, note in zip(axes.flat, spec.panels, artists, notes, strict=True):
        for artist, line in zip(row, panel.lines, strict=True):
            artist.set_data(line.x, line.y)
        ax.set_autoscale_on(True)
        ax.relim()
        ax.autoscale_view()
        if panel.ylim is not None:
            ax.set_ylim(*panel.ylim)
        note.set_text(panel.note or "")
        if panel.note_top:
            note.set(x=0.99, y=0.96, ha="right", va="top")
        else:
            note.set(x=0.01, y=0.03, ha="left", va="baseline")
        ax.set_ylabel(panel.ylabel, fontsize=9)
    title.set_text(spec.title)
    _save(fig, spec.path)
    return spec.path


def _save(fig: Any, path: Path) -> None:
    """Write the PNG atomically (the caller checked beforehand that it may replace a file)."""
    png = {"format": "png", "dpi": DPI, "pil_kwargs": {"compress_level": PNG_COMPRESSION}}
    atomic_write(path, lambda fh: fig.savefig(fh, **png), overwrite=True)


def _draw_helix(spec: FigureSpec) -> Path:
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=spec.size, dpi=DPI)
    FigureCanvasAgg(fig)
    ax = fig.add_subplot(projection="3d")
    fig.subplots_adjust(left=0.0, right=0.92, top=0.9, bottom=0.04)
    p = spec.extra["p"]
    ax.plot(p[:, 0], p[:, 1], p[:, 2], lw=1.2, label="tip path")
    ax.scatter([0], [0], [0], color="k", marker="^", label="arm base")
    ax.set(xlabel="x [m]", ylabel="y [m]", zlabel="z [m]")
    for axis in (ax.xaxis, ax.yaxis, ax.zaxis):
        _plain_axis(axis, nbins=4)
    ax.tick_params(labelsize=7)
    ax.legend(loc="upper left", fontsize=8, frameon=False)
    fig.suptitle(spec.title, fontsize=11)
    _save(fig, spec.path)
    return spec.path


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
