"""Smooth activations σ and their derivatives σ′ (Assumption activation bounds).

Each activation is a pair of elementwise functions over arrays. The bias augmentation
φ_j(y) = [σ(y); 1] of eq. (GeneralDNN) is done by the network, not here.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from lbcl_mj.errors import ConfigError

Array = np.ndarray


@dataclass(frozen=True)
class Activation:
    """An elementwise activation σ with derivative σ′, both evaluated from the pre-activation."""

    name: str
    f: Callable[[Array], Array]
    df: Callable[[Array], Array]


def _sigmoid(y: Array) -> Array:
    return 0.5 * (1.0 + np.tanh(0.5 * y))  # overflow-free logistic


def _dsigmoid(y: Array) -> Array:
    s = _sigmoid(y)
    return s * (1.0 - s)


def _dtanh(y: Array) -> Array:
    t = np.tanh(y)
    return 1.0 - t * t


def _swish(y: Array) -> Array:
    return y * _sigmoid(y)


def _dswish(y: Array) -> Array:
    s = _sigmoid(y)
    return s + y * s * (1.0 - s)


ACTIVATIONS: dict[str, Activation] = {
    "tanh": Activation("tanh", np.tanh, _dtanh),
    "sigmoid": Activation("sigmoid", _sigmoid, _dsigmoid),
    "swish": Activation("swish", _swish, _dswish),
}


def get_activation(name: str) -> Activation:
    """Look an activation up by name; raise :class:`ConfigError` naming the choices."""
    try:
        return ACTIVATIONS[name]
    except KeyError:
        raise ConfigError(
            f"unknown activation {name!r}; expected one of {sorted(ACTIVATIONS)}"
        ) from None
