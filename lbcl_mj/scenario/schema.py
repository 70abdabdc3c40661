"""Scenario schema: the sections of a scenario file and their defaults, with units.

A scenario is a set of sections, each a frozen dataclass below; every field has the paper's
value (Sec. VI) as its default, so a scenario file only states what it changes. The decisions
of docs/decisions.md are options here: E1 ``observer.input_sign``; D1 ``network.widths``; D2
``dither.placement``; D3 ``gains.Gamma_lambda_min/Gamma_lambda_max``,
``projection.theta_bar/epsilon_frac``, ``observer.delta0/r_hat0``; D4 ``sim.control_dt``,
``sim.physics_dt``; D5 ``stack.reevaluate``; D6 ``metrics.*``. Choices that are families
(``law``, ``plant.kind``, ``plant.drift``) are read from their registries when a file is
validated, so a registered law or plant kind is a valid choice.

Fields marked ``per_joint`` hold one entry per joint of the plant's model; ``None`` means "from
the model" (the physics step and integrator) or "zero for every joint" (q̇(0)); both are
resolved when the scenario is loaded (``fit.py``).
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from lbcl_mj.laws.family import law_names
from lbcl_mj.plant.kinds import kind_names
from lbcl_mj.plant.paper_dynamics import DRIFTS


def _opt(default: Any, **rules: Any) -> Any:
    """A field with validation rules: gt, ge, choices (a tuple, or a function returning one: a
    registry read at validation time), length, item_ge."""
    if isinstance(default, list):
        return field(default_factory=lambda: list(default), metadata=rules)
    return field(default=default, metadata=rules)


INTEGRATORS = ("Euler", "implicit", "implicitfast", "RK4")


@dataclass(frozen=True)
class SimConfig:
    duration: float = _opt(100.0, gt=0)  # T [s]
    control_dt: float = _opt(0.01, gt=0)  # controller / adaptation period [s] (D4)
    physics_dt: float | None = _opt(None, gt=0)  # MuJoCo timestep [s]; None: the model's (D4)
    integrator: str | None = _opt(None, choices=INTEGRATORS)  # None: the model's
    max_state: float = _opt(1e3, gt=0)  # ‖X‖ above which the run counts as diverged [-]


@dataclass(frozen=True)
class PlantConfig:
    kind: str = _opt("paper", choices=kind_names)  # plant/kinds/: paper (ẍ = f + u), arm
    model: str = "../../models/paper_plant.xml"  # MJCF, relative to the scenario file
    drift: str = _opt("f1", choices=tuple(DRIFTS))  # the unknown f (kind = "paper")


Sines = list[float | list[float]]  # per joint: one value, or one per sine component
Box = float | list[float]  # one bound for every coordinate, or one per coordinate of X


@dataclass(frozen=True)
class ReferenceConfig:
    label: str = "circular"  # name used in tables and figures
    amplitude: Sines = _opt([0.7, 0.7], per_joint=True)  # [rad]
    omega: Sines = _opt([math.pi / 4, math.pi / 4], per_joint=True, item_ge=0)  # [rad/s]
    phase: Sines = _opt([math.pi / 2, 0.0], per_joint=True)  # [rad]
    offset: list[float] | None = _opt(None, per_joint=True)  # [rad]; None: 0 for every joint


@dataclass(frozen=True)
class InitialConfig:
    q: list[float] = _opt([1.0472, -0.5236], per_joint=True)  # x(0) [rad]
    qd: list[float] | None = _opt(None, per_joint=True)  # ẋ(0) [rad/s]; None: at rest
    theta_low: float = -1.0  # θ̂(0) ~ U(low, high) with theta_init = "uniform"
    theta_high: float = 1.0  # its upper bound
    # θ̂(0): "uniform" (as printed), "xavier" (the group's code), "patil" (0.5·U(−1, 1))
    theta_init: str = _opt("uniform", choices=("uniform", "xavier", "patil"))


@dataclass(frozen=True)
class NetworkConfig:
    widths: list[int] = _opt([2, 2, 2], item_ge=1)  # D1: three hidden layers of 2, ρ = 28
    activation: str = _opt("tanh", choices=("tanh", "sigmoid", "swish"))  # every hidden layer's
    # input (X − c)/h with Ω = metrics.offtraj_low/high mapped to [−1, 1] ("box"), or as is
    input_scaling: str = _opt("none", choices=("none", "box"))
    # output Φ = s ⊙ Φ̃: s = f_scale ("value"), or per joint the RMS of f over Ω ("model")
    output_scaling: str = _opt("none", choices=("none", "value", "model"))
    f_scale: list[float] = _opt([], item_ge=0)  # s per joint [rad/s²], with "value"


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
    # the least-squares gain Γ (eq. AdaptiveGamma)
    Gamma0: float = _opt(1.0, gt=0)  # Γ(0) = Gamma0·I
    Gamma_lambda_min: float = _opt(1e-4, gt=0)  # λ_Γ,min (D3)
    Gamma_lambda_max: float = _opt(1e4, gt=0)  # λ_Γ,max (D3)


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
    window: int = _opt(200, ge=1)  # stack size: the sliding window, or maxmin's set [samples]
    policy: str = _opt("window", choices=("window", "maxmin"))  # stack/history.py, stack/maxmin.py
    # "current_state": every stack point's Φ, Φ′ taken at the current X — the bug of the
    # group's later code (docs/paper_as_run.md, "Evidence"), a labelled diagnostic, never a default
    evaluate_at: str = _opt("samples", choices=("samples", "current_state"))
    refresh: int = _opt(5, ge=1)  # snapshot refresh period [samples]
    reevaluate: bool = True  # D5: Φ, Φ′ of the stack at the current θ̂
    # the stack's acceleration: the observer's Δ̂ (the method), or "exact" — MuJoCo's true q̈
    # of the sample's step, the sample entering one control step late: an oracle that splits
    # the law's error from the observer's (docs/diagnostics.md), a labelled diagnostic
    acceleration: str = _opt("observer", choices=("observer", "exact"))


@dataclass(frozen=True)
class DitherConfig:
    placement: str = _opt("proj", choices=("proj", "gamma", "none"))  # D2
    shape: str = _opt("printed", choices=("printed", "group"))  # d(t): laws/dither.py


@dataclass(frozen=True)
class SensingConfig:
    """What the controller measures (sim/measure.py); every option off by default: exact."""

    position_noise: float = _opt(0.0, ge=0)  # std of Gaussian noise on q [rad or m]
    counts: int | None = _opt(None, ge=1)  # encoder counts per rev (hinge) or metre (slide)
    velocity: str = _opt("exact", choices=("exact", "difference"))  # q̇, or Δq_meas / dt
    velocity_noise: float = _opt(0.0, ge=0)  # std of noise on a measured q̇ ("exact") [rad/s]
    filter_order: int = _opt(0, choices=(0, 1, 2))  # low-pass on the velocity: none, 1st, 2nd
    cutoff_hz: float = _opt(0.0, ge=0)  # its cut-off [Hz] (> 0 with filter_order > 0)
    delay: int = _opt(0, ge=0)  # the controller sees the measurement of `delay` steps ago


@dataclass(frozen=True)
class ActuationConfig:
    """What the motors apply (sim/actuate.py); every option off by default: the command."""

    torque_noise: float = _opt(0.0, ge=0)  # std of τ's multiplicative noise [fraction]
    delay: int = _opt(0, ge=0)  # the motors apply the command of `delay` steps ago
    ripple: float = _opt(0.0, ge=0)  # torque ripple τ(1 + a sin(p q)): its amplitude a [fraction]
    ripple_periods: float = _opt(6.0, gt=0)  # p: ripple periods per revolution or metre [-]


DISTURBANCES = ("none", "step", "sine")


@dataclass(frozen=True)
class EventsConfig:
    """What happens to the plant during a run (sim/events.py); nothing by default."""

    payload_mass: float = _opt(0.0, ge=0)  # point mass fixed to payload_body [kg]; 0: none
    payload_time: float = _opt(50.0, ge=0)  # when it is added [s]
    payload_body: str = ""  # the body it is fixed to; "": the body of the last joint
    # its position in that body's frame [m]; None: the body's first site, else its centre of mass
    payload_pos: list[float] | None = _opt(None, length=3)
    disturbance: str = _opt("none", choices=DISTURBANCES)  # an external joint torque d(t)
    disturbance_torque: list[float] | None = _opt(None, per_joint=True)  # amplitude [N m]
    disturbance_start: float = _opt(0.0, ge=0)  # [s]
    disturbance_stop: float | None = _opt(None, gt=0)  # [s]; None: until the end
    disturbance_hz: float = _opt(1.0, gt=0)  # frequency of the sine [Hz]


@dataclass(frozen=True)
class MetricsConfig:
    offtraj_points: int = _opt(100, ge=1)  # D6
    offtraj_seed: int = _opt(20240101, ge=0)  # fixed, independent of the run seed
    offtraj_low: Box = -1.0  # X_OT ~ U(low, high): Ω, per coordinate of X or one bound [rad, rad/s]
    offtraj_high: Box = 1.0  # its upper bound [rad, rad/s]
    monitor_every: int = _opt(10, ge=1)  # eigenvalue monitors every k control steps [steps]
    lambda_e: float = _opt(1e-3, ge=0)  # λ_e of Assumption FE: λmin(ΣΦ′ᵀΦ′) ≥ λ_e [-]
    rank_rtol: float = _opt(1e-10, gt=0)  # rank test of Lemma 1 (iii), relative to λmax [-]
    # the truth rule: max_k |q̈_MuJoCo − (f + u)|_k / max(1, |q̈_k|) ≤ truth_tolerance [-]
    truth_tolerance: float = _opt(1e-9, gt=0)
    # the integration rule: max_k |Δq̇/h − q̈_MuJoCo|_k / max(1, |q̈_k|) ≤ integration_tolerance
    # [-] — the size of a first-order step's own error; above it the plant is not the f scored
    integration_tolerance: float = _opt(0.01, gt=0)
    # errors by distance from the data (identify/bands.py): band edges in half-widths of Ω
    band_edges: list[float] = _opt([0.1, 0.3, 0.6], item_ge=0)
    band_points: int = _opt(2000, ge=1)  # uniform test points of Ω
    band_near_points: int = _opt(500, ge=0)  # test points near the visited states


@dataclass(frozen=True)
class OracleConfig:
    omega_points: int = _opt(2000, ge=1)  # uniform samples of Ω (the off-trajectory box)
    trajectory_points: int = _opt(2000, ge=0)  # states of the reference over [0, T]
    sigma: float = _opt(1e-6, ge=0)  # σ of eq. (Loss Function) [-]
    restarts: int = _opt(3, ge=1)  # random starts θ ~ U(theta_low, theta_high), + warm starts
    seed: int = _opt(0, ge=0)  # samples and starts (independent of the run seed)


@dataclass(frozen=True)
class RegressionConfig:  # the regression setting of Sec. II (lbcl_mj/identify/regression.py)
    disturbance: float = _opt(0.05, ge=0)  # bound δ̄ on ‖δ(t)‖ [rad/s²]
    gamma1: float = _opt(0.05, ge=0)  # γ1 of eqs. NLR_ImplementableUpdate1/2
    gamma2: float = _opt(0.005, ge=0)  # γ2 (σ-modification)
    gradient_gain: float = _opt(1.0, gt=0)  # Γ = g I of eq. Gradient Estimator
    sigma: float = _opt(1e-3, ge=0)  # σ of eq. Gradient Estimator
    nlr2_sign: str = _opt("corrected", choices=("corrected", "printed"))  # erratum E3


@dataclass(frozen=True)
class TunedConfig:
    """Each law's adaptation gain as the tuning protocol chose it (``lbcl-mj tune --write``,
    studies/tune.py): Γ(0) = scale·gains.Gamma0 for ``laws[i]``. Written by the tool, not by
    hand; it changes no run of the file — only the "tuned" rows of a comparison read it.
    ``protocol = 0``: not tuned (the comparison tunes on first use and caches the result)."""

    protocol: int = _opt(0, ge=0)  # the protocol's version that wrote it (0: not tuned)
    criterion: str = ""  # what the scan minimised (studies/tune.py, CRITERION)
    seeds: list[int] = _opt([], item_ge=0)  # the tuning seeds (never the reporting ones)
    laws: list[str] = _opt([])  # the laws tuned, in order
    scale: list[float] = _opt([], item_ge=0)  # Γ(0) / gains.Gamma0 chosen for laws[i] [-]


@dataclass(frozen=True)
class Scenario:
    name: str = "scenario"  # in tables, figures and output folders
    description: str = ""  # one line, in reports and `lbcl-mj scenarios`
    law: str = _opt("alg1", choices=law_names)  # what `run` runs (laws/family.py)
    seed: int = _opt(0, ge=0)  # θ̂(0)'s draw when no --seed is given
    sim: SimConfig = field(default_factory=SimConfig)
    plant: PlantConfig = field(default_factory=PlantConfig)
    reference: ReferenceConfig = field(default_factory=ReferenceConfig)
    initial: InitialConfig = field(default_factory=InitialConfig)
    network: NetworkConfig = field(default_factory=NetworkConfig)
    gains: GainsConfig = field(default_factory=GainsConfig)
    projection: ProjectionConfig = field(default_factory=ProjectionConfig)
    observer: ObserverConfig = field(default_factory=ObserverConfig)
    stack: StackConfig = field(default_factory=StackConfig)
    dither: DitherConfig = field(default_factory=DitherConfig)
    sensing: SensingConfig = field(default_factory=SensingConfig)
    actuation: ActuationConfig = field(default_factory=ActuationConfig)
    events: EventsConfig = field(default_factory=EventsConfig)
    metrics: MetricsConfig = field(default_factory=MetricsConfig)
    oracle: OracleConfig = field(default_factory=OracleConfig)
    regression: RegressionConfig = field(default_factory=RegressionConfig)
    tuned: TunedConfig = field(default_factory=TunedConfig)
    source: str = field(default="<defaults>", compare=False)  # the file it came from
    base_dir: str = field(default=".", compare=False)  # resolves relative paths
    notes: tuple[str, ...] = field(default=(), compare=False)  # what loading decided
    # ("section.key", value) the file was loaded with (load_scenario's changes, --set)
    changes: tuple[tuple[str, Any], ...] = field(default=(), compare=False)

    def model_path(self) -> Path:
        """The plant's MJCF, resolved against the scenario file's folder."""
        path = Path(self.base_dir) / self.plant.model
        try:
            return path.resolve()
        except (OSError, RuntimeError):  # a symlink loop: "not found" when it is opened
            return path.absolute()

    def to_dict(self) -> dict[str, Any]:
        """The scenario as resolved (every value, defaults included)."""
        out = dataclasses.asdict(self)
        out.pop("base_dir")
        out["notes"] = list(self.notes)
        out["changes"] = {k: v for k, v in self.changes}
        return out


NOT_FROM_TOML = ("source", "base_dir", "notes", "changes")
# keys of earlier versions, refused with their new name: old dotted key → new dotted key
RENAMED = {
    "gain.gamma0": "gains.Gamma0",
    "gain.lambda_min": "gains.Gamma_lambda_min",
    "gain.lambda_max": "gains.Gamma_lambda_max",
}
