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
        for law in LAWS:
            s = series[traj, drift, law]
            ax.plot(
                s["t"],
                function_error(s, which),
                color=LAW_COLORS[law],
                lw=1.0,
                label=LAW_LABELS[law],
            )
        ax.axvline(t_delta, color="k", ls=":", lw=0.8, label="t_Δ (stack starts)")
        ax.set_ylabel(f"{drift}: error [N m]")
        ax.grid(alpha=0.3)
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
