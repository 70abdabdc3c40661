"""The update laws as a family: one record per law, one registry (Sec. IV; Sec. VI baseline).

Every law shares

    θ̂̇ = proj( Γ( Φ′ᵀ(X, θ̂) r − γ1 Σ_i Φ′ᵀ(X_i, θ̂) ε_i − γ2 θ̂ ) )

and is told apart by its stack residual ε_i (a compiled branch of
:func:`lbcl_mj.laws.update.residuals`, chosen by :data:`RESIDUALS`) and by the gains it sets
itself (``overrides``: the baseline is Algorithm 1 with γ1 = γ2 = 0). Everything outside the
compiled step learns what a law is from its :class:`Law` — the scenario's ``law`` choices,
``--law``, the columns and widths of every table, the lines of every figure, the recording's
colours, whether the reports show stack quantities, the oracle's warm starts — so adding a
law is its record (:func:`register`, here or from user code) and, only if its residual is new,
one branch in ``residuals`` with its name in :data:`RESIDUALS` (docs/contributing.md).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

from lbcl_mj.errors import ConfigError

RESIDUALS = ("output", "linearized")  # ε_i's prediction: Φ(X_i, θ̂), or Φ′(X_i, θ̂) θ̂
OUTPUT, LINEARIZED = range(len(RESIDUALS))  # the compiled ids (laws/update.residuals)
GAINS = ("beta", "gamma1", "gamma2", "gamma3")  # the gains a law may set itself
# the function approximator a law adapts: the DNN, network/rbf.py, network/regressor.py
MODELS = ("dnn", "rbf", "regressor")
BASELINE = "baseline"  # the law every improvement is measured against (D6)


@dataclass(frozen=True, kw_only=True)
class Law:
    """An update law: what it computes, and how it is shown."""

    name: str  # the scenario's ``law`` value and the CLI's ``--law``
    label: str  # in tables and figure legends
    equation: str  # the paper's label of its update
    residual: int  # index into RESIDUALS: its stack residual ε_i
    overrides: tuple[tuple[str, float], ...] = ()  # gains it sets itself, of GAINS
    color: str = "#000000"  # figures and recordings (hex RGB)
    dash: str = "-"  # matplotlib line style
    paper: bool = False  # one of the paper's three (Tables I and II; the oracle's warm starts)
    model: str = "dnn"  # of MODELS: the DNN Φ, or the Gaussian RBF network (linear in θ)

    def __post_init__(self) -> None:
        unknown = sorted(set(dict(self.overrides)) - set(GAINS))
        if unknown or not 0 <= self.residual < len(RESIDUALS) or self.model not in MODELS:
            raise ConfigError(
                f"law {self.name!r}: overrides must name gains of {GAINS} (got {unknown}), "
                f"residual must index {RESIDUALS} (got {self.residual}) and model be one of "
                f"{MODELS} (got {self.model!r})"
            )

    @property
    def has_stack(self) -> bool:
        """Whether the history stack enters the update (γ1 ≠ 0 by the law's own gains)."""
        return dict(self.overrides).get("gamma1") != 0.0

    def gains(self, scenario: Mapping[str, float]) -> dict[str, float]:
        """The scenario's ``GAINS`` as this law uses them."""
        return {g: float(dict(self.overrides).get(g, scenario[g])) for g in GAINS}

    @property
    def rgb(self) -> tuple[int, int, int]:
        """``color`` as (r, g, b) in 0..255."""
        h = self.color.lstrip("#")
        return int(h[0:2], 16), int(h[2:4], 16), int(h[4:6], 16)


LAWS: dict[str, Law] = {}


def register(law: Law) -> Law:
    """Add ``law`` to the family (a name already taken is refused)."""
    if law.name in LAWS:
        raise ConfigError(f"a law named {law.name!r} is already registered")
    LAWS[law.name] = law
    return law


def unregister(name: str) -> None:
    """Remove a law added by :func:`register` (the paper's three stay)."""
    if LAWS.get(name) is not None and LAWS[name].paper:
        raise ConfigError(f"{name!r} is one of the paper's laws")
    LAWS.pop(name, None)


def get_law(name: str) -> Law:
    """The law called ``name``; :class:`ConfigError` naming the choices."""
    try:
        return LAWS[name]
    except KeyError:
        raise ConfigError(f"unknown law {name!r}; expected one of {law_names()}") from None


def law_names() -> tuple[str, ...]:
    """Every registered law, in registration order (the paper's three first)."""
    return tuple(LAWS)


def paper_laws() -> tuple[str, ...]:
    """The paper's three: Algorithm 1, Algorithm 2, the baseline."""
    return tuple(name for name, law in LAWS.items() if law.paper)


def dnn_laws() -> tuple[str, ...]:
    """The laws that adapt the DNN (whose θ̂ the oracle θ*, the symmetries and the weight
    distances are about)."""
    return tuple(name for name, law in LAWS.items() if law.model == "dnn")


register(
    Law(
        name="alg1",
        label="Algorithm 1",
        equation="Implementable_Update",
        residual=OUTPUT,  # ε_i = u_i − û_i, û_i = Δ̂_i − Φ(X_i, θ̂) (eq. est_control_input)
        color="#1f77b4",
        dash="-",
        paper=True,
    )
)
register(
    Law(
        name="alg2",
        label="Algorithm 2",
        equation="Implementable_Update2",
        residual=LINEARIZED,  # ε_i = u_i − Δ̂_i + Φ′(X_i, θ̂) θ̂
        color="#ff7f0e",
        dash="--",
        paper=True,
    )
)
register(
    Law(
        name=BASELINE,
        label="Baseline",
        equation="Lb-DNN (Patil et al. 2022): Implementable_Update with γ1 = γ2 = 0",
        residual=OUTPUT,
        overrides=(("gamma1", 0.0), ("gamma2", 0.0)),
        color="#7f7f7f",
        dash=":",
        paper=True,
    )
)
register(
    Law(
        name="rbf_cl",
        label="RBF-CL",
        equation="Implementable_Update on a Gaussian RBF network (linear in θ; network/rbf.py)",
        residual=OUTPUT,  # Φ linear in θ: Φ(X_i, θ̂) = Φ′(X_i) θ̂, so OUTPUT = LINEARIZED
        color="#2ca02c",
        dash="-.",
        model="rbf",
    )
)
register(
    Law(
        name="regressor_cl",
        label="Composite, true regressor",
        equation=(
            "Implementable_Update on the plant's own regressor, f = Y(X)θ (network/regressor.py):"
            " tracking plus prediction error, the LS gain with forgetting β"
        ),
        residual=LINEARIZED,  # exact: Φ(X_i, θ̂) = Y(X_i) θ̂, and Y(X_i) is stored
        color="#9467bd",
        dash="-",
        model="regressor",
    )
)
