"""The reproduction's figures: decimation that keeps the envelope, plain axes, parallel drawing."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from rplik.noise import NoiseSpec
from rplik.reproduce.display import envelope
from rplik.reproduce.experiment import ExperimentConfig, run_experiment
from rplik.reproduce.figures import figure_specs, render, write_figures

PNG_MAGIC = b"\x89PNG\r\n\x1a\n"


@settings(max_examples=200, deadline=None)
@given(
    y=arrays(np.float64, st.integers(1, 3000), elements=st.floats(-1e6, 1e6)),
    bins=st.integers(1, 400),
)
def test_envelope_keeps_every_bins_extrema_and_the_ends(y: np.ndarray, bins: int) -> None:
    t = np.arange(y.size, dtype=float)
    tk, yk = envelope(t, y, bins)
    assert len(tk) <= max(y.size, 2 * bins + 2)
    assert np.all(np.diff(tk) > 0)  # original order, no sample twice
    assert np.array_equal(yk, y[tk.astype(int)])  # kept samples are samples of the line
    assert tk[0] == 0 and tk[-1] == y.size - 1
    # every pixel column (a bin of consecutive samples) shows the same span as the full line
    size = -(-y.size // bins)
    for start in range(0, y.size, size):
        inside = (tk >= start) & (tk < start + size)
        assert yk[inside].min() == y[start : start + size].min()
        assert yk[inside].max() == y[start : start + size].max()


def test_envelope_of_noise_keeps_what_a_stride_loses() -> None:
    rng = np.random.default_rng(0)
    t = np.linspace(0.0, 20.0, 20_001)
    y = np.sin(t) + 0.05 * rng.standard_normal(t.size)
    y[12_345] = 3.0  # one outlier between stride points
    _, yk = envelope(t, y, 280)
    assert yk.max() == 3.0 and yk.min() == y.min()
    assert y[::10].max() < 3.0  # what the old stride decimation drew
    assert len(yk) <= 2 * 280 + 2


def test_envelope_rejects_mismatched_shapes() -> None:
    with pytest.raises(ValueError, match="one shape"):
        envelope(np.arange(3.0), np.arange(4.0), 2)


@pytest.fixture(scope="module")
def small_result():  # type: ignore[no-untyped-def]
    cases = (("noise-free", NoiseSpec("none")), ("noisy", NoiseSpec("gaussian", sigma=0.05)))
    return run_experiment(ExperimentConfig.quick(cases=cases))


def test_specs_are_decimated_to_the_axes_width(small_result, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    specs = figure_specs(small_result, tmp_path)
    assert [s.path.name for s in specs[:2]] == ["helix.png", "noise-free_LS.png"]
    for spec in specs[1:]:
        bins = spec.axes_width_px()
        for panel in spec.panels:
            for line in panel.lines:
                assert len(line.x) <= 2 * bins + 2 or len(line.x) == len(small_result.trajectory)


def test_identical_rls_and_rlspso_are_told_apart(small_result, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    from rplik.reproduce.render import STYLES

    # drawn differently: RLSPSO dashed over a wider, paler RLS
    assert STYLES["RLSPSO"]["ls"] != STYLES["RLS"].get("ls", "-")
    assert STYLES["RLS"]["lw"] > 2 * STYLES["RLSPSO"]["lw"]
    specs = {s.path.name: s for s in figure_specs(small_result, tmp_path)}
    for label in ("noise-free", "noisy"):
        case = small_result.cases[label]
        rls, pso = case.methods["RLS"].q_hat, case.methods["RLSPSO"].q_hat
        panels = specs[f"{label}_compare_trajectories.png"].panels
        for j, panel in enumerate(panels):
            span = rls[:, j].max() - rls[:, j].min()
            close = np.abs(rls[:, j] - pso[:, j]).max() <= 1e-3 * span
            assert close == ("RLS and RLSPSO coincide" in (panel.note or ""))


def test_axes_use_plain_numbers_without_offset(small_result, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    from rplik.reproduce import render as render_module

    spec = next(
        s for s in figure_specs(small_result, tmp_path) if s.path.name.endswith("convergence.png")
    )
    spec.panels[0].lines[0].y = 0.2682 + 1e-7 * np.arange(len(spec.panels[0].lines[0].y))
    render(spec)
    fig, axes, *_ = render_module._TEMPLATES[render_module._layout_key(spec)]
    fig.canvas.draw()
    axis = axes[0, 0].yaxis
    assert axis.get_offset_text().get_text() == ""
    labels = [t.get_text() for t in axis.get_ticklabels() if t.get_text()]
    assert labels and all("e" not in label for label in labels)
    assert 2 <= len(labels) <= 6


@pytest.mark.slow
def test_parallel_and_serial_drawing_write_the_same_files(small_result, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    serial = write_figures(small_result, tmp_path / "a", workers=1)
    parallel = write_figures(small_result, tmp_path / "b", workers=2)
    assert [p.name for p in serial] == [p.name for p in parallel]
    assert len(serial) == 1 + 2 * 8
    for a, b in zip(serial, parallel, strict=True):
        assert a.read_bytes()[:8] == PNG_MAGIC
        assert a.read_bytes() == b.read_bytes()
