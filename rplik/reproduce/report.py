"""Tables (CSV) and the Markdown report of a reproduction."""

from __future__ import annotations

import csv
from pathlib import Path

import numpy as np

from rplik import __version__
from rplik._atomic import atomic_open, atomic_write
from rplik.metrics import OperationCount, operation_counts
from rplik.reproduce import paper_values
from rplik.reproduce.experiment import ExperimentResult

__all__ = [
    "PAPER_TOTAL_COST_S",
    "TABLE_COLUMNS",
    "format_timing",
    "table5_rows",
    "write_report",
    "write_tables",
]

#: The paper's costs of Tables 3 and 4 added up (its six method runs), s.
PAPER_TOTAL_COST_S = sum(
    row[3] for table in (paper_values.TABLE3, paper_values.TABLE4) for row in table.values()
)

TABLE_COLUMNS = ("method", "r2_joint1", "r2_joint2", "r2_joint3", "cost_s")


def _write_csv(
    path: Path, rows: list[dict], columns: tuple[str, ...], overwrite: bool = False
) -> Path:
    with atomic_open(path, "w", newline="", overwrite=overwrite) as handle:
        writer = csv.DictWriter(handle, fieldnames=list(columns), lineterminator="\n")
        writer.writeheader()
        for row in rows:
            writer.writerow(
                {k: (f"{v:.6f}" if isinstance(v, float) else v) for k, v in row.items()}
            )
    return path


def _ls_counts(m: int, n_outputs: int) -> OperationCount:
    """Leading-order per-sample work of rplik's batch LS (LAPACK least squares via QR).

    Householder QR of an ``n x M`` matrix costs ``2 n M²`` flops to leading order
    (half multiplications, half additions), and applying it to ``q`` right-hand
    sides ``4 n M q``; divisions happen only in the final ``M x M`` solve, so none
    per sample. These are flop counts of the factorisation, not of rplik's Python.
    """
    return OperationCount(
        additions=m * m + 2 * m * n_outputs,
        multiplications=m * m + 2 * m * n_outputs,
        divisions=0,
    )


def table5_rows(m: int) -> list[dict[str, int | str]]:
    """Per-sample operation counts for regressor length ``m``: the paper's Table 5 and rplik's."""
    counts = operation_counts(m, n_outputs=3)
    ours_by_method = {**counts["rplik"], "LS": _ls_counts(m, 3)}
    rows = []
    for method in ("LS", "RLS", "RLSPSO"):
        printed = counts["paper"][method]
        paper = (printed.additions, printed.multiplications, printed.divisions)
        ours = ours_by_method[method]
        rows.append(
            {
                "method": method,
                "M": m,
                "additions_paper": paper[0],
                "multiplications_paper": paper[1],
                "divisions_paper": paper[2],
                "additions_rplik": ours.additions,
                "multiplications_rplik": ours.multiplications,
                "divisions_rplik": ours.divisions,
            }
        )
    return rows


def write_tables(result: ExperimentResult, folder: Path, *, overwrite: bool = False) -> list[Path]:
    """``table3.csv`` (noise-free), ``table4.csv`` (noisy), ``table5.csv`` and one per extra case.

    Each file is written atomically; an existing one is refused unless ``overwrite``.
    """
    folder.mkdir(parents=True, exist_ok=True)
    written = []
    for label in result.cases:
        name = {"noise-free": "table3", "noisy": "table4"}.get(label, f"table4_{label}")
        path = folder / f"{name}.csv"
        written.append(_write_csv(path, result.table(label), TABLE_COLUMNS, overwrite))
    m = next(iter(result.cases.values())).methods["LS"].theta.shape[0]
    rows5 = table5_rows(m)
    written.append(_write_csv(folder / "table5.csv", rows5, tuple(rows5[0]), overwrite))
    return written


def _markdown_table(header: list[str], rows: list[list[str]]) -> str:
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(row) + " |" for row in rows]
    return "\n".join(lines)


def _r2_table(result: ExperimentResult, label: str, paper: dict | None) -> str:
    rows = []
    for name, res in result.cases[label].methods.items():
        row = [name, *(f"{v:.4f}" for v in res.r2), f"{res.cost_s:.3f}"]
        if paper is not None:
            ref = paper[name]
            row += [*(f"{v:.4f}" for v in ref[:3]), f"{ref[3]:.3f}"]
        rows.append(row)
    header = ["method", "R² J1", "R² J2", "R² J3", "cost [s]"]
    if paper is not None:
        header += ["paper R² J1", "paper R² J2", "paper R² J3", "paper cost [s]"]
    return _markdown_table(header, rows)


def _fmt_vector(v: np.ndarray | tuple | None) -> str:
    if v is None:
        return "—"
    return "diag(" + ", ".join(f"{x:.4g}" for x in v) + ")"


def _snr_db(result: ExperimentResult, sigma: float) -> str:
    traj = result.trajectory
    signals = {
        "Px": traj.p[:, 0],
        "Py": traj.p[:, 1],
        "Pz": traj.p[:, 2],
        "θ1": traj.q[:, 0],
        "d2": traj.q[:, 1],
        "d3": traj.q[:, 2],
    }
    return ", ".join(f"{k} {10 * np.log10(v.var() / sigma**2):.1f} dB" for k, v in signals.items())


def format_timing(timing: dict) -> str:
    """The whole command's wall time and each phase's share, one line each.

    ``timing`` holds ``total_s``, ``phases_s`` (name to seconds) and optionally
    ``figure_drawing_s`` and ``figure_workers``.

    Examples
    --------
    >>> print(format_timing({"total_s": 10.0, "phases_s": {"load": 1.0, "RLSPSO": 6.0}}))
      load                                           1.0 s   10 %
      RLSPSO                                         6.0 s   60 %
      total (wall, whole command)                   10.0 s
    """
    total = timing["total_s"]
    lines = [
        f"  {name:<44} {seconds:>5.1f} s {100 * seconds / total:>4.0f} %"
        for name, seconds in timing["phases_s"].items()
    ]
    if timing.get("figure_workers", 1) > 1:
        lines.append(
            f"  (figures drawn in {timing['figure_workers']} processes beside the experiment: "
            f"{timing['figure_drawing_s']:.1f} s of drawing in all)"
        )
    lines.append(f"  {'total (wall, whole command)':<44} {total:>5.1f} s")
    return "\n".join(lines)


#: How :func:`rplik.reproduce.timing.interpreter_start` knew the start, in the report's words.
_START_UP_FROM = {
    "process start": "the process's start, read from the operating system",
    "rplik's import less the process's CPU time": (
        "the process ran something else before Python, as a shell's last command of an `&&` "
        "chain does, so it is rplik's first import less the CPU time the process had used"
    ),
}


def _timing_section(result: ExperimentResult, timing: dict | None) -> list[str]:
    if timing is None:
        return [
            f"The experiment took {result.wall_s:.1f} s of wall time (figures not included).",
            "",
        ]
    paper_cases = [
        result.cases[label] for label in ("noise-free", "noisy") if label in result.cases
    ]
    ours = sum(res.cost_s for case in paper_cases for res in case.methods.values())
    return [
        "## Wall time",
        "",
        f"The whole command took {timing['total_s']:.1f} s of wall time, from the Python "
        f"interpreter's start ({_START_UP_FROM.get(timing.get('start_up_from'), 'the process start')}) "
        "to the writing of this report; by phase:",
        "",
        "```",
        format_timing(timing),
        "```",
        "",
        f"The paper's costs of Tables 3 and 4 add up to {PAPER_TOTAL_COST_S:.0f} s; the same "
        f"{sum(len(c.methods) for c in paper_cases)} method runs took {ours:.1f} s here.",
        "",
    ]


def write_report(
    result: ExperimentResult,
    folder: Path,
    command: str,
    timing: dict | None = None,
    *,
    overwrite: bool = False,
    study: list[str] | None = None,
) -> Path:
    """Write ``report.md``: the tables beside the paper's, the settings, the P0s, the deviations.

    ``timing`` (as :func:`format_timing` takes it) adds the command's wall time by phase;
    ``study`` (lines of :func:`rplik.reproduce.rlspso_study.study_section`) adds the RLSPSO
    seed study before the figures. Written atomically; an existing report is refused unless
    ``overwrite``.
    """
    cfg = result.config
    spec = cfg.helix
    traj = result.trajectory
    speed = np.linalg.norm(traj.pd, axis=1)
    if cfg.trajectory == "shipped":
        spec = type(spec)()  # the shipped log is the default helix
    lines: list[str] = [
        "# Reproduction of the RLSPSO paper's Section 5",
        "",
        f"Made by `{command}` with rplik {__version__}, seed {cfg.seed}"
        + (f", in {timing['total_s']:.1f} s of wall time (the whole command)." if timing else "."),
        "Every number here except the costs and times is a function of the settings and the "
        "seed alone.",
        "",
        *_timing_section(result, timing),
        "## Settings",
        "",
        f"- Arm: `CylindricalManipulator(geometry={cfg.geometry!r})`, Table 1 masses; "
        "correct dynamics (`docs/model.md`).",
        (
            "- Trajectory: the shipped dataset `helix` (`datasets/helix/`, made by "
            "`python tools/build_datasets.py helix --in-place` from the default helix below)."
            if cfg.trajectory == "shipped"
            else "- Trajectory: generated from the helix below."
        ),
        f"- Helix (the paper gives none of these): centre {spec.centre} m, radius {spec.radius} m, "
        f"pitch {spec.pitch} m/turn, {spec.turns:g} turns in {spec.duration:g} s with "
        f"{spec.ramp:g} s smooth start/stop ramps, sampled at {spec.rate_hz:g} Hz "
        f"({len(traj)} samples, {traj.t[-1]:g} s). Tip speed up to {speed.max():.3f} m/s, joint 1 up to "
        f"{np.degrees(np.abs(traj.qd[:, 0]).max()):.1f} deg/s (paper: 0.1-1 m/s, 5-50 deg/s).",
        f"- Regressor: `{cfg.regressor}` (M = "
        f"{next(iter(result.cases.values())).methods['LS'].theta.shape[0]}; `[Px, Py, Pz, 1]` "
        "for `affine`); the three joints share it and one P (one filter, three parameter columns).",
        "- Initial estimates zero (Section 5). R² is Eq. 29 against the *measured* joint values; "
        "for RLS and RLSPSO the identified trajectory is the one-step-ahead prediction "
        "`H_k x_(k-1)` (the quantity the PSO cost J = 1 - mean(R²), Eq. 28, scores); for LS the "
        "batch fit.",
        f"- RLS: exhaustive search of P0 = p·I over {len(cfg.p0_grid)} values "
        f"{min(cfg.p0_grid):g} ... {max(cfg.p0_grid):g}.",
        f"- RLSPSO: pyswarms global-best PSO, preset `{cfg.pso_preset}`"
        + (
            f" overridden to {cfg.pso_particles} particles, {cfg.pso_iterations} iterations, "
            f"{cfg.pso_runs} runs"
            if cfg.pso_particles
            else " (paper: 60 particles, c1 = 3.1, c2 = 3.9, w = 1.0, 10 iterations, 10 runs, "
            "bounds [0.01, 50])"
        )
        + ".",
        "- Noise on "
        + {
            "both": "both the tip positions (inputs) and the joint values (outputs)",
            "inputs": "the tip positions (inputs) only",
            "outputs": "the joint values (outputs) only",
        }[cfg.noise_on]
        + ". Cases: "
        + "; ".join(f"**{label}**: {case.noise.describe()}" for label, case in result.cases.items())
        + ".",
        f"- σ = 0.05 on the default helix is an SNR of {_snr_db(result, 0.05)} — not the paper's "
        "10 dB on every channel; the `snr-10db` case applies exactly 10 dB per channel. "
        "Table 4 uses σ = 0.05.",
        "- Costs are wall-clock seconds of each whole method on this machine (RLS includes its "
        "exhaustive search, RLSPSO its swarm), after compiling the kernels once.",
        "",
        "## Table 3 — noise-free",
        "",
        _r2_table(result, "noise-free", paper_values.TABLE3)
        if "noise-free" in result.cases
        else "",
        "",
        "## Table 4 — noisy (σ = 0.05)",
        "",
        _r2_table(result, "noisy", paper_values.TABLE4) if "noisy" in result.cases else "",
        "",
    ]
    for label in result.cases:
        if label in ("noise-free", "noisy"):
            continue
        lines += [f"## Extra case: {label}", "", _r2_table(result, label, None), ""]
    lines += [
        f"## The physically informed regressor `{cfg.informed_regressor}`",
        "",
        "`[theta1(p), Pz, r(p), 1]`: the features of the arm's closed-form IK, in which every "
        "joint is exactly linear. R² against the measured joints:",
        "",
        _markdown_table(
            ["case", "method", "R² J1", "R² J2", "R² J3"],
            [
                [label, name, *(f"{v:.6f}" for v in res.r2)]
                for label, case in result.cases.items()
                for name, res in case.informed.items()
            ],
        ),
        "",
        "## Initial covariances found (the paper's P matrices)",
        "",
        _markdown_table(
            ["case", "method", "P0 (rplik)", "P0 (paper)"],
            [
                [
                    label,
                    name,
                    _fmt_vector(res.p0),
                    _fmt_vector(paper_values.P_MATRICES.get((name, label))),
                ]
                for label, case in result.cases.items()
                for name, res in case.methods.items()
                if res.p0 is not None
            ],
        ),
        "",
        _search_note(result),
        "",
        "## Table 5 — operations per sample",
        "",
        _markdown_table(
            [
                "method",
                "M",
                "adds (paper)",
                "mults (paper)",
                "divs (paper)",
                "adds (rplik)",
                "mults (rplik)",
                "divs (rplik)",
            ],
            [
                [str(v) for v in row.values()]
                for row in table5_rows(
                    next(iter(result.cases.values())).methods["LS"].theta.shape[0]
                )
            ],
        ),
        "",
        "rplik counts its own per-sample RLS update with the three joints sharing one P "
        "(`rplik.metrics.operation_counts`), and the leading-order flops of the QR "
        "factorisation behind its batch LS. The paper's "
        "LS row counts a recursive form, and its RLSPSO row is cheaper than its RLS row although "
        "RLSPSO runs the same recursion after tuning: PSO changes only P0, so its per-sample cost "
        "is RLS's, plus particles × iterations × runs whole RLS passes while tuning.",
        "",
        "## Torques",
        "",
        _torque_table(result),
        "",
        "## What differs from the paper, and why",
        "",
        "1. **Dynamics.** The paper's Eq. 17-19 cannot come from a Lagrangian of this arm "
        "(`docs/paper-errata.md`); rplik computes torques with the correct model. The figures show the "
        "published equations' torques beside them (dotted), and the table above gives their error.",
        "2. **Kinematics.** The paper's Eq. 6 returns -theta1 and its Jacobian column 3 has the "
        "wrong sign; rplik uses the corrected forms (`docs/model.md`).",
        "3. **Trajectory.** The paper gives no helix dimensions, duration or sample rate; rplik's "
        "are listed above. R² values depend on them, so the paper's R² cannot be matched "
        "digit for digit: compare the ranking of methods, not the numbers.",
        "4. **Regressor.** The paper does not say which four regressors it uses. With the "
        "default affine row the IK map is not linear, so R² < 1 even without noise; the informed "
        "regressor reaches R² ≈ 1, which shows the identification itself is exact when the "
        "model class is right.",
        "5. **Noise.** σ = 0.05 and '10 dB' do not describe the same noise (see Settings); "
        "both are run. The outlier case is rplik's reading of the paper's 'non-Gaussian' noise.",
        "6. **PSO.** The paper's c1 = 3.1, c2 = 3.9, w = 1.0 lie outside every stability region "
        "of PSO: the swarm diverges and is held only by the bounds (pyswarms' boundary handling). "
        "The paper's P0 values are the result of that; rplik's differ. The paper's 'converges "
        "in 45 iterations' with '200 particles' (Fig. 32) contradicts its own 10 iterations and "
        "60 particles; rplik uses the stated settings.",
        "7. **Costs.** The paper's RLS takes 65 s and RLSPSO 37.6 s; here (tables above) "
        + _cost_summary(result)
        + ". RLSPSO cannot be cheaper than RLS here: it runs the same filter after tuning.",
        "",
        *(study or []),
        "## Figures",
        "",
        "`figures/helix.png` (Fig. 5); `figures/<case>_<method>.png` (Figs. 6-15, 17-31, 33-37: "
        "joints real vs identified, errors, speeds, accelerations, torques); "
        "`figures/<case>_pso_convergence.png` (Figs. 16, 32); "
        "`figures/<case>_compare_<quantity>.png` (Figs. 38-45). Lines are drawn at screen "
        "resolution: each keeps, per pixel column, its lowest and highest sample "
        "(`rplik.reproduce.display.envelope`), so every peak of the full log is shown. RLSPSO is "
        "dashed over a wider, paler RLS, and a panel says where the two coincide.",
        "",
    ]
    path = folder / "report.md"
    atomic_write(path, "\n".join(lines), overwrite=overwrite)
    return path


def _cost_summary(result: ExperimentResult) -> str:
    """The measured cost ranges of the RLS search and of the swarm, in words."""

    def span(name: str) -> str:
        costs = [c.methods[name].cost_s for c in result.cases.values() if name in c.methods]
        return f"{min(costs):.2g}-{max(costs):.2g} s" if costs else "not run"

    grid = len(result.config.p0_grid)
    return (
        f"rplik's RLS with its search over {grid} values of P0 took {span('RLS')} per case and "
        f"RLSPSO with its swarm {span('RLSPSO')} per case, on this machine in this run"
    )


def _search_note(result: ExperimentResult) -> str:
    """What the cost landscape of the scalar search says about the P0 values found."""
    notes = []
    for label, case in result.cases.items():
        rls = case.methods.get("RLS")
        if rls is None or rls.p0_search is None:
            continue
        grid, costs = rls.p0_search
        monotone = bool(np.all(np.diff(costs) <= 0))
        notes.append(
            f"{label}: J({grid[0]:g}) = {costs[0]:.5f}, J({grid[-1]:g}) = {costs[-1]:.5f}"
            + (", decreasing over the whole grid" if monotone else "")
        )
    return (
        "The cost J = 1 - mean(R²) of one-step-ahead predictions rewards a weak prior: the "
        "larger P0, the faster the filter forgets x0 = 0. Where J decreases over the whole "
        "search range, the exhaustive search and the swarm both end at the upper bound (50) "
        "and give the same filter, so RLS and RLSPSO agree to the digits shown. The paper's "
        "values in the middle of the range are what a swarm that diverges (see point 6 below) "
        "holds after 10 iterations, not an optimum. Scalar search: " + "; ".join(notes) + "."
    )


def _torque_table(result: ExperimentResult) -> str:
    true = result.tau_true
    rate = result.config.helix.rate_hz
    settled = slice(round(rate), None)  # after the first second

    def rms(err: np.ndarray) -> list[str]:
        return [f"{v:.3g}" for v in np.sqrt(np.mean(err**2, axis=0))]

    paper = result.tau_paper_true - true
    rows = [["true trajectory", "paper Eq. 17-19", *rms(paper), *rms(paper[settled])]]
    for label, case in result.cases.items():
        for name, res in case.methods.items():
            err = res.tau - true
            rows.append([label, f"{name} (correct model)", *rms(err), *rms(err[settled])])
    return (
        "RMS difference from the correct torques of the true trajectory (τ1 in N·m, f2 and "
        "f3 in N), over all samples and after the first second. The one-step-ahead "
        "predictions of RLS and RLSPSO start from x0 = 0, and differentiating that start-up "
        "transient twice gives large accelerations; noise is amplified the same way "
        "(Savitzky-Golay differentiation, window "
        f"{result.config.savgol_window:g} s).\n\n"
        + _markdown_table(
            [
                "trajectory",
                "torques from",
                "τ1",
                "f2",
                "f3",
                "τ1 (t > 1 s)",
                "f2 (t > 1 s)",
                "f3 (t > 1 s)",
            ],
            rows,
        )
    )
