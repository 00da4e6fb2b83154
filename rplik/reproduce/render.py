"""Drawing of a :class:`FigureSpec`: fixed layouts on matplotlib's Agg canvas, atomic PNGs.

Kept apart from :mod:`rplik.reproduce.figures` (which describes the paper's figures) so that
the worker processes of :mod:`rplik.reproduce.parallel` import the drawing alone.
"""

from __future__ import annotations

import io
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from rplik._atomic import atomic_write

__all__ = ["DPI", "STYLES", "FigureSpec", "Line", "Panel", "render"]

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


def render(spec: FigureSpec, *, overwrite: bool = True) -> Path:
    """Draw ``spec`` (:func:`draw`) and write its PNG atomically to ``spec.path``.

    ``overwrite`` replaces an existing file (the command line checked beforehand that it may);
    inside an :func:`rplik._atomic.output_set` the file waits for the rest of the set.
    """
    atomic_write(spec.path, draw(spec), overwrite=overwrite)
    return spec.path


def draw(spec: FigureSpec) -> bytes:
    """The PNG of ``spec``, drawn with matplotlib's Agg canvas (no pyplot state)."""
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
    return _png(fig)


def _png(fig: Any) -> bytes:
    """The figure as PNG bytes."""
    buffer = io.BytesIO()
    png = {"format": "png", "dpi": DPI, "pil_kwargs": {"compress_level": PNG_COMPRESSION}}
    fig.savefig(buffer, **png)
    return buffer.getvalue()


def _draw_helix(spec: FigureSpec) -> bytes:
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
    return _png(fig)
