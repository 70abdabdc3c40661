"""Plant kinds: what plays the unknown f — one module per kind, one small protocol, a registry.

A kind turns a compiled MJCF model (``mujoco_plant.compile_model``: compiled and taken in once)
into a plant with its ground truth: which input map the controller's u goes through, the truth
f(X) (which also brings the generalized force MuJoCo's step must add), what the model must be
for the kind (checked when a scenario loads) and whether f is a rigid body's (then the
rigid-body comparator applies). The scenario's ``plant.kind`` choices are :data:`KINDS`.
:func:`open_plant` builds the MuJoCo plant and the truth from one compile; the result closes
the native callback's slot when its ``with`` block ends.

Shipped: ``paper`` (Sec. VI: ẍ = f + u, f analytic; ``paper.py``), ``arm`` (any serial MJCF arm,
f by Pinocchio; ``arm.py``). Adding a kind: a module here with its record, added to
:data:`KINDS` (or :func:`register_kind` from user code; docs/contributing.md).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Protocol

import mujoco
import numpy as np

from lbcl_mj.errors import ConfigError
from lbcl_mj.plant.kinds.arm import ARM
from lbcl_mj.plant.kinds.paper import PAPER
from lbcl_mj.plant.mujoco_plant import Compiled, MujocoPlant, compile_model
from lbcl_mj.plant.native_force import NativeForce
from lbcl_mj.plant.payload import loaded_model

Array = np.ndarray


class Truth(Protocol):
    """The ground truth of a plant (plant/truth.py)."""

    n: int
    adds_force: bool  # whether MuJoCo's step must add a generalized force (``force``)
    native: NativeForce | None  # that force inside MuJoCo's step, or None: from Python

    def __call__(self, X: Array) -> Array: ...  # f(X): (N, 2n) → (N, n)

    def force(self, q: Array, qd: Array) -> Any: ...  # the same force, from Python


class PlantKind(Protocol):
    name: str
    input_map: str  # "identity" (τ = u) or "mass_matrix" (τ = M(q)·u), mujoco_plant.INPUT_MAPS
    rigid_body: bool  # f is a rigid body's: the rigid-body comparator (identify/rls.py) applies

    def check(self, compiled: Compiled, options: Mapping[str, Any]) -> str | None:
        """Why the model cannot be this kind of plant (None: it can)."""

    def truth(self, compiled: Compiled, options: Mapping[str, Any]) -> Truth:
        """The ground truth f of this plant."""


KINDS: dict[str, PlantKind] = {PAPER.name: PAPER, ARM.name: ARM}


def register_kind(kind: PlantKind) -> PlantKind:
    """Add a plant kind (its ``name`` becomes a ``plant.kind`` choice)."""
    if kind.name in KINDS:
        raise ConfigError(f"a plant kind named {kind.name!r} is already registered")
    KINDS[kind.name] = kind
    return kind


def kind_names() -> tuple[str, ...]:
    return tuple(KINDS)


def get_kind(name: str) -> PlantKind:
    try:
        return KINDS[name]
    except KeyError:
        raise ConfigError(f"unknown plant kind {name!r}; expected one of {kind_names()}") from None


@dataclass(frozen=True)
class Plant:
    """The MuJoCo plant of a run and its truth; ``with`` closes the plant at the end."""

    kind: PlantKind
    sim: MujocoPlant
    truth: Truth
    compiled: Compiled
    options: Mapping[str, Any]

    def loaded(self, body: str, mass: float, pos: Array) -> tuple[mujoco.MjModel, Truth]:
        """The model with a point mass of ``mass`` [kg] at ``pos`` [m] on ``body``
        (plant/payload.py) and its truth — a truth that follows the model: a rigid-body kind."""
        model = loaded_model(self.compiled.model, body, mass, pos)
        c = self.compiled
        return model, self.kind.truth(Compiled(c.path, model, c.info, c.friction), self.options)

    def close(self) -> None:
        self.sim.close()

    def __enter__(self) -> Plant:
        return self

    def __exit__(self, *exc) -> None:
        self.close()


def open_plant(
    kind: str,
    model: str | Path | Compiled,
    *,
    physics_dt: float | None = None,
    integrator: str | None = None,
    options: Mapping[str, Any] | None = None,
) -> Plant:
    """The plant of ``kind`` on ``model`` (compiled once) at the physics step and integrator
    given (None: the model file's own)."""
    k = get_kind(kind)
    compiled = model if isinstance(model, Compiled) else compile_model(model)
    truth = k.truth(compiled, options or {})
    force = truth.force if truth.adds_force else None
    sim = MujocoPlant(compiled, physics_dt, force, k.input_map, truth.native, integrator)
    return Plant(k, sim, truth, compiled, options or {})
