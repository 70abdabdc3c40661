"""A scenario written back as TOML with every value resolved, defaults included (``lbcl-mj
show``): what a run of it will use, in the file's own format, so that the text loads back
as the same scenario (tests/test_show.py). The model is written as an absolute path, so the
text loads from any folder; a value that is unset (None, which TOML has no word for) is a
comment; the file's source, its notes and any ``--set`` changes head the text as comments.
"""

from __future__ import annotations

import json
import math
from typing import Any

from lbcl_mj.scenario.schema import NOT_FROM_TOML, Scenario


def _value(v: Any) -> str:
    """A TOML value: strings as JSON strings (TOML's basic strings escape alike), floats in
    Python's shortest round-trip form, lists element by element."""
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, float):
        if math.isinf(v):
            return "inf" if v > 0 else "-inf"
        return "nan" if v != v else repr(v)
    if isinstance(v, int):
        return str(v)
    if isinstance(v, str):
        return json.dumps(v, ensure_ascii=False)
    if isinstance(v, list | tuple):
        return "[" + ", ".join(_value(x) for x in v) + "]"
    raise TypeError(f"no TOML form for {v!r}")


def _lines(table: dict[str, Any]) -> list[str]:
    return [
        f"# {k} = (not set)" if v is None else f"{k} = {_value(v)}"
        for k, v in table.items()
        if not isinstance(v, dict)
    ]


def resolved_toml(sc: Scenario) -> str:
    """``sc`` as TOML, every value resolved (module docstring)."""
    d = sc.to_dict()
    d["plant"] = {**d["plant"], "model": str(sc.model_path())}
    head = [f"# {sc.source or 'a scenario held in memory'}, resolved by `lbcl-mj show`"]
    head += [f"# --set {k}={_value(v)}" for k, v in sc.changes]
    head += [f"# note: {n}" for n in sc.notes]
    top = {k: v for k, v in d.items() if k not in NOT_FROM_TOML}
    out = [*head, *_lines(top), *_tables(top, "")]
    return "\n".join(out) + "\n"


def _tables(table: dict[str, Any], prefix: str) -> list[str]:
    """The sub-tables of ``table`` as ``[prefix.name]`` sections, depth first."""
    out = []
    for name, sub in table.items():
        if isinstance(sub, dict):
            out += ["", f"[{prefix}{name}]", *_lines(sub), *_tables(sub, f"{prefix}{name}.")]
    return out
