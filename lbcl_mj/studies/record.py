"""A scenario's multi-seed record: what a comparison over many seeds found, kept beside the
scenario file (``NAME.record.json``) so that a one-seed comparison — the main job — can show
its numbers with the intervals only many seeds give.

``lbcl-mj compare SCENARIO --seeds 10 --record`` writes it (at least :data:`MIN_SEEDS` seeds):
per law and seed, published and tuned, the metrics of :data:`KEYS`. A record is shown only
for the scenario it was made from — the same fingerprint (scenario/fingerprint.py) and the
same tuning (its Γ(0) scales) — and says whether the code that made it is this one (the job
store's code hash, studies/store.py): a record made by other code is shown, marked so, with
the command that refreshes it. A record that cannot be read is ignored with a note naming the
file; it never stops a comparison.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from lbcl_mj.io import write_json
from lbcl_mj.scenario import Scenario
from lbcl_mj.scenario.fingerprint import fingerprint

FORMAT = 1
MIN_SEEDS = 5  # fewer seeds give no interval worth keeping
KEYS = ("f_band0", "f_band_omega", "rms_f", "f_band0_zero")  # what the reports read of it


def record_path(sc: Scenario) -> Path | None:
    """Where ``sc``'s record lives: beside its file, wherever the command runs from (a shipped
    scenario's ``source`` is its name in the checkout, not a path from the working folder);
    None for a scenario without a file."""
    source = str(sc.source or "")
    if not source.endswith(".toml"):
        return None
    return Path(sc.base_dir or ".") / Path(source).with_suffix(".record.json").name


def make_record(cmp, code: str) -> dict[str, Any]:
    """The record of a comparison (studies/compare.Comparison) with its tuned runs;
    ``code``: the hash of the code that made it."""
    if len(cmp.seeds) < MIN_SEEDS:
        raise ValueError(f"a record needs at least {MIN_SEEDS} seeds, got {len(cmp.seeds)}")
    if not cmp.tuned or cmp.tuning is None:
        raise ValueError("a record needs the tuned runs (a comparison with its tuning)")

    def keep(ms: list[dict]) -> list[dict[str, float]]:
        return [{k: m[k] for k in KEYS} for m in ms]

    return {
        "format": FORMAT,
        "fingerprint": fingerprint(cmp.scenario),
        "scale": cmp.tuning["scale"],
        "code": code,
        "seeds": list(cmp.seeds),
        "laws": {
            law: {
                "published": None if law in cmp.tuned_only else keep(cmp.runs[law]),
                "tuned": keep(cmp.tuned[law]),
            }
            for law in cmp.laws
        },
    }


def write_record(cmp, code: str) -> Path:
    """Write ``cmp``'s record beside its scenario (atomically); its path."""
    path = record_path(cmp.scenario)
    if path is None:
        raise ValueError("a scenario held in memory has no file to keep a record beside")
    write_json(path, make_record(cmp, code))
    return path


def read_record(sc: Scenario, scale: dict[str, float] | None, code: str) -> dict[str, Any]:
    """``sc``'s record as the reports show it: {"record": the record or None, "note": why
    there is none or how far to trust it, "path"}. ``scale``: the tuning in use."""
    path = record_path(sc)
    out: dict[str, Any] = {"record": None, "note": None, "path": path and str(path)}
    if path is None or not path.is_file():
        return out
    try:
        rec = json.loads(path.read_text(encoding="utf-8"))
        ok = rec.get("format") == FORMAT and isinstance(rec.get("laws"), dict)
    except (OSError, ValueError, AttributeError) as exc:
        out["note"] = f"{path}: not a readable record ({exc}); ignored"
        return out
    if not ok:
        out["note"] = f"{path}: not a record of format {FORMAT}; ignored"
    elif sc.changes:
        out["note"] = f"{path} is of the file as written, not with --set; not shown"
    elif rec.get("fingerprint") != fingerprint(sc):
        out["note"] = f"{path}: made from another version of the scenario; not shown"
    elif scale is not None and rec.get("scale") != dict(scale):
        out["note"] = f"{path}: made with another tuning; not shown"
    else:
        out["record"] = rec
        if rec.get("code") != code:
            out["note"] = (
                f"made by another version of the code or its dependencies; refresh with "
                f"`lbcl-mj compare {sc.source} --seeds {len(rec['seeds'])} --record`"
            )
    return out
