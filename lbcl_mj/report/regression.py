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

from lbcl_mj.io import save_figure, write_json, write_text
from lbcl_mj.regression import LAWS
from lbcl_mj.studies.regression import Regression

COLS = (
    ("f_dist_initial", "‖Φ(θ̂(0)) − Φ(θ*)‖"),
    ("f_dist_final", "‖Φ(θ̂(T)) − Φ(θ*)‖"),
    ("rms_f", "RMS ‖f − f̂‖ on x(t)"),
    ("rms_f_offtraj", "RMS off-traj"),
    ("f_off_err_final", "off-traj at T"),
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
        rows.append(f"| {law} | " + " | ".join(cells) + f" | {div}/{len(runs[law])} |")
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


def _figure(series: dict[str, dict]):
    fig, axes = plt.subplots(1, 3, figsize=(13, 3.6), constrained_layout=True)
    for law, s in series.items():
        for ax, key in zip(axes, ("f_dist", "f_err", "f_off_err"), strict=True):
            ax.plot(s["t"], s[key], label=law, lw=1)
    for ax, title in zip(
        axes,
        (
            "mean ‖Φ(θ̂) − Φ(θ*)‖ off-traj [rad/s²]",
            "‖f − f̂‖ on x(t) [rad/s²]",
            "mean ‖f − f̂‖ off-traj [rad/s²]",
        ),
        strict=True,
    ):
        ax.set_title(title)
        ax.set_xlabel("t [s]")
        ax.set_yscale("log")
    axes[0].legend()
    return fig
