"""Matplotlib figures: the paper's Figs 1–4 (‖f − f̂‖ over time per law) and the comparison
figures of ``lbcl-mj compare`` (tracking, input, f and f̂, function errors, ‖θ̂‖, excitation).

Symbols, colours, dash patterns and the per-panel notes are :mod:`lbcl_mj.report.plotting`'s.
The off-trajectory error is e_OT(t) = mean over X_OT of ‖f − f̂‖ at time t, in the figures and
in the reports alike (whose rows are its RMS over time, min and final value).
"""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")  # headless: never open a window
import matplotlib.pyplot as plt
import numpy as np

from lbcl_mj.identify.bands import labels as band_labels
from lbcl_mj.io import save_figure
from lbcl_mj.laws import get_law
from lbcl_mj.report.plotting import E_OT, E_OT_DEF, F_ERR, F_HAT, figure, level, lines, style
from lbcl_mj.studies.paper import DRIFTS, LAWS
from lbcl_mj.studies.stats import median

# (file stem, trajectory, series key, title)
PAPER_FIGURES = (
    ("fig1_circular_on_trajectory", "circular", "on", F_ERR + " along the run, circular reference"),
    ("fig2_sinusoid_on_trajectory", "sinusoid", "on", F_ERR + " along the run, sinusoidal one"),
    ("fig3_circular_off_trajectory", "circular", "off", E_OT_DEF + ", circular trajectory"),
    ("fig4_sinusoid_off_trajectory", "sinusoid", "off", E_OT_DEF + ", sinusoidal trajectory"),
)
UNIT = "rad/s²"  # of f, f̂ and their errors (ẍ = f + u)


def function_error(series: dict, which: str):
    """On-trajectory ‖f − f̂‖ per step, or the off-trajectory e_OT per step."""
    if which == "off":
        return series["f_off_err"]
    return np.linalg.norm(series["f"] - series["f_hat"], axis=1)


def paper_figure(series, traj: str, which: str, title: str, seed: int, t_delta: float):
    """One figure: a panel per drift (f1, f2), one line per law, shared time axis."""
    fig, axes = figure(len(DRIFTS), 1, f"{title} (seed {seed})")
    for ax, drift in zip(axes[:, 0], DRIFTS, strict=True):
        runs = {law: series[traj, drift, law] for law in LAWS}
        label = F_ERR if which == "on" else E_OT
        lines(ax, runs, lambda s: function_error(s, which), UNIT, f"{drift}: {label}")
        ax.axvline(t_delta, color="k", ls=":", lw=0.8, label="t_Δ (stack starts)")
    axes[0, 0].legend(loc="upper right", ncols=4, fontsize="small")
    return fig


def write_paper_figures(series, out: str | Path, seed: int, t_delta: float) -> list[Path]:
    """Write Figs 1–4 as PNG into ``out``; return their paths."""
    paths = []
    for stem, traj, which, title in PAPER_FIGURES:
        fig = paper_figure(series, traj, which, title, seed, t_delta)
        paths.append(_save(fig, Path(out) / f"{stem}.png"))
    return paths


def _save(fig, path: Path) -> Path:
    save_figure(fig, path)
    plt.close(fig)
    return path


# -- per-scenario comparison figures (lbcl-mj compare) -------------------------------------
def _joint_grid(runs, title: str, signals) -> plt.Figure:
    """Rows = joints, columns = ``signals`` = [(series key, label, unit)]."""
    n = next(iter(runs.values()))["q"].shape[1]
    fig, axes = figure(n, len(signals), title)
    for j in range(n):
        for c, (key, label, unit) in enumerate(signals):
            lines(
                axes[j, c], runs, lambda s, k=key, j=j: s[k][:, j], unit, f"{label}, joint {j + 1}"
            )
    axes[0, -1].legend(loc="upper right", fontsize="small")
    return fig


def _function_fig(runs, title: str) -> plt.Figure:
    n = next(iter(runs.values()))["q"].shape[1]
    fig, axes = figure(n, 1, title)
    first = next(iter(runs.values()))
    for j in range(n):
        lines(
            axes[j, 0], runs, lambda s, j=j: s["f_hat"][:, j], UNIT, f"$f$, {F_HAT}, joint {j + 1}"
        )
        axes[j, 0].plot(first["t"], first["f"][:, j], color="k", lw=0.8, ls="--", label="true $f$")
    axes[0, 0].legend(loc="upper right", ncols=4, fontsize="small")
    return fig


def _error_fig(runs, title: str) -> plt.Figure:
    fig, axes = figure(2, 1, title)
    lines(axes[0, 0], runs, lambda s: function_error(s, "on"), UNIT, F_ERR + " along the run")
    lines(axes[1, 0], runs, lambda s: function_error(s, "off"), UNIT, E_OT_DEF)
    axes[0, 0].legend(loc="upper right", ncols=3, fontsize="small")
    return fig


def _theta_fig(runs, title: str) -> plt.Figure:
    layers = next(iter(runs.values()))["theta_layer_norm"].shape[1]
    cols = 2
    fig, axes = figure((layers + 1 + 1) // cols, cols, title)
    flat = axes.ravel()
    lines(flat[0], runs, lambda s: s["theta_norm"], "-", r"$\|\hat{\theta}\|$ (all)")
    for layer in range(layers):
        lines(
            flat[layer + 1],
            runs,
            lambda s, i=layer: s["theta_layer_norm"][:, i],
            "-",
            rf"$\|\mathrm{{vec}}(\hat{{V}}_{layer})\|$",
        )
    for i in range(layers + 1, len(flat)):  # hide spare panels, keep the time axis above them
        flat[i].set_visible(False)
        flat[i - cols].tick_params(labelbottom=True)
        flat[i - cols].set_xlabel("time t [s]")
    flat[0].legend(loc="upper right", fontsize="small")
    return fig


def _excitation_fig(runs, title: str, lambda_e: float, bounds: tuple[float, float]) -> plt.Figure:
    """λmin of the stack against λ_e, and Γ's extreme eigenvalues between its bounds (D3)."""
    fig, axes = figure(2, 1, title)
    stacked = {law: s for law, s in runs.items() if get_law(law).has_stack}
    lines(
        axes[0, 0],
        stacked,
        lambda s: s["stack_lambda_min"],
        "-",
        r"$\lambda_{min}(\Sigma_i\,\Phi_i'^T\Phi_i')$",
    )
    level(axes[0, 0], lambda_e, rf"$\lambda_e$ = {lambda_e:g} (FE)")
    without = [style(law)["label"] for law in runs if law not in stacked]
    if without:
        note = f"{', '.join(without)}: no stack term (γ1 = 0), no curve"
        axes[0, 0].set_title(note, loc="right", fontsize="x-small", color="0.3")
    lines(axes[1, 0], runs, lambda s: s["gamma_eig_min"], "-", "eig(Γ): min, and max (thin)")
    for law, s in runs.items():
        axes[1, 0].plot(s["t"], s["gamma_eig_max"], color=style(law)["color"], lw=0.5)
    level(axes[1, 0], bounds[0], f"Γ's bounds λ_Γ,min = {bounds[0]:g}, λ_Γ,max = {bounds[1]:g}")
    axes[1, 0].axhline(bounds[1], color="k", lw=0.9, ls="-.")
    for ax in axes[:, 0]:
        ax.set_yscale("log")
        ax.legend(loc="best", fontsize="small")
    return fig


def compare_figures(
    runs: dict[str, dict], title: str, lambda_e: float, gamma_bounds: tuple[float, float]
) -> dict[str, plt.Figure]:
    """The comparison figures of one scenario (``runs`` = {law: series}) by file stem;
    ``lambda_e`` and ``gamma_bounds`` (λ_Γ,min, λ_Γ,max) are drawn on the excitation figure."""
    u = [("u", "$u$", UNIT), ("tau", r"$\tau$", "N m")]
    return {
        "tracking_error": _joint_grid(runs, f"{title}: tracking error", [("e", "$e$", "rad")]),
        "input": _joint_grid(runs, f"{title}: input", u),
        "f_vs_fhat": _function_fig(runs, f"{title}: true $f$ and learned {F_HAT} per joint"),
        "function_error": _error_fig(runs, f"{title}: function error along and off the run"),
        "theta_norm": _theta_fig(runs, rf"{title}: $\|\hat{{\theta}}\|$ per layer"),
        "excitation": _excitation_fig(
            runs, f"{title}: stack excitation and LS gain", lambda_e, gamma_bounds
        ),
    }


def write_compare_figures(
    runs: dict[str, dict],
    out: str | Path,
    title: str,
    lambda_e: float,
    gamma_bounds: tuple[float, float],
) -> list[Path]:
    """:func:`compare_figures` as PNG in ``out``; return their paths."""
    made = compare_figures(runs, title, lambda_e, gamma_bounds)
    return [_save(fig, Path(out) / f"{stem}.png") for stem, fig in made.items()]


def band_figure(runs: dict[str, list[dict]], oracle: dict, title: str) -> plt.Figure:
    """Error against distance from the data (identify/bands.py): one line per law (median over
    seeds of the mean ‖f − f̂‖ per band at the end of the run), f̂ ≡ 0 dashed, θ* dotted."""
    first = next(iter(oracle["per_law"].values()))
    names = band_labels(tuple(first["band_edges"]))
    x = np.arange(len(names))
    fig, ax = plt.subplots(figsize=(8, 4.2), layout="constrained")
    for law, ms in runs.items():
        ax.plot(
            x, [median([m[f"f_band{i}"] for m in ms]) for i in x], marker="o", lw=1.2, **style(law)
        )
    lead = next(iter(runs.values()))[0]
    ax.plot(
        x,
        [lead[f"f_band{i}_zero"] for i in x],
        color="k",
        ls="--",
        lw=1.0,
        label=rf"{F_HAT} $\equiv 0$",
    )
    ax.plot(
        x,
        [first[f"oracle_band{i}"] for i in x],
        color="0.35",
        ls=":",
        marker="s",
        lw=1.0,
        label=r"oracle $\theta^*$",
    )
    ax.set_xticks(x, names)
    ax.set_xlabel("distance of the test point from the visited states [half-widths of Ω]")
    ax.set_ylabel(F_ERR + f" at the end [{UNIT}]")
    ax.set_ylim(bottom=0)
    ax.grid(alpha=0.3)
    ax.legend(fontsize="small")
    ax.set_title(f"{title}: where f is learned")
    return fig


def write_band_figure(
    runs: dict[str, list[dict]], oracle: dict, out: str | Path, title: str
) -> Path:
    return _save(band_figure(runs, oracle, title), Path(out) / "band_errors.png")
