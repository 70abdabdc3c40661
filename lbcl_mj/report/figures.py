"""Matplotlib figures in the spirit of the paper's Figs 1–4: ‖f − f̂‖ over time per law."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")  # headless: never open a window
import matplotlib.pyplot as plt
import numpy as np

from lbcl_mj.io import save_figure
from lbcl_mj.report.paper import DRIFTS, LAW_LABELS, LAWS

LAW_COLORS = {"alg1": "tab:blue", "alg2": "tab:orange", "baseline": "tab:gray"}

# (file stem, trajectory, series key, title)
PAPER_FIGURES = (
    ("fig1_circular_on_trajectory", "circular", "on", "‖f(x, ẋ) − f̂(x, ẋ)‖, circular trajectory"),
    ("fig2_sinusoid_on_trajectory", "sinusoid", "on", "‖f(x, ẋ) − f̂(x, ẋ)‖, sinusoidal trajectory"),
    (
        "fig3_circular_off_trajectory",
        "circular",
        "off",
        "mean ‖f(X_OT) − f̂(X_OT)‖, circular trajectory",
    ),
    (
        "fig4_sinusoid_off_trajectory",
        "sinusoid",
        "off",
        "mean ‖f(X_OT) − f̂(X_OT)‖, sinusoidal trajectory",
    ),
)


def function_error(series: dict[str, np.ndarray], which: str) -> np.ndarray:
    """On-trajectory ‖f − f̂‖ per step, or the off-trajectory mean error per step."""
    if which == "off":
        return series["f_off_err"]
    return np.linalg.norm(series["f"] - series["f_hat"], axis=1)


def paper_figure(series, traj: str, which: str, title: str, seed: int, t_delta: float):
    """One figure: a panel per drift (f1, f2), one line per law, shared time axis."""
    fig, axes = plt.subplots(len(DRIFTS), 1, sharex=True, figsize=(8, 5.5), layout="constrained")
    for ax, drift in zip(axes, DRIFTS, strict=True):
        runs = {law: series[traj, drift, law] for law in LAWS}
        _lines(ax, runs, lambda s: function_error(s, which), "N m", f"{drift}: error")
        ax.axvline(t_delta, color="k", ls=":", lw=0.8, label="t_Δ (stack starts)")
    axes[0].legend(loc="upper right", ncols=4, fontsize="small")
    axes[-1].set_xlabel("time t [s]")
    fig.suptitle(f"{title} (seed {seed})")
    return fig


def write_paper_figures(series, out: str | Path, seed: int, t_delta: float) -> list[Path]:
    """Write Figs 1–4 as PNG into ``out``; return their paths."""
    paths = []
    for stem, traj, which, title in PAPER_FIGURES:
        fig = paper_figure(series, traj, which, title, seed, t_delta)
        path = Path(out) / f"{stem}.png"
        save_figure(fig, path)
        plt.close(fig)
        paths.append(path)
    return paths


# -- per-scenario comparison figures (lbcl-mj compare) -------------------------------------
def _lines(ax, runs, values, unit: str, label: str) -> None:
    """One line per law of ``values(series)`` on a shared time axis."""
    ys = []
    for law, s in runs.items():
        y = values(s)
        ax.plot(s["t"], y, color=LAW_COLORS.get(law, "k"), lw=0.9, label=LAW_LABELS.get(law, law))
        ys.append((s["t"], y))
    ax.set_ylabel(f"{label} [{unit}]")
    ax.grid(alpha=0.3)
    _clip_transient(ax, ys)


def _clip_transient(ax, ys, after: float = 1.0) -> None:
    """If the first ``after`` seconds dwarf the rest, zoom on the rest and say so."""
    late = np.concatenate([y[t >= after] for t, y in ys])
    full = np.concatenate([y for _, y in ys])
    late, full = late[np.isfinite(late)], full[np.isfinite(full)]
    if not len(late) or not len(full):
        return
    lo, hi = np.percentile(late, [0.5, 99.5])
    span = max(hi - lo, 1e-12)
    if full.max() > hi + 2 * span or full.min() < lo - 2 * span:
        ax.set_ylim(lo - 0.15 * span, hi + 0.15 * span)
        ax.text(0.01, 0.02, f"y zoomed: transient of the first {after:g} s clipped",
                transform=ax.transAxes, fontsize="x-small", color="0.4")  # fmt: skip


def _figure(rows: int, cols: int, title: str):
    size = (5 * cols + 3, 2.6 * rows + 1)  # [in]
    fig, axes = plt.subplots(rows, cols, sharex=True, squeeze=False, figsize=size,
                             layout="constrained")  # fmt: skip
    fig.suptitle(title)
    for ax in axes[-1]:
        ax.set_xlabel("time t [s]")
    return fig, axes


def _joint_grid(runs, title: str, signals) -> plt.Figure:
    """Rows = joints, columns = ``signals`` = [(series key, label, unit)]."""
    n = next(iter(runs.values()))["q"].shape[1]
    fig, axes = _figure(n, len(signals), title)
    for j in range(n):
        for c, (key, label, unit) in enumerate(signals):
            _lines(
                axes[j, c], runs, lambda s, k=key, j=j: s[k][:, j], unit, f"{label}, joint {j + 1}"
            )
    axes[0, -1].legend(loc="upper right", fontsize="small")
    return fig


def _function_fig(runs, title: str) -> plt.Figure:
    n = next(iter(runs.values()))["q"].shape[1]
    fig, axes = _figure(n, 1, title)
    first = next(iter(runs.values()))
    for j in range(n):
        _lines(axes[j, 0], runs, lambda s, j=j: s["f_hat"][:, j], "rad/s²", f"f, f̂ joint {j + 1}")
        axes[j, 0].plot(first["t"], first["f"][:, j], color="k", lw=0.8, ls="--", label="true f")
    axes[0, 0].legend(loc="upper right", ncols=4, fontsize="small")
    return fig


def _error_fig(runs, title: str) -> plt.Figure:
    fig, axes = _figure(2, 1, title)
    _lines(axes[0, 0], runs, lambda s: function_error(s, "on"), "rad/s²", "‖f − f̂‖ on trajectory")
    _lines(axes[1, 0], runs, lambda s: function_error(s, "off"), "rad/s²",
           "mean ‖f − f̂‖ off trajectory")  # fmt: skip
    axes[0, 0].legend(loc="upper right", ncols=3, fontsize="small")
    return fig


def _theta_fig(runs, title: str) -> plt.Figure:
    layers = next(iter(runs.values()))["theta_layer_norm"].shape[1]
    cols = 2
    fig, axes = _figure((layers + 1 + 1) // cols, cols, title)
    flat = axes.ravel()
    _lines(flat[0], runs, lambda s: s["theta_norm"], "-", "‖θ̂‖ (all)")
    for layer in range(layers):
        _lines(flat[layer + 1], runs, lambda s, i=layer: s["theta_layer_norm"][:, i], "-",
               f"‖vec(v_{layer})‖")  # fmt: skip
    for i in range(layers + 1, len(flat)):  # hide spare panels, keep the time axis above them
        flat[i].set_visible(False)
        flat[i - cols].tick_params(labelbottom=True)
        flat[i - cols].set_xlabel("time t [s]")
    flat[0].legend(loc="upper right", fontsize="small")
    return fig


def _excitation_fig(runs, title: str) -> plt.Figure:
    fig, axes = _figure(2, 1, title)
    _lines(axes[0, 0], runs, lambda s: s["stack_lambda_min"], "-", "λmin(Σ Φ′ᵢᵀΦ′ᵢ)")
    _lines(axes[1, 0], runs, lambda s: s["gamma_eig_min"], "-", "eig(Γ): min (solid), max (dotted)")
    for law, s in runs.items():
        axes[1, 0].plot(s["t"], s["gamma_eig_max"], color=LAW_COLORS.get(law, "k"), lw=0.9, ls=":")
    for ax in axes[:, 0]:
        ax.set_yscale("log")
    axes[0, 0].legend(loc="lower right", fontsize="small")
    return fig


COMPARE_FIGURES = (
    ("tracking_error", lambda r, t: _joint_grid(r, f"{t}: tracking error", [("e", "e", "rad")])),
    (
        "input",
        lambda r, t: _joint_grid(r, f"{t}: input", [("u", "u", "rad/s²"), ("tau", "τ", "N m")]),
    ),
    ("f_vs_fhat", lambda r, t: _function_fig(r, f"{t}: true f and learned f̂ per joint")),
    (
        "function_error",
        lambda r, t: _error_fig(r, f"{t}: function error on and off the trajectory"),
    ),
    ("theta_norm", lambda r, t: _theta_fig(r, f"{t}: ‖θ̂‖ per layer")),
    ("excitation", lambda r, t: _excitation_fig(r, f"{t}: stack excitation and LS gain")),
)


def write_compare_figures(runs: dict[str, dict], out: str | Path, title: str) -> list[Path]:
    """The comparison figures of one scenario (``runs`` = {law: series}) as PNG in ``out``."""
    paths = []
    for stem, make in COMPARE_FIGURES:
        fig = make(runs, title)
        path = Path(out) / f"{stem}.png"
        save_figure(fig, path)
        plt.close(fig)
        paths.append(path)
    return paths
