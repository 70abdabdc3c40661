"""Matplotlib figures: the paper's Figs 1–4 (‖f − f̂‖ over time per law) and the comparison
figures of ``lbcl-mj compare`` (tracking, input, f and f̂, function errors, ‖θ̂‖, excitation).

Symbols, colours, dash patterns and the per-panel notes are :mod:`lbcl_mj.report.plotting`'s.
The off-trajectory error is e_OT(t) = mean over X_OT of ‖f − f̂‖ at time t, in the figures and
in the reports alike (whose rows are its RMS over time, min and final value).
"""

from __future__ import annotations

import io
from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager
from pathlib import Path

import matplotlib

matplotlib.use("Agg")  # headless: never open a window
import matplotlib.pyplot as plt
import numpy as np

from lbcl_mj.identify.bands import labels as band_labels
from lbcl_mj.io import save_figure
from lbcl_mj.laws import BASELINE, get_law
from lbcl_mj.report.cells import number
from lbcl_mj.report.plotting import (
    E_OT,
    E_OT_DEF,
    F_ERR,
    F_HAT,
    clip_transient,
    figure,
    level,
    lines,
    style,
)
from lbcl_mj.studies.paper import DRIFTS, LAWS
from lbcl_mj.studies.pool import in_background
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
    """f̂ per law and the true f per joint; a start-up spike of either is clipped and said."""
    n = next(iter(runs.values()))["q"].shape[1]
    fig, axes = figure(n, 1, title)
    first = next(iter(runs.values()))
    for j in range(n):
        true = (
            first["t"],
            first["f"][:, j],
            {"color": "k", "lw": 0.8, "ls": "--", "label": "true $f$"},
        )
        lines(
            axes[j, 0],
            runs,
            lambda s, j=j: s["f_hat"][:, j],
            UNIT,
            f"$f$, {F_HAT}, joint {j + 1}",
            also=[true],
        )
    axes[0, 0].legend(loc="upper right", ncols=4, fontsize="small")
    return fig


def _error_fig(runs, title: str, floors: dict | None = None) -> plt.Figure:
    """‖f − f̂‖ along the run and e_OT(t) per law, with what f̂ ≡ 0 would score (‖f‖ along the
    first law's run; mean ‖f‖ over X_OT) and, when given, the best fit θ*'s RMS floors."""
    fig, axes = figure(2, 1, title)
    first = next(iter(runs.values()))
    zero = {"color": "k", "lw": 1.0, "ls": "--", "label": rf"{F_HAT} $\equiv 0$"}
    window = _window(first["t"])
    on_zero = (first["t"], rolling_rms(np.linalg.norm(first["f"], axis=1), window), zero)
    lines(
        axes[0, 0],
        runs,
        lambda s: rolling_rms(function_error(s, "on"), window),
        UNIT,
        F_ERR + f", RMS over {ROLLING:g} s",
        also=[on_zero],
    )
    lines(axes[1, 0], runs, lambda s: function_error(s, "off"), UNIT, E_OT_DEF)
    floors = floors or {}
    if "off_zero" in floors:
        axes[1, 0].axhline(floors["off_zero"], **zero)
    if "on" in floors:
        best = {"color": "0.25", "lw": 0.9, "ls": ":"}
        axes[0, 0].axhline(floors["on"], label=r"best fit $\theta^*$ (RMS)", **best)
        axes[1, 0].axhline(floors["off"], label=r"best fit $\theta^*$ (RMS)", **best)
    for ax in axes[:, 0]:
        ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0, fontsize="small")
    return fig


ROLLING = 2.0  # [s] the window of the function error's running RMS (a quarter of the circle)


def _window(t: np.ndarray) -> int:
    """The running RMS's window in samples of the time grid ``t``."""
    dt = float(t[1] - t[0]) if len(t) > 1 else 1.0
    return max(1, round(ROLLING / dt))


def rolling_rms(y: np.ndarray, window: int) -> np.ndarray:
    """The RMS of ``y`` over the last ``window`` samples (fewer at the start), at every sample;
    NaN samples count as missing."""
    ok = np.isfinite(y)
    sq = np.cumsum(np.where(ok, y * y, 0.0))
    cnt = np.cumsum(ok)
    sq_w = sq - np.concatenate([np.zeros(window), sq[:-window]])[: len(y)]
    cnt_w = cnt - np.concatenate([np.zeros(window, dtype=cnt.dtype), cnt[:-window]])[: len(y)]
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.sqrt(np.where(cnt_w > 0, sq_w / np.maximum(cnt_w, 1), np.nan))


def _theta_fig(runs, title: str) -> plt.Figure:
    """‖θ̂‖ and each layer's (the DNN's laws; a model of one block, the RBF comparator, in
    the ‖θ̂‖ panel only); the legend in the spare panel, never over a curve."""
    layers = max(s["theta_layer_norm"].shape[1] for s in runs.values())
    layered = {law: s for law, s in runs.items() if s["theta_layer_norm"].shape[1] == layers}
    cols = 2
    rows = (layers + 1) // cols + 1  # one panel more than the curves: the legend's
    fig, axes = figure(rows, cols, title)
    flat = axes.ravel()
    lines(flat[0], runs, lambda s: s["theta_norm"], "-", r"$\|\hat{\theta}\|$ (all)")
    for layer in range(layers):
        lines(
            flat[layer + 1],
            layered,
            lambda s, i=layer: s["theta_layer_norm"][:, i],
            "-",
            rf"$\|\mathrm{{vec}}(\hat{{V}}_{layer})\|$",
        )
    handles, names = flat[0].get_legend_handles_labels()
    spare = flat[layers + 1 :]
    for i, ax in enumerate(spare):  # keep the time axis on the panel above each spare one
        ax.set_visible(False)
        above = flat[layers + 1 + i - cols]
        above.tick_params(labelbottom=True)
        above.set_xlabel("time t [s]")
    holder = spare[0]
    holder.set_visible(True)
    holder.axis("off")
    holder.legend(handles, names, loc="center", fontsize="small", title="law")
    return fig


def _input_fig(runs, title: str) -> plt.Figure:
    """2 × 2: u of the baseline per joint, and ‖u − u_baseline‖ per other law; τ likewise —
    the laws' inputs nearly coincide, so their curves alone would show one line four times,
    and the differences' norms read alike for any number of joints."""
    base_law = BASELINE if BASELINE in runs else next(iter(runs))
    base = runs[base_law]
    others = {law: s for law, s in runs.items() if law != base_law}
    n, name = base["q"].shape[1], style(base_law)["label"]
    fig, axes = figure(2, 2, title)
    colors = plt.cm.viridis(np.linspace(0.0, 0.8, n))  # joints: not the laws' colours
    for row, (key, sym, unit) in enumerate((("u", "$u$", UNIT), ("tau", r"$\tau$", "N m"))):
        ax = axes[row, 0]
        for j in range(n):
            ax.plot(base["t"], base[key][:, j], lw=0.9, color=colors[j], label=f"joint {j + 1}")
        ax.set_ylabel(f"{sym} ({name}) [{unit}]")
        ax.grid(alpha=0.3)
        note = clip_transient(ax, [(base["t"], base[key][:, j]) for j in range(n)])
        if note:
            ax.set_title(note, loc="left", fontsize="x-small", color="0.3")
        ax.legend(loc="upper right", fontsize="small", ncols=min(n, 4))
        lines(
            axes[row, 1],
            others,
            lambda s, k=key: np.linalg.norm(s[k] - base[k], axis=1),
            unit,
            f"‖{sym} − {sym} of {name}‖",
        )
        axes[row, 1].legend(loc="upper right", fontsize="small")
    return fig


def _excitation_fig(runs, title: str, lambda_e: float, bounds: tuple[float, float]) -> plt.Figure:
    """λmin of the stack against λ_e, and Γ's extreme eigenvalues between its bounds (D3), on
    log axes; values ≤ 0 (a rank-deficient stack) cannot be drawn there, and the panel says so.
    Each legend right of its panel, never over a curve (matplotlib's loc="best" searched the
    10 000-point curves for a place, a fifth of the figure's time)."""
    fig, axes = figure(2, 1, title)
    stacked = {law: s for law, s in runs.items() if get_law(law).has_stack}
    ax = axes[0, 0]
    for law, s in stacked.items():  # solid: a dash pattern on a sample-and-hold is a forest
        st = style(law)
        ax.plot(s["t"], s["stack_lambda_min"], color=st["color"], lw=0.9, label=st["label"])
    ax.set_ylabel(r"$\lambda_{min}(\Sigma_i\,\Phi_i'^T\Phi_i')$ [-]")
    ax.grid(alpha=0.3)
    level(ax, lambda_e, rf"$\lambda_e$ = {lambda_e:g} (FE)")
    notes = []
    without = [style(law)["label"] for law in runs if law not in stacked]
    if without:
        notes.append(f"{', '.join(without)}: no stack term (γ1 = 0), no curve")
    shares = []
    for law, s in stacked.items():
        v = s["stack_lambda_min"][np.isfinite(s["stack_lambda_min"])]
        if len(v) and np.any(v <= 0):
            shares.append(f"{style(law)['label']} {100 * np.mean(v <= 0):.0f} %")
    if shares:
        notes.append(
            "λmin ≤ 0 (a rank-deficient stack; not drawn on the log axis), share of the "
            "samples: " + ", ".join(shares)
        )
    if notes:
        ax.set_title("\n".join(notes), loc="left", fontsize="x-small", color="0.3")
    ax = axes[1, 0]
    for law, s in runs.items():
        st = style(law)
        ax.plot(s["t"], s["gamma_eig_min"], color=st["color"], lw=1.4, ls="-", label=st["label"])
        ax.plot(s["t"], s["gamma_eig_max"], color=st["color"], lw=0.9, ls=":")
    ax.set_ylabel("eig(Γ) [-]")
    ax.grid(alpha=0.3)
    level(ax, bounds[0], rf"$\lambda_{{\Gamma,\min}}$ = {bounds[0]:g}")
    level(ax, bounds[1], rf"$\lambda_{{\Gamma,\max}}$ = {bounds[1]:g}", color="0.4")
    ax.plot([], [], color="k", lw=1.4, ls="-", label="min eig(Γ): solid")
    ax.plot([], [], color="k", lw=0.9, ls=":", label="max eig(Γ): dotted")
    for ax in axes[:, 0]:
        ax.set_yscale("log")
        ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0, fontsize="small")
    return fig


def compare_figure_makers(
    runs: dict[str, dict],
    title: str,
    lambda_e: float,
    gamma_bounds: tuple[float, float],
    floors: dict[str, float] | None = None,
    events: Sequence[tuple[float, str]] = (),
) -> dict[str, Callable[[], plt.Figure]]:
    """What draws each comparison figure of one scenario (``runs`` = {law: series}), by file
    stem; ``lambda_e`` and ``gamma_bounds`` (λ_Γ,min, λ_Γ,max) are drawn on the
    excitation figure, ``floors`` ({"on", "off"}: the best fit θ*'s RMS errors; "off_zero":
    mean ‖f‖ over X_OT) on the function errors, ``events`` ((t [s], words): a payload, a
    disturbance) as vertical markers on every time axis."""
    makers = _time_makers(runs, title, lambda_e, gamma_bounds, floors)
    if not events:
        return makers
    return {stem: (lambda make=make: marked(make(), events)) for stem, make in makers.items()}


def marked(fig: plt.Figure, events: Sequence[tuple[float, str]]) -> plt.Figure:
    """``fig`` with a vertical marker at each event's time on every axis that has curves, the
    event named once, at the top of the first."""
    axes = [ax for ax in fig.axes if ax.lines]
    for k, ax in enumerate(axes):
        for t, words in events:
            ax.axvline(t, color="0.15", lw=0.9, ls=(0, (4, 2, 1, 2)), zorder=0.5)
            if k == 0:
                ax.annotate(words, (t, 1.0), xycoords=("data", "axes fraction"), xytext=(3, -3),
                            textcoords="offset points", va="top", fontsize="x-small",
                            color="0.15")  # fmt: skip
    return fig


def _time_makers(runs, title, lambda_e, gamma_bounds, floors) -> dict[str, Callable]:
    return {
        "tracking_error": lambda: _joint_grid(
            runs, f"{title}: tracking error", [("e", "$e$", "rad")]
        ),
        "input": lambda: _input_fig(
            runs, f"{title}: input, and each law's difference to the baseline"
        ),
        "f_vs_fhat": lambda: _function_fig(
            runs, f"{title}: true $f$ and learned {F_HAT} per joint"
        ),
        "function_error": lambda: _error_fig(
            runs, f"{title}: function error along and off the run", floors
        ),
        "theta_norm": lambda: _theta_fig(runs, rf"{title}: $\|\hat{{\theta}}\|$ per layer"),
        "excitation": lambda: _excitation_fig(
            runs, f"{title}: stack excitation and LS gain", lambda_e, gamma_bounds
        ),
    }


def compare_figures(*args, **kwargs) -> dict[str, plt.Figure]:
    """The comparison figures themselves (:func:`compare_figure_makers`' arguments)."""
    return {stem: make() for stem, make in compare_figure_makers(*args, **kwargs).items()}


def write_compare_figures(
    runs: dict[str, dict],
    out: str | Path,
    title: str,
    lambda_e: float,
    gamma_bounds: tuple[float, float],
    floors: dict[str, float] | None = None,
) -> list[Path]:
    """:func:`compare_figures` as PNG in ``out``; return their paths."""
    makers = compare_figure_makers(runs, title, lambda_e, gamma_bounds, floors)
    return [_save(make(), Path(out) / f"{stem}.png") for stem, make in makers.items()]


def warm_fonts() -> None:
    """Draw one small figure with text and mathtext, off screen: matplotlib loads its fonts and
    mathtext's on first use, and processes forked afterwards inherit them loaded."""
    fig, ax = plt.subplots(figsize=(2, 2), layout="constrained")
    ax.plot([0.0, 1.0], [0.0, 1.0], label=rf"{F_HAT} $\lambda_{{min}}$")
    ax.set_ylabel(r"$\|\hat{\theta}\|$ [rad/s²]")
    ax.legend(fontsize="small")
    fig.suptitle("warm")
    fig.savefig(io.BytesIO(), format="png", dpi=120)
    plt.close(fig)


_DRAWING: dict[str, tuple[Callable[[], plt.Figure], Path]] = {}  # what in_parallel's workers draw
SLOWEST = (
    "where_data",
    "input",
    "excitation",
    "theta_norm",
)  # drawn first: about twice the others' time each


def _draw(stem: str) -> Path:
    make, path = _DRAWING[stem]
    return _save(make(), path)


@contextmanager
def in_parallel(
    makers: dict[str, Callable[[], plt.Figure]], out: str | Path, workers: int
) -> Iterator[Callable[[], list[Path]]]:
    """Draw ``makers`` into ``out`` as ``<stem>.png`` on ``workers`` forked processes (each
    inherits the data the makers close over; nothing is pickled but the stems), the slowest
    first, while the caller does its own work; yields ``paths()``, which waits for them and
    returns them in ``makers``' order (studies/pool.py's :func:`in_background`)."""
    _DRAWING.clear()
    _DRAWING.update({stem: (make, Path(out) / f"{stem}.png") for stem, make in makers.items()})
    order = sorted(makers, key=lambda stem: stem not in SLOWEST)
    try:
        with in_background(_draw, order, workers) as drawn:

            def paths() -> list[Path]:
                by_stem = dict(zip(order, drawn(), strict=True))
                return [by_stem[stem] for stem in makers]

            yield paths
    finally:
        _DRAWING.clear()


def band_figure(runs: dict[str, list[dict]], oracle: dict, title: str) -> plt.Figure:
    """Error against distance from the data (identify/bands.py), each band drawn over its own
    range of distances (unequal bands, not joined: a band is a mean over its points): one
    segment per law (median over seeds of the mean ‖f − f̂‖ at the end of the run), f̂ ≡ 0
    dashed, the oracles θ* (Ω) and θ*_traj (the curve) in colours of their own; the legend
    beside the axes."""
    from matplotlib.lines import Line2D

    first = next(iter(oracle["per_law"].values()))
    edges = list(first["band_edges"])
    lo = [0.0, *edges]
    hi = [*edges, edges[-1] + (edges[-1] - (edges[-2] if len(edges) > 1 else 0.0))]
    mid = [(a + b) / 2 for a, b in zip(lo, hi, strict=True)]
    names = band_labels(tuple(edges))
    traj = next(iter(oracle.get("trajectory", {}).get("per_law", {}).values()), None)
    fig, ax = plt.subplots(figsize=(8, 4.2), layout="constrained")
    handles, top = [], 0.0

    def segments(values, color, ls, lw, marker, label) -> None:
        nonlocal top
        ax.hlines(values, lo, hi, colors=color, linestyles=ls, lw=lw)
        if marker:
            ax.plot(mid, values, ls="none", marker=marker, color=color)
        handles.append(Line2D([], [], color=color, ls=ls, lw=lw, marker=marker, label=label))
        top = max(top, *values)

    for law, ms in runs.items():
        st = style(law)
        values = [median([m[f"f_band{i}"] for m in ms]) for i in range(len(lo))]
        segments(values, st["color"], st["ls"], 1.6, "o", st["label"])
    lead = next(iter(runs.values()))[0]
    zero = [lead[f"f_band{i}_zero"] for i in range(len(lo))]
    segments(zero, "k", "--", 1.0, "", rf"{F_HAT} $\equiv 0$")
    star = [first[f"oracle_band{i}"] for i in range(len(lo))]
    segments(star, ORACLE_COLOR, ":", 1.4, "s", r"oracle $\theta^*$ (fit on Ω)")
    if traj is not None:
        curve = [traj[f"oracle_band{i}"] for i in range(len(lo))]
        segments(curve, CURVE_COLOR, ":", 1.4, "^", r"$\theta^*_{traj}$ (fit on the curve)")
    ax.set_xticks([*lo, hi[-1]], [f"{v:g}" for v in lo] + [""])
    ax.set_xlim(0.0, hi[-1])
    ax.set_ylim(0.0, 1.15 * top if top > 0 else 1.0)
    for a, b, name in zip(lo, hi, names, strict=True):
        ax.annotate(name, ((a + b) / 2, 0.97), xycoords=("data", "axes fraction"), ha="center",
                    va="top", fontsize="small", color="0.3")  # fmt: skip
    ax.set_xlabel("distance of the test point from the visited states [half-widths of Ω]")
    ax.set_ylabel(F_ERR + f" at the end [{UNIT}]")
    ax.grid(alpha=0.3)
    ax.legend(handles=handles, fontsize="small", loc="upper left", bbox_to_anchor=(1.01, 1.0))
    ax.set_title(f"{title}: where f is learned")
    return fig


def state_pairs(visited: np.ndarray) -> list[tuple[int, int]]:
    """The four coordinate pairs of X = [q; q̇] the data figure shows: for n = 2, (q1, q2),
    (q̇1, q̇2), (q1, q̇1), (q2, q̇2); for n > 2 the same of the two joints whose visited
    positions spread most."""
    n = visited.shape[1] // 2
    if n == 1:
        return [(0, 1)]
    finite = visited[np.all(np.isfinite(visited), axis=1)]
    spread = np.ptp(finite[:, :n], axis=0) if len(finite) else np.zeros(n)
    a, b = sorted(np.argsort(-spread, kind="stable")[:2].tolist())
    return [(a, b), (n + a, n + b), (a, n + a), (b, n + b)]


def data_figure(data: dict, title: str) -> plt.Figure:
    """Where the data are: per pair of state coordinates, Ω's box, the test points by band
    (distance from the visited states in all 2n coordinates), each coloured by its band's mean
    ‖f − f̂(T)‖ (one scale for every panel), and the visited states as a black line — a 2-D
    shadow of the 2n-D state: a point near the line here may be far from it in the other
    coordinates, which its band says."""
    visited, X, band = data["visited"], data["X"], data["band"]
    means = np.array([data["error"][band == i].mean() if np.any(band == i) else np.nan
                      for i in range(len(data["edges"]) + 1)])  # fmt: skip
    n = X.shape[1] // 2
    names = [f"$q_{{{i + 1}}}$" for i in range(n)] + [rf"$\dot q_{{{i + 1}}}$" for i in range(n)]
    units = ["rad"] * n + ["rad/s"] * n
    pairs = state_pairs(visited)
    cols = 2 if len(pairs) > 1 else 1
    rows = (len(pairs) + cols - 1) // cols
    fig, axes = plt.subplots(
        rows, cols, figsize=(9, 3.6 * rows + 0.6), layout="constrained", squeeze=False
    )
    top = float(np.nanmax(means)) if np.any(np.isfinite(means)) else 1.0
    cmap, norm = matplotlib.colormaps["viridis"], matplotlib.colors.Normalize(0.0, top)
    for ax, (i, j) in zip(axes.flat, pairs, strict=False):
        lo, hi = data["lo"], data["hi"]
        ax.add_patch(plt.Rectangle((lo[i], lo[j]), hi[i] - lo[i], hi[j] - lo[j], fill=False,
                                   ec="0.4", lw=1.0, ls="--"))  # fmt: skip
        for k in range(len(means) - 1, -1, -1):  # far bands first: the near ones on top
            pts = band == k
            if np.any(pts):  # one colour per band: a line of markers, cheaper than a scatter
                ax.plot(X[pts, i], X[pts, j], ls="none", marker="o", mec="none",
                        ms=MARKER[min(k, 3)], color=cmap(norm(means[k])))  # fmt: skip
        ax.plot(visited[:, i], visited[:, j], color="k", lw=0.6, alpha=0.8)
        ax.set_xlabel(f"{names[i]} [{units[i]}]")
        ax.set_ylabel(f"{names[j]} [{units[j]}]")
        pad = 0.05 * max(hi[i] - lo[i], hi[j] - lo[j])
        ax.set_xlim(lo[i] - pad, hi[i] + pad)
        ax.set_ylim(lo[j] - pad, hi[j] + pad)
    for ax in list(axes.flat)[len(pairs) :]:
        ax.axis("off")
    bar = fig.colorbar(matplotlib.cm.ScalarMappable(norm, cmap), ax=axes, shrink=0.8)
    label = style(data["law"])["label"]
    bar.set_label(F_ERR + f" at the end, its band's mean [{UNIT}] ({label})")
    words = [
        f"{name}: {number(value, '.3g')} ({int(np.sum(band == k))} pts)"
        for k, (name, value) in enumerate(
            zip(band_labels(tuple(data["edges"])), means, strict=True)
        )
    ]
    fig.supxlabel("each band's mean error (distance from the visited states, half-widths of Ω):\n"
                  + ", ".join(words), fontsize="small")  # fmt: skip
    fig.suptitle(f"{title}: where the data are — visited states (black), Ω (dashed), test "
                 "points by error")  # fmt: skip
    return fig


MARKER = (3.8, 2.8, 2.0, 1.4)  # [pt] the data figure's marker size by band, near to far

ORACLE_COLOR = "#8c564b"  # θ* in the band figure (no law's colour)
CURVE_COLOR = "#bcbd22"  # θ*_traj
