"""The models and scenarios that ship with lbcl-mj, found from any working folder.

The top-level ``models/`` and ``scenarios/`` of the checkout are the source. An installed
package (a wheel, ``pip install .``) carries a copy of both in ``lbcl_mj/_shipped/``, made by
``setup.py``'s build step with the same relative layout, so a scenario's ``plant.model =
"../../models/…"`` resolves in either place. :func:`locate` lets a user type the names the
README uses — ``scenarios/arm/circular.toml``, ``models/scene_arm2dof.xml`` — from any folder:
a path that exists is taken as it is; one that does not, but names a shipped file, is that
file.
"""

from __future__ import annotations

from pathlib import Path

PACKAGE_DIR = Path(__file__).resolve().parent
KINDS = ("models", "scenarios")


def _is_checkout(folder: Path) -> bool:
    return (folder / "pyproject.toml").is_file() and all((folder / k).is_dir() for k in KINDS)


def root() -> Path:
    """The folder holding ``models/`` and ``scenarios/``: the checkout's, else the package's."""
    checkout = PACKAGE_DIR.parent
    return checkout if _is_checkout(checkout) else PACKAGE_DIR / "_shipped"


def models() -> Path:
    return root() / "models"


def scenarios() -> Path:
    return root() / "scenarios"


def scenario_path(name: str | Path) -> Path:
    """A scenario by path, or by its shipped name: ``arm/circular``, ``arm/circular.toml`` or
    ``scenarios/arm/circular.toml`` are the shipped ``scenarios/arm/circular.toml`` from any
    folder (a path that exists wins); else ``name`` unchanged, for the loader's "not found"."""
    path = locate(name)
    if path.exists() or path.is_absolute():
        return path
    for candidate in (scenarios() / path, scenarios() / path.with_suffix(".toml")):
        if candidate.is_file():
            return candidate
    return path


def display(path: str | Path) -> str:
    """How a file is named in messages and reports: a shipped file by its name in the checkout
    (``scenarios/arm/circular.toml``), never an installed package's site-packages path."""
    path = Path(path)
    try:
        return path.resolve().relative_to(root()).as_posix()
    except ValueError:
        return str(path)


def locate(path: str | Path) -> Path:
    """``path`` if it exists; else the shipped file it names (relative to the shipped root,
    e.g. ``scenarios/paper/f1_circular.toml``); else ``path`` unchanged, for the loader's
    "not found"."""
    path = Path(path)
    if path.exists() or path.is_absolute():
        return path
    shipped = root() / path
    return shipped if shipped.exists() else path


def scenario_names() -> list[str]:
    """The shipped scenarios by the names commands take (``arm/circular``)."""
    folder = scenarios()
    return sorted(p.relative_to(folder).with_suffix("").as_posix() for p in folder.rglob("*.toml"))


def short_name(path: str | Path) -> str:
    """A scenario path as a shipped name would be written: ``scenarios/arm/circular.toml`` →
    ``arm/circular`` (for comparing a user's typo with the shipped names)."""
    text = Path(path).as_posix()
    text = text.removesuffix(".toml")
    for lead in ("./", "scenarios/"):
        text = text.removeprefix(lead)
    return text
