"""The analogues of the paper's figures, written as PNG files."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from rplik._atomic import atomic_write, check_output_dir
from rplik.reproduce.experiment import ExperimentResult

__all__ = ["write_figures"]

JOINT_LABELS = (r"$\theta_1$ [rad]", r"$d_2$ [m]", r"$d_3$ [m]")
SPEED_LABELS = (r"$\dot\theta_1$ [rad/s]", r"$\dot d_2$ [m/s]", r"$\dot d_3$ [m/s]")
ACCEL_LABELS = (r"$\ddot\theta_1$ [rad/s²]", r"$\ddot d_2$ [m/s²]", r"$\ddot d_3$ [m/s²]")
TORQUE_LABELS = (r"$\tau_1$ [N·m]", r"$f_2$ [N]", r"$f_3$ [N]")
MAX_POINTS = 2000


def _plt():  # type: ignore[no-untyped-def]
    import matplotlib

    matplotlib.use("Agg", force=True)
    import matplotlib.pyplot as plt

    return plt


def _stride(n: int) -> slice:
    return slice(None, None, max(1, n // MAX_POINTS))


#: The one-step-ahead predictions of RLS start from x0 = 0; their first second is a start-up
#: transient whose derivatives dwarf the rest. Axes are scaled to the signals after it.
SETTLE_S = 1.0


def _scale_to_settled(ax, t: np.ndarray, *signals: np.ndarray) -> None:  # type: ignore[no-untyped-def]
    """Clip the y axis to the signals after :data:`SETTLE_S` when the transient dwarfs them."""
    late = t > min(SETTLE_S, 0.1 * t[-1])
    full = np.concatenate([np.ravel(x) for x in signals])
    settled = np.concatenate([np.ravel(x[late]) for x in signals])
    low, high = float(settled.min()), float(settled.max())
    span = max(high - low, 1e-12)
    if full.max() - full.min() > 3 * span:
        ax.set_ylim(low - 0.15 * span, high + 0.15 * span)
        ax.text(
            0.01,
            0.02,
            f"start-up transient (t < {SETTLE_S:g} s) clipped",
            transform=ax.transAxes,
            fontsize=6,
            color="0.4",
        )


def write_figures(result: ExperimentResult, folder: Path, *, overwrite: bool = False) -> list[Path]:
    """Write every figure into ``folder`` (created if needed); returns the paths.

    * ``helix.png`` — the Cartesian trajectory (the paper's Fig. 5);
    * ``<case>_<method>.png`` — joints real vs identified, their errors, speeds,
      accelerations and torques (correct dynamics and the paper's Eq. 17-19)
      (Figs. 6-15, 17-31, 33-37);
    * ``<case>_pso_convergence.png`` — best cost per PSO iteration (Figs. 16, 32);
    * ``<case>_compare_<quantity>.png`` — the methods side by side (Figs. 38-45).

    Each file is written atomically; if any exists, nothing is drawn unless ``overwrite``.
    """
    plt = _plt()
    if not overwrite:
        names = ["helix.png"]
        for label, case in result.cases.items():
            names += [f"{label}_{name}.png" for name in case.methods]
            names += [f"{label}_pso_convergence.png"]
            names += [
                f"{label}_compare_{q}.png"
                for q in ("trajectories", "speeds", "accelerations", "torques")
            ]
        check_output_dir(folder, tuple(names))
    folder.mkdir(parents=True, exist_ok=True)
    written = [_helix(plt, result, folder / "helix.png")]
    for label, case in result.cases.items():
        for name in case.methods:
            written.append(_method(plt, result, label, name, folder / f"{label}_{name}.png"))
        written.append(_convergence(plt, result, label, folder / f"{label}_pso_convergence.png"))
        for quantity in ("trajectories", "speeds", "accelerations", "torques"):
            path = folder / f"{label}_compare_{quantity}.png"
            written.append(_compare(plt, result, label, quantity, path))
    return written


def _save(plt, fig, path: Path) -> Path:  # type: ignore[no-untyped-def]
    fig.tight_layout()
    atomic_write(path, lambda fh: fig.savefig(fh, format="png", dpi=90), overwrite=True)
    plt.close(fig)
    return path


def _helix(plt, result: ExperimentResult, path: Path) -> Path:  # type: ignore[no-untyped-def]
    p = result.trajectory.p[_stride(len(result.trajectory))]
    fig = plt.figure(figsize=(5, 5))
    ax = fig.add_subplot(projection="3d")
    ax.plot(p[:, 0], p[:, 1], p[:, 2], lw=1.2)
    ax.scatter([0], [0], [0], color="k", marker="^", label="base")
    ax.set(xlabel="x [m]", ylabel="y [m]", zlabel="z [m]", title="Helical trajectory (Fig. 5)")
    ax.legend()
    return _save(plt, fig, path)


def _method(plt, result: ExperimentResult, label: str, name: str, path: Path) -> Path:  # type: ignore[no-untyped-def]
    traj = result.trajectory
    res = result.cases[label].methods[name]
    s = _stride(len(traj))
    t = traj.t[s]
    rows = [
        ("position", traj.q, res.q_hat, JOINT_LABELS),
        ("error", None, (traj.q - res.q_hat), JOINT_LABELS),
        ("speed", traj.qd, res.qd_hat, SPEED_LABELS),
        ("acceleration", traj.qdd, res.qdd_hat, ACCEL_LABELS),
        ("torque", result.tau_true, res.tau, TORQUE_LABELS),
    ]
    fig, axes = plt.subplots(len(rows), 3, figsize=(12, 11), sharex=True)
    for i, (kind, real, ident, labels) in enumerate(rows):
        for j in range(3):
            ax = axes[i, j]
            if real is not None:
                ax.plot(t, real[s, j], "k", lw=1.0, label="real")
            ax.plot(t, ident[s, j], lw=0.8, label="error" if real is None else "identified")
            shown = [ident[s, j]] if real is None else [real[s, j], ident[s, j]]
            if kind == "torque":
                ax.plot(t, res.tau_paper[s, j], ":", lw=0.8, label="paper Eq. 17-19")
                shown.append(res.tau_paper[s, j])
            _scale_to_settled(ax, t, *shown)
            ax.set_ylabel(f"{kind} {labels[j]}")
            if i == 0 or kind == "torque":
                ax.legend(fontsize=7, loc="upper right")
    for ax in axes[-1]:
        ax.set_xlabel("t [s]")
    described = result.cases[label].noise.describe()
    fig.suptitle(f"{name}, {label}" + ("" if described == label else f": {described}"))
    return _save(plt, fig, path)


def _convergence(plt, result: ExperimentResult, label: str, path: Path) -> Path:  # type: ignore[no-untyped-def]
    history = result.cases[label].methods["RLSPSO"].pso_history
    fig, ax = plt.subplots(figsize=(6, 4))
    ax.plot(np.arange(1, len(history) + 1), history, "o-")
    ax.set(
        xlabel="iteration",
        ylabel="best cost J = 1 - mean(R²)",
        title=f"PSO convergence, {label} (Figs. 16, 32)",
    )
    ax.grid(True, alpha=0.3)
    return _save(plt, fig, path)


def _compare(plt, result: ExperimentResult, label: str, quantity: str, path: Path) -> Path:  # type: ignore[no-untyped-def]
    traj = result.trajectory
    case = result.cases[label]
    s = _stride(len(traj))
    real, attr, labels = {
        "trajectories": (traj.q, "q_hat", JOINT_LABELS),
        "speeds": (traj.qd, "qd_hat", SPEED_LABELS),
        "accelerations": (traj.qdd, "qdd_hat", ACCEL_LABELS),
        "torques": (result.tau_true, "tau", TORQUE_LABELS),
    }[quantity]
    fig, axes = plt.subplots(3, 1, figsize=(8, 8), sharex=True)
    for j, ax in enumerate(axes):
        ax.plot(traj.t[s], real[s, j], "k", lw=1.2, label="real")
        shown = [real[s, j]]
        for name, res in case.methods.items():
            ax.plot(traj.t[s], getattr(res, attr)[s, j], lw=0.8, label=name)
            shown.append(getattr(res, attr)[s, j])
        _scale_to_settled(ax, traj.t[s], *shown)
        ax.set_ylabel(labels[j])
        ax.legend(fontsize=7, loc="upper right")
    axes[-1].set_xlabel("t [s]")
    fig.suptitle(f"{quantity.capitalize()}, {label} (Figs. 38-45)")
    return _save(plt, fig, path)
