"""docs/scenario.md, written from the schema (scenario/schema.py): every section and key of a
scenario file with its type, default, allowed range and the schema's own comment (its unit
and meaning) — so the reference cannot drift from the code: ``tests/test_scenario_doc.py``
fails when the file is stale, and ``python -m lbcl_mj.scenario.reference`` rewrites it.
"""

from __future__ import annotations

import dataclasses
import inspect
import io
import math
import sys
import tokenize
import typing
from pathlib import Path
from typing import Any

from lbcl_mj.scenario import schema
from lbcl_mj.scenario.schema import NOT_FROM_TOML, Scenario

DOC = Path(__file__).resolve().parents[2] / "docs" / "scenario.md"


def _comments() -> dict[int, tuple[str, bool]]:
    """The schema module's comments by line number (1-based): (text, whether the comment is
    the whole line)."""
    source = inspect.getsource(schema)
    out = {}
    for tok in tokenize.generate_tokens(io.StringIO(source).readline):
        if tok.type == tokenize.COMMENT:
            whole = tok.line.strip().startswith("#")
            out[tok.start[0]] = (tok.string.lstrip("#").strip(), whole)
    return out


def _field_lines(cls: type) -> dict[str, tuple[int, int]]:
    """Each field of ``cls`` → (first, last) line of its definition in the schema module."""
    lines, start = inspect.getsourcelines(cls)
    out, names = {}, [f.name for f in dataclasses.fields(cls)]
    current = None
    for i, text in enumerate(lines):
        stripped = text.strip()
        head = stripped.split(":", 1)[0]
        if head in names and ":" in stripped and not stripped.startswith("#"):
            current = head
            out[current] = (start + i, start + i)
        elif current is not None and stripped[:1] not in ("", "#") and text.startswith(" " * 8):
            out[current] = (out[current][0], start + i)  # a continuation of the field above
    return out


def _words(cls: type, name: str, comments: dict[int, tuple[str, bool]], spans) -> str:
    """The field's comment: on its own lines, else the comment lines right above it."""
    first, last = spans[name]
    own = [comments[n][0] for n in range(first, last + 1) if n in comments]
    if own:
        return " ".join(own)
    above, n = [], first - 1
    while n in comments and comments[n][1]:
        above.insert(0, comments[n][0])
        n -= 1
    return " ".join(above)


def _type(hint: Any) -> str:
    text = str(hint) if not isinstance(hint, type) else hint.__name__
    return text.replace("typing.", "").replace("NoneType", "None")


def _default(f: dataclasses.Field) -> str:
    if f.default is not dataclasses.MISSING:
        value = f.default
    elif f.default_factory is not dataclasses.MISSING:
        value = f.default_factory()
    else:
        return "(required)"
    if isinstance(value, float) and math.isfinite(value):
        return f"`{value:g}`"
    if isinstance(value, str):
        return f'`"{value}"`' if value else '`""`'
    return f"`{value}`".replace("None", "none")


def _rules(meta: Any) -> str:
    parts = []
    if "gt" in meta:
        parts.append(f"> {meta['gt']:g}")
    if "ge" in meta:
        parts.append(f"≥ {meta['ge']:g}")
    if "item_ge" in meta:
        parts.append(f"each ≥ {meta['item_ge']:g}")
    if "length" in meta:
        parts.append(f"{meta['length']} values")
    if meta.get("per_joint"):
        parts.append("one per joint")
    if "choices" in meta:
        choices = meta["choices"]() if callable(meta["choices"]) else meta["choices"]
        parts.append("one of " + ", ".join(f"`{c}`" for c in choices))
    return "; ".join(parts)


def _rows(cls: type, comments: dict[int, tuple[str, bool]]) -> list[str]:
    hints, spans = typing.get_type_hints(cls), _field_lines(cls)
    out = ["| key | type | default | allowed | meaning, unit |", "|---|---|---|---|---|"]
    for f in dataclasses.fields(cls):
        if f.name in NOT_FROM_TOML or dataclasses.is_dataclass(hints[f.name]):
            continue
        words = _words(cls, f.name, comments, spans).replace("|", "\\|")
        kind = _type(hints[f.name]).replace("|", "or")
        out.append(f"| `{f.name}` | {kind} | {_default(f)} | {_rules(f.metadata)} | {words} |")
    return out


def markdown() -> str:
    """The text of docs/scenario.md."""
    comments = _comments()
    hints = typing.get_type_hints(Scenario)
    lines = [
        "# Scenario files: every key",
        "",
        "<!-- written by `python -m lbcl_mj.scenario.reference` from lbcl_mj/scenario/schema.py;",
        "     tests/test_scenario_doc.py fails when it is stale. Do not edit by hand. -->",
        "",
        "A scenario is a TOML file; every key has a default (the paper's values, Sec. VI), so a "
        "file states only what it changes. `lbcl-mj show SCENARIO` prints one with every value "
        "resolved; `--set section.key=value` changes a key from the command line. Keys at the "
        "top level:",
        "",
        *_rows(Scenario, comments),
    ]
    for f in dataclasses.fields(Scenario):
        cls = hints[f.name]
        if not dataclasses.is_dataclass(cls):
            continue
        doc = (inspect.getdoc(cls) or "").strip()
        lines += ["", f"## [{f.name}]", ""]
        if doc and not doc.startswith(cls.__name__ + "("):
            lines += [doc.replace("\n", " "), ""]
        lines += _rows(cls, comments)
    return "\n".join(lines) + "\n"


if __name__ == "__main__":
    DOC.write_text(markdown(), encoding="utf-8")
    print(f"wrote {DOC}", file=sys.stderr)
