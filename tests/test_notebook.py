"""examples/notebook.ipynb runs top to bottom as a kernel would run it: its code cells in
order in one namespace (the notebook's JSON read here — nbformat 4 — so the test needs no
Jupyter), each cell's last expression evaluated as a notebook displays it."""

from __future__ import annotations

import ast
import json

from conftest import REPO

NOTEBOOK = REPO / "examples" / "notebook.ipynb"


def test_the_example_notebook_runs_top_to_bottom(tmp_path, monkeypatch):
    nb = json.loads(NOTEBOOK.read_text(encoding="utf-8"))
    assert nb["nbformat"] == 4
    code = [c for c in nb["cells"] if c["cell_type"] == "code"]
    assert code and all(c["outputs"] == [] for c in code)  # shipped without outputs
    monkeypatch.chdir(tmp_path)
    scope: dict = {"__name__": "__main__"}
    shown = []
    for cell in code:
        source = "".join(cell["source"]).replace("DURATION = 10.0", "DURATION = 3.0")
        tree = ast.parse(source)
        last = tree.body.pop() if tree.body and isinstance(tree.body[-1], ast.Expr) else None
        exec(compile(tree, "<cell>", "exec"), scope)
        if last is not None:
            shown.append(eval(compile(ast.Expression(last.value), "<cell>", "eval"), scope))
    comparison = scope["c"]
    assert (
        repr(comparison).startswith("Comparison(arm_circular")
        and "<table" in comparison._repr_html_()
    )
    assert "where_data.png" in shown[-1] and scope["back"].report() == comparison.report()
