"""The tuning protocol's report (``lbcl-mj tune``): tuning.md, tuning.json, tuning.csv —
per law, the criterion along the grid and the gain chosen (studies/tune.py)."""

from __future__ import annotations

from pathlib import Path

from lbcl_mj.io import write_json, write_text
from lbcl_mj.laws import get_law
from lbcl_mj.report.cells import csv_text, number
from lbcl_mj.studies.tune import CRITERION, KEY, Tuning


def tuning_markdown(tuning: Tuning, name: str) -> str:
    """The scan as a table: one row per law, one column per grid point (the median criterion,
    the chosen one in bold), and the choice."""
    head = " | ".join(f"c = {c:g}" for c in tuning.grid)
    lines = [
        f"# Tuning: {name}",
        "",
        f"Protocol {tuning.protocol} (studies/tune.py): Γ(0) = c·{KEY} per law, the same grid and "
        f"tuning seeds {', '.join(map(str, tuning.seeds))} for every law; criterion: "
        f"{CRITERION} (∞: diverged or not a valid score). Published: c = 1 "
        f"({KEY} = {tuning.gamma0:g}).",
        "",
        f"| law | {head} | chosen c |",
        "|---|" + "---|" * (len(tuning.grid) + 1),
    ]
    for law in tuning.laws:
        scores = tuning.scores(law) if tuning.per_seed else []
        cells = []
        for c, v in zip(tuning.grid, scores, strict=True):
            text = number(v, ".3g") if v != float("inf") else "∞"
            cells.append(f"**{text}**" if c == tuning.scale[law] else text)
        edge = " (grid edge)" if tuning.on_edge(law) else ""
        lines.append(
            f"| {get_law(law).label} | {' | '.join(cells)} | {tuning.scale[law]:g}{edge} |"
        )
    if any(tuning.on_edge(law) for law in tuning.laws):
        lines += [
            "",
            "A choice on the grid's edge: the law's best gain may lie beyond the grid, so its "
            "tuned score is an upper bound on what it can do.",
        ]
    return "\n".join(lines) + "\n"


def write_tuning(tuning: Tuning, out: Path, name: str) -> str:
    """tuning.md, tuning.json and tuning.csv into ``out``; returns the markdown."""
    text = tuning_markdown(tuning, name)
    write_text(out / "tuning.md", text)
    write_json(out / "tuning.json", tuning.to_dict())
    rows = [
        [law, c, s, v]
        for law in tuning.laws
        for c, per_seed in zip(tuning.grid, tuning.per_seed.get(law, []), strict=False)
        for s, v in zip(tuning.seeds, per_seed, strict=True)
    ]
    write_text(out / "tuning.csv", csv_text(["law", "scale", "seed", "criterion"], rows))
    return text
