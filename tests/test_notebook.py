"""examples/notebook.ipynb executed top to bottom by a Jupyter kernel (nbclient, ipykernel),
its outputs read back: shipped without outputs, a comparison's one-line repr and HTML table,
the report saved and loaded back the same, the figures listed."""

from __future__ import annotations

import nbformat
from conftest import REPO
from nbclient import NotebookClient

NOTEBOOK = REPO / "examples" / "notebook.ipynb"


def _text(cell, mime: str = "text/plain") -> str:
    parts = []
    for out in cell.outputs:
        if out.output_type == "stream":
            parts.append(out.text)
        elif mime in out.get("data", {}):
            parts.append(out["data"][mime])
    return "\n".join(parts)


def test_the_example_notebook_runs_top_to_bottom_in_a_kernel(tmp_path):
    nb = nbformat.read(NOTEBOOK, as_version=4)
    code = [c for c in nb.cells if c.cell_type == "code"]
    assert code and all(c.outputs == [] for c in code)  # shipped without outputs
    first = code[0]
    assert "DURATION = 10.0" in first.source
    first.source = first.source.replace("DURATION = 10.0", "DURATION = 3.0")  # the test's length
    NotebookClient(
        nb, timeout=600, kernel_name="python3", resources={"metadata": {"path": tmp_path}}
    ).execute()
    assert all(o.output_type != "error" for c in code for o in c.outputs)
    shown = next(c for c in code if c.source.strip().endswith("\nc"))
    assert _text(shown).startswith("Comparison(arm_circular")  # the one-line repr
    assert "<table" in _text(shown, "text/html")  # and the notebook's table
    assert "where_data.png" in _text(code[-1])  # the figures, read back from the saved folder
