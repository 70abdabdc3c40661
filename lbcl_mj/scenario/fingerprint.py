"""A scenario's fingerprint: SHA-256 of its resolved values and of its model's text.

Values, not formatting: two files that resolve to the same scenario have the same fingerprint;
the model is its file's exact text with every ``<include>`` inlined (``plant/mjcf.py``), so
editing an included file changes it too, and so does any change of a number, however
small. Sweeps keep results per fingerprint; the oracle's cache is keyed by it.
"""

from __future__ import annotations

import hashlib
import json
from collections.abc import Iterable
from pathlib import Path

from lbcl_mj.plant.mjcf import flatten
from lbcl_mj.scenario.parse import load_scenario
from lbcl_mj.scenario.schema import Scenario

# where it came from (the values hold the changes), and the tuned gains, which change no run
# of the file (schema.TunedConfig): writing them keeps every cache and sweep result valid
IGNORED = ("source", "notes", "changes", "tuned")


def _pruned(values: dict, defaults: dict) -> dict:
    """``values`` without the entries equal to ``defaults``' (recursively, section by
    section): a key added to the schema later, at its default, leaves every fingerprint — and
    so every cached θ*, tuning and sweep result — as it was."""
    out = {}
    for key, value in values.items():
        default = defaults.get(key, _MISSING)
        if isinstance(value, dict) and isinstance(default, dict):
            inner = _pruned(value, default)
            if inner:
                out[key] = inner
        elif value != default:
            out[key] = value
    return out


_MISSING = object()


def fingerprint(scenario: str | Path | Scenario, ignore: Iterable[str] = ()) -> str:
    """16 hex digits of SHA-256 over the resolved scenario (a file, or one in memory; less
    ``ignore``d top-level keys and the values at their schema defaults) and its model."""
    sc = scenario if isinstance(scenario, Scenario) else load_scenario(scenario)
    skip = set(IGNORED) | set(ignore)
    values = {k: v for k, v in sc.to_dict().items() if k not in skip}
    values = _pruned(values, Scenario().to_dict())
    model = flatten(sc.model_path())
    return hashlib.sha256((json.dumps(values, sort_keys=True) + model).encode()).hexdigest()[:16]
