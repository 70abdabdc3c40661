"""How a number is written in a report, a table or the console — one home for every cell.

Undefined quantities (None, NaN: a law without a stack has no stack λmin, an empty series no
RMS) are written "n/a", never "nan" or 0; a value that rounds to zero is written without a
sign ("0.0 %", not "−0.0 %").
"""

from __future__ import annotations

import math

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
