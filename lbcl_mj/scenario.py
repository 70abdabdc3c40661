"""Scenario files (TOML): schema, defaults, validation.

A scenario is a set of sections, each a frozen dataclass below; every field has the paper's
value (Sec. VI, READING.md) as its default, so a scenario file only states what it changes.
The decisions of READING.md are options here: E1 ``observer.input_sign``; D1
``network.widths``; D2 ``dither.placement``; D3 ``gain.lambda_min/lambda_max``,
``projection.theta_bar/epsilon_frac``, ``observer.delta0/r_hat0``; D4 ``sim.control_dt``,
``sim.physics_dt``; D5 ``stack.reevaluate``; D6 ``metrics.*``.

Validation is strict: an unknown section or key, a value of the wrong type, or an impossible
value raises :class:`ScenarioError` naming the file and the dotted key.
"""

from __future__ import annotations

import dataclasses
import math
import tomllib
import typing
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from lbcl_mj.errors import ConfigError, ScenarioError
from lbcl_mj.observer import settling_time


def _opt(default: Any, **rules: Any) -> Any:
    """A field with validation rules: gt, ge, choices, length, item_ge."""
    if isinstance(default, list):
        return field(default_factory=lambda: list(default), metadata=rules)
    return field(default=default, metadata=rules)


@dataclass(frozen=True)
class SimConfig:
    duration: float = _opt(100.0, gt=0)  # T [s]
    control_dt: float = _opt(0.01, gt=0)  # controller / adaptation period [s] (D4)
    physics_dt: float = _opt(0.001, gt=0)  # MuJoCo timestep [s], divides control_dt (D4)
    max_state: float = _opt(1e3, gt=0)  # ‖X‖ above which the run counts as diverged [-]


@dataclass(frozen=True)
class PlantConfig:
    kind: str = _opt("paper", choices=("paper", "arm"))  # paper: ẍ = f + u, f analytic; arm
    model: str = "../../models/paper_plant.xml"  # MJCF, relative to the scenario file
    drift: str = _opt("f1", choices=("f1", "f2", "zero"))  # the unknown f (kind = "paper")


Sines = list[float | list[float]]  # per joint: one value, or one per sine component


@dataclass(frozen=True)
class ReferenceConfig:
    label: str = "circular"  # name used in tables and figures
    amplitude: Sines = _opt([0.7, 0.7], length=2)  # per joint [rad]
    omega: Sines = _opt([math.pi / 4, math.pi / 4], length=2, item_ge=0)  # [rad/s]
    phase: Sines = _opt([math.pi / 2, 0.0], length=2)  # [rad]
    offset: list[float] = _opt([0.0, 0.0], length=2)  # [rad]


@dataclass(frozen=True)
class InitialConfig:
    q: list[float] = _opt([1.0472, -0.5236], length=2)  # x(0) [rad]
    qd: list[float] = _opt([0.0, 0.0], length=2)  # ẋ(0) [rad/s]
    theta_low: float = -1.0  # θ̂(0) ~ U(low, high)
    theta_high: float = 1.0


@dataclass(frozen=True)
class NetworkConfig:
    widths: list[int] = _opt([2, 2, 2], item_ge=1)  # D1: three hidden layers of 2, ρ = 28
    activation: str = _opt("tanh", choices=("tanh", "sigmoid", "swish"))


@dataclass(frozen=True)
class GainsConfig:
    alpha1: float = _opt(15.0, gt=0)  # [1/s]
    alpha2: float = _opt(50.0, gt=0)  # [1/s]
    k1: float = _opt(40.0, gt=0)  # [1/s]
    k_delta: float = _opt(20.0, gt=0)  # [1/s]
    beta: float = _opt(0.01, ge=0)  # forgetting factor [1/s]
    gamma1: float = _opt(0.12, ge=0)  # history-stack gain
    gamma2: float = _opt(0.005, ge=0)  # σ-modification gain
    gamma3: float = _opt(0.001, ge=0)  # dither gain


@dataclass(frozen=True)
class GainConfig:
    gamma0: float = _opt(1.0, gt=0)  # Γ(0) = γ0 I
    lambda_min: float = _opt(1e-4, gt=0)  # λ_Γ,min (D3)
    lambda_max: float = _opt(1e4, gt=0)  # λ_Γ,max (D3)


@dataclass(frozen=True)
class ProjectionConfig:
    theta_bar: float = _opt(100.0, gt=0)  # radius of Θ (D3)
    epsilon_frac: float = _opt(0.1, gt=0)  # ε = epsilon_frac·θ̄² (D3)


@dataclass(frozen=True)
class ObserverConfig:
    input_sign: str = _opt("corrected", choices=("corrected", "printed"))  # E1
    delta0: float = 0.0  # Δ̂(t0), every component [rad/s²] (D3)
    r_hat0: str = _opt("r0", choices=("r0", "zero"))  # r̂(t0) = r(t0) or 0 (D3)
    # Lemma ObserverLemma, used when stack.t_delta_from = "lemma":
    delta_f: float = _opt(0.0, ge=0)  # δ_f ≥ ‖ḟ‖ along the run [rad/s³]
    accuracy: float = _opt(0.0, ge=0)  # prescribed accuracy δ_Δ of ‖[Δ̃; r̃]‖ (> 0 needed)
    z0_norm: float = _opt(0.0, ge=0)  # ‖z(t0)‖ = ‖[Δ̃(t0); r̃(t0)]‖


@dataclass(frozen=True)
class StackConfig:
    t_delta: float = _opt(3.0, ge=0)  # observer settling time t_Δ [s]
    t_delta_from: str = _opt("value", choices=("value", "lemma"))  # lemma: Lemma ObserverLemma
    window: int = _opt(200, ge=1)  # sliding window [samples]
    refresh: int = _opt(5, ge=1)  # snapshot refresh period [samples]
    reevaluate: bool = True  # D5: Φ, Φ′ of the stack at the current θ̂


@dataclass(frozen=True)
class DitherConfig:
    placement: str = _opt("proj", choices=("proj", "gamma", "none"))  # D2


@dataclass(frozen=True)
class MetricsConfig:
    offtraj_points: int = _opt(100, ge=1)  # D6
    offtraj_seed: int = _opt(20240101, ge=0)  # fixed, independent of the run seed
    offtraj_low: float = -1.0  # X_OT ~ U(low, high)^{2n}
    offtraj_high: float = 1.0
    monitor_every: int = _opt(10, ge=1)  # eigenvalue monitors every k control steps [steps]
    lambda_e: float = _opt(1e-3, ge=0)  # λ_e of Assumption FE: λmin(ΣΦ′ᵀΦ′) ≥ λ_e [-]
    rank_rtol: float = _opt(1e-10, gt=0)  # rank test of Lemma 1 (iii), relative to λmax [-]


@dataclass(frozen=True)
class OracleConfig:
    omega_points: int = _opt(2000, ge=1)  # uniform samples of Ω (the off-trajectory box)
    trajectory_points: int = _opt(2000, ge=0)  # states of the reference over [0, T]
    sigma: float = _opt(1e-6, ge=0)  # σ of eq. (Loss Function) [-]
    restarts: int = _opt(5, ge=1)  # random starts θ ~ U(theta_low, theta_high)
    seed: int = _opt(0, ge=0)  # samples and starts (independent of the run seed)


@dataclass(frozen=True)
class RegressionConfig:  # the regression setting of Sec. II (lbcl_mj/regression.py)
    disturbance: float = _opt(0.05, ge=0)  # bound δ̄ on ‖δ(t)‖ [rad/s²]
    gamma1: float = _opt(0.05, ge=0)  # γ1 of eqs. NLR_ImplementableUpdate1/2
    gamma2: float = _opt(0.005, ge=0)  # γ2 (σ-modification)
    gradient_gain: float = _opt(1.0, gt=0)  # Γ = g I of eq. Gradient Estimator
    sigma: float = _opt(1e-3, ge=0)  # σ of eq. Gradient Estimator
    nlr2_sign: str = _opt("corrected", choices=("corrected", "printed"))  # erratum E3


@dataclass(frozen=True)
class Scenario:
    name: str = "scenario"
    description: str = ""
    law: str = _opt("alg1", choices=("alg1", "alg2", "baseline"))
    seed: int = _opt(0, ge=0)
    sim: SimConfig = field(default_factory=SimConfig)
    plant: PlantConfig = field(default_factory=PlantConfig)
    reference: ReferenceConfig = field(default_factory=ReferenceConfig)
    initial: InitialConfig = field(default_factory=InitialConfig)
    network: NetworkConfig = field(default_factory=NetworkConfig)
    gains: GainsConfig = field(default_factory=GainsConfig)
    gain: GainConfig = field(default_factory=GainConfig)
    projection: ProjectionConfig = field(default_factory=ProjectionConfig)
    observer: ObserverConfig = field(default_factory=ObserverConfig)
    stack: StackConfig = field(default_factory=StackConfig)
    dither: DitherConfig = field(default_factory=DitherConfig)
    metrics: MetricsConfig = field(default_factory=MetricsConfig)
    oracle: OracleConfig = field(default_factory=OracleConfig)
    regression: RegressionConfig = field(default_factory=RegressionConfig)
    source: str = field(default="<defaults>", compare=False)  # the file it came from
    base_dir: str = field(default=".", compare=False)  # resolves relative paths

    def model_path(self) -> Path:
        """The plant's MJCF, resolved against the scenario file's folder."""
        return (Path(self.base_dir) / self.plant.model).resolve()

    def to_dict(self) -> dict[str, Any]:
        """The scenario as resolved (every value, defaults included)."""
        out = dataclasses.asdict(self)
        out.pop("base_dir")
        return out


def load_scenario(path: str | Path) -> Scenario:
    """Read and validate a scenario TOML file."""
    path = Path(path)
    if not path.is_file():
        raise ScenarioError(str(path), None, "scenario file not found")
    try:
        raw = tomllib.loads(path.read_text(encoding="utf-8"))
    except (tomllib.TOMLDecodeError, UnicodeDecodeError) as exc:
        raise ScenarioError(str(path), None, f"not valid TOML: {exc}") from None
    sc = _build(Scenario, raw, str(path), "")
    sc = dataclasses.replace(sc, source=str(path), base_dir=str(path.parent))
    _check_consistency(sc, str(path))
    return _resolve_t_delta(sc, str(path))


def _resolve_t_delta(sc: Scenario, path: str) -> Scenario:
    """stack.t_delta_from = "lemma": t_Δ from Lemma ObserverLemma (observer.settling_time)."""
    if sc.stack.t_delta_from != "lemma":
        return sc
    o, g = sc.observer, sc.gains
    if not o.accuracy > 0:
        raise ScenarioError(path, "observer.accuracy", "must be > 0 when t_delta_from = 'lemma'")
    try:
        t = settling_time(g.k_delta, g.alpha2, o.delta_f, o.accuracy, o.z0_norm)
    except ConfigError as exc:
        raise ScenarioError(path, "observer.accuracy", str(exc)) from None
    return dataclasses.replace(sc, stack=dataclasses.replace(sc.stack, t_delta=t))


def _build(cls: type, raw: dict[str, Any], path: str, prefix: str) -> Any:
    """Instantiate dataclass ``cls`` from a TOML table, validating every key."""
    hints = typing.get_type_hints(cls)
    fields = {f.name: f for f in dataclasses.fields(cls) if f.name not in ("source", "base_dir")}
    unknown = sorted(set(raw) - set(fields))
    if unknown:
        raise ScenarioError(
            path, prefix + unknown[0], f"unknown key; expected one of {sorted(fields)}"
        )
    values = {}
    for name, value in raw.items():
        key, hint = prefix + name, hints[name]
        if dataclasses.is_dataclass(hint):
            if not isinstance(value, dict):
                raise ScenarioError(path, key, f"expected a table [{key}], got {value!r}")
            values[name] = _build(hint, value, path, key + ".")
        else:
            values[name] = _check_value(value, hint, fields[name].metadata, path, key)
    return cls(**values)


def _check_value(value: Any, hint: Any, rules: Any, path: str, key: str) -> Any:
    if typing.get_origin(hint) is list:
        (item_t,) = typing.get_args(hint)
        if not isinstance(value, list):
            raise ScenarioError(path, key, f"expected a list, got {value!r}")
        items = [_check_item(v, item_t, path, key) for v in value]
        if "length" in rules and len(items) != rules["length"]:
            raise ScenarioError(path, key, f"expected {rules['length']} values, got {len(items)}")
        flat = [x for v in items for x in (v if isinstance(v, list) else [v])]
        if "item_ge" in rules and any(v < rules["item_ge"] for v in flat):
            raise ScenarioError(path, key, f"every value must be ≥ {rules['item_ge']}")
        return items
    value = _check_scalar(value, hint, path, key)
    if "gt" in rules and not value > rules["gt"]:
        raise ScenarioError(path, key, f"must be > {rules['gt']}, got {value!r}")
    if "ge" in rules and not value >= rules["ge"]:
        raise ScenarioError(path, key, f"must be ≥ {rules['ge']}, got {value!r}")
    if "choices" in rules and value not in rules["choices"]:
        raise ScenarioError(path, key, f"expected one of {list(rules['choices'])}, got {value!r}")
    return value


def _check_item(value: Any, item_t: Any, path: str, key: str) -> Any:
    """One list item; ``float | list[float]`` accepts a number or a list of numbers."""
    if typing.get_args(item_t):  # the Sines union
        if isinstance(value, list):
            return [_check_scalar(v, float, path, key) for v in value]
        return _check_scalar(value, float, path, key)
    return _check_scalar(value, item_t, path, key)


def _check_scalar(value: Any, t: type, path: str, key: str) -> Any:
    ok = {
        float: isinstance(value, int | float) and not isinstance(value, bool),
        int: isinstance(value, int) and not isinstance(value, bool),
        bool: isinstance(value, bool),
        str: isinstance(value, str),
    }[t]
    if not ok:
        raise ScenarioError(path, key, f"expected {t.__name__}, got {value!r}")
    if t is float:
        value = float(value)
        if not math.isfinite(value):
            raise ScenarioError(path, key, f"must be finite, got {value!r}")
    return value


def _check_consistency(sc: Scenario, path: str) -> None:
    """Rules that tie two keys together."""
    ratio = sc.sim.control_dt / sc.sim.physics_dt
    if ratio < 1 - 1e-9 or abs(ratio - round(ratio)) > 1e-6:
        raise ScenarioError(
            path, "sim.physics_dt", f"must divide sim.control_dt = {sc.sim.control_dt} s exactly"
        )
    if not sc.gain.lambda_min < sc.gain.gamma0 < sc.gain.lambda_max:
        raise ScenarioError(
            path, "gain.gamma0", "must lie strictly between lambda_min and lambda_max"
        )
    if not sc.initial.theta_low <= sc.initial.theta_high:
        raise ScenarioError(path, "initial.theta_high", "must be ≥ initial.theta_low")
    if not sc.metrics.offtraj_low < sc.metrics.offtraj_high:
        raise ScenarioError(path, "metrics.offtraj_high", "must be > metrics.offtraj_low")
    ref = sc.reference
    counts = {
        len(v) if isinstance(v, list) else 1
        for f in (ref.amplitude, ref.omega, ref.phase)
        for v in f
    }
    if len(counts - {1}) > 1:
        raise ScenarioError(
            path, "reference.amplitude", "every joint needs the same number of sine components"
        )
    if not sc.model_path().is_file():
        raise ScenarioError(path, "plant.model", f"model file not found: {sc.model_path()}")
