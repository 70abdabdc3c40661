"""How a number is written in a report, a table, a CSV or the console — one home for every cell.

Undefined quantities (None, NaN: a law without a stack has no stack λmin, an empty series no
RMS) are written "n/a", never "nan" or 0; a value that rounds to zero is written without a
sign ("0.0 %", not "−0.0 %").
"""

from __future__ import annotations

import csv
import io
import math

import numpy as np

from lbcl_mj.studies.stats import wilson

NA = "n/a"


def defined(x: float | None) -> bool:
    return x is not None and not (isinstance(x, float) and math.isnan(x))


def number(x: float | None, spec: str = ".4g") -> str:
    """``x`` in ``spec``; "n/a" when undefined; no sign on a zero."""
    if not defined(x):
        return NA
    text = format(x, spec)
    return text[1:] if text.startswith("-") and float(text) == 0 else text


def percent(x: float | None, digits: int = 1) -> str:
    """A fraction as a percentage ("59.5 %"); "n/a" when undefined; no sign on a zero."""
    return NA if not defined(x) else f"{number(100 * x, f'.{digits}f')} %"


def spread(
    median: float | None,
    q25: float | None = None,
    q75: float | None = None,
    n: int = 1,
    spec: str = ".4g",
    pct: bool = False,
    ci: tuple[float, float] | None = None,
    digits: int = 1,
) -> str:
    """A value over seeds, the one way every report writes it: "m [q25, q75]" over several
    seeds (with " CI lo–hi" when a bootstrap interval is given), "m" for one; percentages with
    ``pct``; "n/a" when undefined."""
    f = (lambda x: percent(x, digits)) if pct else (lambda x: number(x, spec))
    if n <= 1 or not defined(median):
        return f(median)
    text = f"{f(median)} [{f(q25)}, {f(q75)}]"
    return text if ci is None else f"{text} CI {f(ci[0])}–{f(ci[1])}"


def csv_text(header: list[str], rows: list[list]) -> str:
    """A CSV table (``\\n`` line ends), the one writer of every report's .csv."""
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(header)
    w.writerows(rows)
    return buf.getvalue()


def count(k: int, n: int, short: bool = False) -> str:
    """ "4/10 (Wilson 95 %: 17–69 %)": a count of runs with its interval (studies/stats.py);
    ``short``: "4/10 [17–69 %]", for a wide table."""
    lo, hi = wilson(k, n)
    if n == 0:
        return f"{k}/{n}"
    if short:
        return f"{k}/{n} [{100 * lo:.0f}–{100 * hi:.0f} %]"
    return f"{k}/{n} (Wilson 95 %: {100 * lo:.0f}–{100 * hi:.0f} %)"


def recovered(
    times: list[float | None], short: bool = False, word: str = "recovered", nothing=None
) -> str:
    """Runs that recovered after their event (None: not within the run), and their median
    time (metrics.recovery_metrics: ``event_settled_s``, or the first dip); ``nothing``: per
    run, whether it had learned nothing to recover (said, not counted as a recovery)."""
    nothing = nothing or [False] * len(times)
    if all(nothing):
        return f"no learning to recover ({len(times)}/{len(times)})"
    back = [t for t, z in zip(times, nothing, strict=True) if t is not None and not z]
    learned = sum(not z for z in nothing)
    tail = f"; {len(times) - learned} with no learning to recover" if learned < len(times) else ""
    if not back:
        return f"not {word} (0/{learned}){tail}"
    return f"{count(len(back), learned, short)}, median {float(np.median(back)):.3g} s{tail}"
