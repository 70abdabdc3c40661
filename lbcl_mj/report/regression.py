"""The regression study's report (``lbcl-mj regress``): a
:class:`~lbcl_mj.studies.regression.Regression` as ``report.md`` (median over seeds), a figure
of the function distance to θ* and the function errors over time (first seed), and
``results.json``.
"""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

from lbcl_mj.identify.regression import LABELS, LAWS
from lbcl_mj.io import save_figure, write_json, write_text
from lbcl_mj.studies.regression import Regression

COLS = (  # every one in rad/s²
    ("f_dist_initial", "‖Φ(θ̂(0)) − Φ(θ*)‖ [rad/s²]"),
    ("f_dist_final", "‖Φ(θ̂(T)) − Φ(θ*)‖ [rad/s²]"),
    ("rms_f", "RMS ‖f − f̂‖ on x(t) [rad/s²]"),
    ("rms_f_offtraj", "RMS of e_OT(t) [rad/s²]"),
    ("f_off_err_final", "e_OT(T) [rad/s²]"),
)


def write_regression(reg: Regression, out: str | Path) -> None:
    """results.json, regression_errors.png and report.md into ``out``."""
    out, sc = Path(out), reg.scenario
    write_json(
        out / "results.json",
        {
            "scenario": sc.to_dict(),
            "seeds": reg.seeds,
            "runs": reg.runs,
            "oracle": {
                "theta": reg.theta_star,
                "rms_train": reg.rms_train,
                "offtraj": reg.offtraj_floor,
            },
        },
    )
    fig = _figure(reg.series)
    save_figure(fig, out / "regression_errors.png")
    plt.close(fig)
    write_text(
        out / "report.md", _report(sc, reg.seeds, reg.runs, reg.rms_train, reg.offtraj_floor)
    )


def _report(sc, seeds, runs, rms_train: float, floor: float) -> str:
    head = "| law | " + " | ".join(label for _, label in COLS) + " | diverged |"
    rows = [head, "|---" * (len(COLS) + 2) + "|"]
    for law in LAWS:
        cells = [f"{np.median([r[k] for r in runs[law]]):.4g}" for k, _ in COLS]
        div = sum(r["diverged"] for r in runs[law])
        name = LABELS.get(law, law)
        rows.append(f"| {name} | " + " | ".join(cells) + f" | {div}/{len(runs[law])} |")
    return "\n".join(
        [
            f"# {sc.name}: the regression setting (Sec. II)",
            "",
            sc.description,
            "",
            f"Median over seeds {seeds[0]}–{seeds[-1]}; θ* = oracle fit (training RMS "
            f"{rms_train:.3g}; off-trajectory floor {floor:.4g} rad/s²).",
            "",
            *rows,
            "",
            "![errors](regression_errors.png)",
            "",
        ]
    )


PANELS = (  # (series key, y label); every one in rad/s², on a log axis
    ("f_dist", r"mean over $X_{OT}$ of $\|\Phi(\hat{\theta}) - \Phi(\theta^*)\|$"),
    ("f_err", r"$\|f - \hat{f}\|$ on $x(t)$"),
    ("f_off_err", r"$e_{OT}(t)$ = mean over $X_{OT}$ of $\|f - \hat{f}\|$"),
)


def _figure(series: dict[str, dict]):
    """The function distance to θ* and the function errors per law over time (first seed),
    in the style of the other figures (shared time axis, units, mathtext, grid)."""
    fig, axes = plt.subplots(
        1, len(PANELS), figsize=(14, 3.8), sharex=True, squeeze=False, layout="constrained"
    )
    for ax, (key, label) in zip(axes[0], PANELS, strict=True):
        for law, s in series.items():
            ax.plot(s["t"], s[key], lw=1.0, label=LABELS.get(law, law))
        ax.set_ylabel(f"{label} [rad/s²]")
        ax.set_xlabel("time t [s]")
        ax.set_yscale("log")
        ax.grid(alpha=0.3)
    axes[0, 0].legend(fontsize="small")
    fig.suptitle("The regression setting of Sec. II: distance to θ* and function errors")
    return fig
