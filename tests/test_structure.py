"""The package's structure, checkable by anyone: no import cycle, and no module imports a higher
layer than its own (the layer list of docs/contributing.md, read here)."""

from __future__ import annotations

import ast
import re

from conftest import REPO

PACKAGE = REPO / "lbcl_mj"
DOC = REPO / "docs" / "contributing.md"


def layers() -> dict[str, int]:
    """Module prefix (dotted, below ``lbcl_mj``) → layer number, from the doc's list."""
    text = DOC.read_text(encoding="utf-8")
    block = text.split("<!-- layers:")[1].split("<!-- /layers -->")[0]
    out = {}
    for line in block.splitlines():
        m = re.match(r"(\d+)\. (.*?)(?: — |$)", line)
        if m:
            for name in re.findall(r"`([^`]+)`", m.group(2)):
                out[name] = int(m.group(1))
    return out


def module_of(path) -> str:
    parts = list(path.relative_to(REPO).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


def modules() -> dict[str, object]:
    return {module_of(p): p for p in PACKAGE.rglob("*.py") if "_shipped" not in p.parts}


def imports(path, known: set[str]) -> set[str]:
    """The package's modules that ``path`` imports, anywhere in the file."""
    out = set()
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.Import):
            names = [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            names = [
                f"{node.module}.{a.name}" if f"{node.module}.{a.name}" in known else node.module
                for a in node.names
            ]
        else:
            continue
        out |= {n for n in names if n in known}
    return out


def layer_of(module: str, table: dict[str, int]) -> int:
    if module == "lbcl_mj":
        return table["lbcl_mj"]
    rel = module.removeprefix("lbcl_mj.")
    matches = [k for k in table if k != "lbcl_mj" and (rel == k or rel.startswith(k + "."))]
    assert matches, f"{module} is in no layer of {DOC.name}: add it to the list"
    return table[max(matches, key=len)]


def graph() -> dict[str, set[str]]:
    mods = modules()
    return {m: imports(p, set(mods)) - {m} for m, p in mods.items()}


def test_every_module_is_in_a_layer():
    table = layers()
    assert len(table) >= 15
    for module in modules():
        layer_of(module, table)


def upward(g: dict[str, set[str]], table: dict[str, int]) -> list[str]:
    return [
        f"{m} (layer {layer_of(m, table)}) imports {t} (layer {layer_of(t, table)})"
        for m, targets in g.items()
        for t in targets
        if layer_of(t, table) > layer_of(m, table)
    ]


def find_cycle(g: dict[str, set[str]]) -> list[str] | None:
    """One import cycle of ``g`` (module → imported modules), or None."""
    state: dict[str, int] = {}
    stack: list[str] = []

    def visit(m: str) -> list[str] | None:
        state[m] = 1
        stack.append(m)
        for t in sorted(g.get(m, ())):
            if state.get(t) == 1:
                return [*stack[stack.index(t) :], t]
            if t not in state and (found := visit(t)):
                return found
        stack.pop()
        state[m] = 2
        return None

    for m in sorted(g):
        if m not in state and (found := visit(m)):
            return found
    return None


def test_no_module_imports_a_higher_layer():
    bad = upward(graph(), layers())
    assert not bad, "\n".join(bad)


def test_no_import_cycle():
    cycle = find_cycle(graph())
    assert cycle is None, "import cycle: " + " → ".join(cycle or [])


def test_the_checker_sees_a_cycle_and_an_upward_import(tmp_path):
    """The walker is not blind: an import inside a function, an upward import and a circle
    are all found."""
    table = layers()
    fake = tmp_path / "m.py"
    fake.write_text("def f():\n    from lbcl_mj.runs import run\n")
    assert imports(fake, {"lbcl_mj.runs"}) == {"lbcl_mj.runs"}
    assert upward({"lbcl_mj.sim.step": {"lbcl_mj.runs"}}, table)
    assert not upward({"lbcl_mj.runs": {"lbcl_mj.sim.step"}}, table)
    assert find_cycle({"a": {"b"}, "b": {"c"}, "c": {"a"}}) == ["a", "b", "c", "a"]
    assert find_cycle({"a": {"b"}, "b": set()}) is None
