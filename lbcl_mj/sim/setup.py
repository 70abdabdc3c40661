"""Everything a run needs, built once from a scenario (no state that changes during a run).

``with build(sc, law) as setup:`` — the setup owns the run's plant (``plant/kinds``: one
compile of the MJCF for the plant and its truth) and closes it when the block ends.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np

from lbcl_mj.control.observer import INPUT_SIGNS
from lbcl_mj.control.reference import SumOfSines, sum_of_sines
from lbcl_mj.errors import ConfigError
from lbcl_mj.laws import Law, get_law, law_names
from lbcl_mj.network import DNN
from lbcl_mj.network.init import draw_theta
from lbcl_mj.network.rbf import RBF, RBF_POINTS, RBF_STREAM, rbf_for
from lbcl_mj.network.regressor import PAPER_BASES, Regressor, regressor_for
from lbcl_mj.plant import MujocoPlant, PlantKind, open_plant
from lbcl_mj.plant.kinds import Truth, get_kind
from lbcl_mj.scenario import Scenario
from lbcl_mj.scenario.fit import box
from lbcl_mj.sim.actuate import Actuation, actuation_for
from lbcl_mj.sim.events import Events, PayloadChange, change_step, events_for
from lbcl_mj.sim.measure import Sensing, sensing_for

Array = np.ndarray
F_SCALE_POINTS = 2000  # samples of Ω for output_scaling = "model"
REGRESSOR_POINTS = 500  # samples of Ω the regressor's columns are scaled over


@dataclass(frozen=True)
class Setup:
    scenario: Scenario
    law: Law
    net: DNN | RBF | Regressor  # the law's model (laws/family.py, Law.model)
    kind: PlantKind
    plant: MujocoPlant
    truth: Truth  # f(X), batched, for scoring
    reference: SumOfSines
    input_sign: float  # observer E1: +1 corrected, −1 printed
    gains: dict[str, float]  # β, γ1, γ2, γ3 as the law uses them (laws/family.py)
    eps: float  # projection boundary layer ε
    steps: int  # control steps K
    substeps: int  # physics steps per control step
    X_ot: Array  # off-trajectory test points (P, 2n)
    f_ot: Array  # f(X_ot), (P, n)
    change: PayloadChange | None = None  # a payload during the run (sim/events.py)
    sensing: Sensing | None = None  # what the controller measures (sim/measure.py)
    actuation: Actuation | None = None  # what the motors apply (sim/actuate.py)
    events: Events | None = None  # the disturbance torque (sim/events.py)

    def segments(self) -> list[tuple[int, Truth, Array]]:
        """(first control step, truth, f(X_ot)) of each stretch of the run with one f: one,
        or two around a payload change."""
        out = [(0, self.truth, self.f_ot)]
        if self.change is not None:
            out.append((self.change.k, self.change.truth, self.change.f_ot))
        return out

    @property
    def final_truth(self) -> Truth:
        """f at the end of the run: what θ̂(T) is scored against."""
        return self.segments()[-1][1]

    @property
    def final_f_ot(self) -> Array:
        return self.segments()[-1][2]

    def close(self) -> None:
        """Release the plant (its slot of the native force callback)."""
        self.plant.close()

    def __enter__(self) -> Setup:
        return self

    def __exit__(self, *exc) -> None:
        self.close()


def offtraj_points(sc: Scenario, n_in: int, count: int | None = None, stream: int = 0) -> Array:
    """The fixed off-trajectory test set (D6) in Ω: its own seed (plus ``stream`` for other
    uses of Ω), independent of the run seed."""
    m = sc.metrics
    lo, hi = box(sc, n_in)
    rng = np.random.default_rng(m.offtraj_seed + stream)
    return rng.uniform(lo, hi, size=(count or m.offtraj_points, n_in))


def applicable_laws(sc: Scenario, laws=None) -> tuple[str, ...]:
    """``laws`` (default: every registered one) that can run on the scenario's plant: a law on
    the known-structure model needs a rigid-body arm or the paper's f1/f2 (network/regressor.py)."""
    structured = get_kind(sc.plant.kind).rigid_body or (
        sc.plant.kind == "paper" and sc.plant.drift in PAPER_BASES
    )
    return tuple(
        law for law in (laws or law_names()) if get_law(law).model != "regressor" or structured
    )


def initial_theta(sc: Scenario, net: DNN | RBF, seed: int) -> Array:
    """θ̂(0) from ``default_rng(seed)`` as ``initial.theta_init`` says (network/init.py; shared
    across the DNN's laws); 0 for a model linear in θ (the RBF comparator starts at f̂ ≡ 0:
    a random start of a linear model only adds error)."""
    if getattr(net, "linear", False):
        return np.zeros(net.rho)
    init = sc.initial
    return draw_theta(
        net, np.random.default_rng(seed), init.theta_init, init.theta_low, init.theta_high
    )


def network_scaling(sc: Scenario, n: int, truth=None) -> dict[str, Array | None]:
    """The network's fixed scaling (dnn.py): Ω mapped to [−1, 1] with ``input_scaling = "box"``;
    the output scale ``f_scale`` ("value"), or per joint the RMS of the truth's f over 2 000
    points of Ω ("model": one magnitude per joint taken from the model, not the function)."""
    net, out = sc.network, {"input_center": None, "input_halfwidth": None, "output_scale": None}
    if net.input_scaling == "box":
        lo, hi = box(sc, 2 * n)
        out["input_center"], out["input_halfwidth"] = 0.5 * (lo + hi), 0.5 * (hi - lo)
    if net.output_scaling == "value":
        out["output_scale"] = np.array(net.f_scale, dtype=float)
    elif net.output_scaling == "model":
        f = truth(offtraj_points(sc, 2 * n, F_SCALE_POINTS, stream=1))
        out["output_scale"] = np.sqrt(np.mean(f * f, axis=0))
    return out


def build_network(
    sc: Scenario, n: int = 2, truth=None, model: str = "dnn"
) -> DNN | RBF | Regressor:
    """Φ of the scenario: 2n inputs, n outputs (``truth`` only for output_scaling = "model");
    ``model`` "rbf": the RBF comparator with as many weights as the DNN (network/rbf.py),
    its centres fitted to Ω."""
    scaling = network_scaling(sc, n, truth) if truth is not None else {}
    dnn = DNN(2 * n, sc.network.widths, n, sc.network.activation, **scaling)
    if model == "dnn":
        return dnn
    if model == "regressor":
        if truth is None:
            raise ConfigError("the regressor comparator is built from the plant's truth")
        return regressor_for(truth, offtraj_points(sc, 2 * n, REGRESSOR_POINTS, stream=RBF_STREAM))
    lo, hi = box(sc, 2 * n)
    points = offtraj_points(sc, 2 * n, RBF_POINTS, stream=RBF_STREAM)
    return rbf_for(points, lo, hi, dnn.rho, n, scaling.get("output_scale"))


def build(sc: Scenario, law_name: str | None = None, seed: int | None = None) -> Setup:
    """Assemble everything a run needs from a validated scenario — the plant and its truth,
    the law's model, the reference, the test points, a payload change, the sensing, the
    drive and the disturbance (their noise streams from ``seed``, default the scenario's) —
    in this one place; use it as ``with build(sc) as setup:``."""
    law = get_law(law_name or sc.law)
    plant = open_plant(
        sc.plant.kind,
        sc.model_path(),
        physics_dt=sc.sim.physics_dt,
        integrator=sc.sim.integrator,
        options=dataclasses.asdict(sc.plant),
    )
    try:
        return _assemble(sc, law, plant, sc.seed if seed is None else seed)
    except BaseException:
        plant.close()
        raise


def _assemble(sc: Scenario, law: Law, plant, seed: int) -> Setup:
    net = build_network(sc, plant.sim.n, plant.truth, law.model)
    ref = sc.reference
    X_ot = offtraj_points(sc, net.n_in)
    ev, change = sc.events, None
    steps = round(sc.sim.duration / sc.sim.control_dt)
    if ev.payload_mass > 0:
        model, truth = plant.loaded(ev.payload_body, ev.payload_mass, np.array(ev.payload_pos))
        k = change_step(ev.payload_time, sc.sim.control_dt)
        change = PayloadChange(k=k, model=model, truth=truth, f_ot=truth(X_ot))
    return Setup(
        scenario=sc,
        law=law,
        net=net,
        kind=plant.kind,
        plant=plant.sim,
        truth=plant.truth,
        reference=sum_of_sines(ref.amplitude, ref.omega, ref.phase, ref.offset),
        input_sign=INPUT_SIGNS[sc.observer.input_sign],
        gains=law.gains(dataclasses.asdict(sc.gains)),
        eps=sc.projection.epsilon_frac * sc.projection.theta_bar**2,
        steps=steps,
        substeps=round(sc.sim.control_dt / plant.sim.model.opt.timestep),
        X_ot=X_ot,
        f_ot=plant.truth(X_ot),
        change=change,
        sensing=sensing_for(sc, plant.sim.info.kinds, steps, seed),
        actuation=actuation_for(sc, plant.sim.info.kinds, steps, seed),
        events=events_for(sc, net.n_out, steps),
    )
