"""What every figure shares: the laws' colours and line styles, the symbols, one line per law.

Symbols are matplotlib mathtext, so the hat of f̂ survives every font (a combining accent
does not). Each law has its own colour *and* dash pattern, and a panel whose laws' curves
coincide says so in words — otherwise three identical curves read as one law. A panel whose
first second dwarfs the rest is zoomed on the rest, and says so.
"""

from __future__ import annotations

import math

import matplotlib

matplotlib.use("Agg")  # headless: never open a window
import matplotlib.pyplot as plt
import numpy as np

from lbcl_mj.laws import LAWS

F_HAT = r"$\hat{f}$"
F_ERR = r"$\|f - \hat{f}\|$"
E_OT = r"$e_{OT}(t)$"  # mean over the test points X_OT of ‖f − f̂‖ (metrics.offtraj_error)
E_OT_DEF = E_OT + r" = mean over $X_{OT}$ of " + F_ERR
CLIP_AFTER = 1.0  # [s] a start-up transient this long may be clipped off a panel's y range
COINCIDE = 0.02  # curves closer than this fraction of a panel's height read as one line [-]


def style(law: str) -> dict[str, str]:
    """A law's colour, dash and legend label (its record, laws/family.py); black and solid,
    under its own name, for anything else (the regression setting's laws)."""
    rec = LAWS.get(law)
    if rec is None:
        return {"color": "k", "ls": "-", "label": law}
    return {"color": rec.color, "ls": rec.dash, "label": rec.label}


def figure(rows: int, cols: int, title: str):
    """A grid of panels sharing the time axis."""
    size = (5 * cols + 3, 2.6 * rows + 1)  # [in]
    fig, axes = plt.subplots(
        rows, cols, sharex=True, squeeze=False, figsize=size, layout="constrained"
    )
    fig.suptitle(title)
    for ax in axes[-1]:
        ax.set_xlabel("time t [s]")
    return fig, axes


def lines(ax, runs: dict, values, unit: str, label: str, also=()) -> None:
    """One line per law of ``values(series)`` on a shared time axis; coincident curves and a
    clipped transient are said in the panel. ``also``: reference curves (t, y, plot keywords)
    drawn first and counted when the transient is clipped (the true f beside f̂)."""
    ys = []
    for t, y, kw in also:
        ax.plot(t, y, **kw)
    for law, s in runs.items():
        y = values(s)
        ax.plot(s["t"], y, lw=0.9, **style(law))
        ys.append((law, s["t"], y))
    ax.set_ylabel(f"{label} [{unit}]")
    ax.grid(alpha=0.3)
    clipped = clip_transient(ax, [(t, y) for _, t, y in ys] + [(t, y) for t, y, _ in also])
    lo, hi = ax.get_ylim()
    shown = [(law, t, y[t >= CLIP_AFTER] if clipped else y) for law, t, y in ys]
    notes = [n for n in (coincident(shown, hi - lo), clipped) if n]
    if notes:
        ax.set_title("; ".join(notes), loc="left", fontsize="x-small", color="0.3")


def coincident(ys: list[tuple[str, np.ndarray, np.ndarray]], height: float) -> str | None:
    """ "… coincide" when every law's curve lies within :data:`COINCIDE` of the panel's
    ``height`` from the first one's (same time grid): drawn, they would look like one line."""
    if len(ys) < 2 or any(len(y) != len(ys[0][2]) or not len(y) for _, _, y in ys):
        return None
    gaps = np.concatenate([np.abs(y - ys[0][2]) for _, _, y in ys[1:]])
    gaps = gaps[np.isfinite(gaps)]  # where a curve is undefined (NaN) it is not compared
    worst = float(gaps.max()) if len(gaps) else math.inf
    if not (height > 0 and worst <= COINCIDE * height):
        return None
    which = "the three laws" if len(ys) == 3 else ", ".join(style(w)["label"] for w, _, _ in ys)
    if worst == 0:
        return f"{which} coincide exactly"
    return f"{which} coincide (within {100 * worst / height:.1g} % of the height)"


def clip_transient(
    ax,
    ys: list[tuple[np.ndarray, np.ndarray]],
    after: float = CLIP_AFTER,
) -> str | None:
    """If the first ``after`` seconds dwarf the rest, zoom on the rest; the note, or None."""
    late = np.concatenate([y[t >= after] for t, y in ys])
    full = np.concatenate([y for _, y in ys])
    late, full = late[np.isfinite(late)], full[np.isfinite(full)]
    if not len(late) or not len(full):
        return None
    lo, hi = np.percentile(late, [0.5, 99.5])
    span = max(hi - lo, 1e-12)
    if full.max() > hi + 2 * span or full.min() < lo - 2 * span:
        ax.set_ylim(lo - 0.15 * span, hi + 0.15 * span)
        return f"y zoomed: the first {after:g} s (transient) clipped"
    return None


def level(ax, y: float, text: str, color: str = "k") -> None:
    """A horizontal reference line, labelled in the legend."""
    ax.axhline(y, color=color, lw=0.9, ls="-.", label=text)
