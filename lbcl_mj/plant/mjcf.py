"""An MJCF file as text, every ``<include>`` inlined — one home for reading a model's text.

Pinocchio's MJCF parser does not follow ``<include>`` and reads only the first of repeated
top-level sections; MuJoCo's ``MjSpec.to_xml`` would round every number to 6 digits. Here the
file's own text is kept attribute for attribute: the truth feeds it to Pinocchio
(``truth.py``), and the compiled-model memo (``mujoco_plant.compile_model``) keys on it.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from pathlib import Path

from lbcl_mj.errors import ModelError

MERGED = ("worldbody", "asset", "actuator", "custom", "contact", "tendon", "equality", "sensor")


def flatten(path: Path) -> str:
    """The MJCF text for Pinocchio: every ``<include>`` replaced by the included file's
    elements; repeated top-level sections (a scene's second ``<worldbody>``) merged into the
    first, as MuJoCo merges them (Pinocchio would read the chain twice); keyframes dropped
    (irrelevant to f, and Pinocchio checks their size against the joints parsed so far)."""
    try:
        root = ET.parse(path).getroot()
        _inline(root, path.parent)
    except (ET.ParseError, OSError) as exc:
        raise ModelError(f"{path}: cannot read it for Pinocchio: {exc}") from None
    for key in root.findall("keyframe"):
        root.remove(key)
    for tag in MERGED:
        first, *more = root.findall(tag) or [None]
        for section in more:
            first.extend(list(section))
            root.remove(section)
    return ET.tostring(root, encoding="unicode")


def included_files(path: Path) -> list[Path]:
    """The model file and every file its ``<include>`` elements name, recursively (resolved
    from the main file's folder, as :func:`_inline` and MuJoCo do), resolved paths, the model
    first; a file that does not read contributes nothing (its reader says why)."""
    folder, out, todo = path.resolve().parent, [path.resolve()], [path.resolve()]
    while todo:
        try:
            tree = ET.parse(todo.pop())
        except (ET.ParseError, OSError):
            continue
        for inc in tree.iter("include"):
            name = (folder / inc.get("file", "")).resolve()
            if name not in out:
                out.append(name)
                todo.append(name)
    return out


def _inline(elem: ET.Element, folder: Path) -> None:
    for child in list(elem):
        if child.tag != "include":
            _inline(child, folder)
            continue
        included = ET.parse(folder / child.get("file", "")).getroot()
        _inline(included, folder)  # MuJoCo resolves nested includes from the main file's folder
        at = list(elem).index(child)
        elem.remove(child)
        for k, element in enumerate(included):
            elem.insert(at + k, element)
