"""``lbcl-mj adapt MODEL.xml -o OUT.xml --scenario OUT.toml``: a starter scenario a user can run
at once, with a physics the tool has tried.

The rule, for any serial arm of n joints (:func:`starter`):

- **reference**: one sine per joint, x_d,j = c_j + A_j sin(ω_j t + φ_j), A_j = min(0.3 rad,
  0.2 × the joint's usable range), ω_j = 0.5 + 0.1 j rad/s, φ_j = j π/4; the centre c_j is
  the original file's ``home`` keyframe (else its first keyframe, else the range's middle),
  moved inside [lo + A_j, hi − A_j] (lo, hi: the range less the joint's margin);
- **start** on the reference: q(0) = x_d(0), q̇(0) = ẋ_d(0);
- **Ω** = c ± 0.6 rad per joint (inside the range) × |q̇| ≤ 0.8 rad/s;
- **network**: the paper's widths (as every shipped n-joint scenario), ρ growing with n
  through the first and last layers; the problem scaled (Ω mapped to [−1, 1], Φ = s ⊙ Φ̃ with
  s the RMS of f over Ω from the model), which helps published arms whose f is far from unit
  size;
- **physics**, chosen by trying the :data:`LADDER` in order: the file's own integrator and
  step, then Euler at 1 ms, then RK4 at the file's step and at finer steps. Each candidate
  runs a :data:`PROBE` s probe of the scenario itself (baseline law, the scenario's own
  validation), and it passes when the run neither diverges nor saturates the motors for more
  than :data:`SATURATED_MAX` of its steps, the truth and integration rules hold and the
  arm follows its reference at all (RMS ‖e‖ at most :data:`TRACKING_MAX` × the reference's
  size: a score whose tracking failed means nothing, f̂ being fitted off the reference). The first
  that passes is written, with a comment saying why each earlier one failed. When none
  passes, nothing is written and the error names the one that came closest.
"""

from __future__ import annotations

import dataclasses
import os
import tempfile
from pathlib import Path

import mujoco
import numpy as np

from lbcl_mj.errors import ConfigError, LbclError, ModelError
from lbcl_mj.io import write_text
from lbcl_mj.plant import compile_model
from lbcl_mj.plant.integration import RK4_LIMIT, damping_ratio, stable_step
from lbcl_mj.runs import run, whole
from lbcl_mj.scenario import load_scenario

AMPLITUDE = 0.3  # [rad or m] the largest sine per joint
RANGE_SHARE = 0.2  # of a joint's usable range: the sine's amplitude on a short range
OMEGA0, OMEGA_STEP = 0.5, 0.1  # [rad/s] ω_j = OMEGA0 + j · OMEGA_STEP
BOX_Q = 0.6  # [rad or m] Ω's half-width in q around the centre
BOX_QD = 0.8  # [rad/s or m/s] Ω's bound on |q̇|
CONTROL_DT = 0.01  # [s] the controller's period (100 Hz)
PROBE = 5.0  # [s] of each physics candidate's probe run
SATURATED_MAX = 0.05  # share of the probe's steps at the motors' limits that still passes
TRACKING_MAX = 2.0  # RMS ‖e‖ / the reference's RMS size above which the probe fails: not
#                     following at all (a milder failure over 5 s with f̂ still learning may be
#                     the transient the full run outgrows; the run's own verdict says so then)
LADDER = (  # (words, integrator or None = the file's, physics_dt or None = the file's)
    ("the file's own integrator and step", None, None),
    ("Euler at 1 ms", "Euler", 1e-3),
    ("RK4 at the file's step", "RK4", None),
    ("RK4 at 1 ms", "RK4", 1e-3),
    ("RK4 at 0.5 ms", "RK4", 5e-4),
    ("RK4 at 0.25 ms", "RK4", 2.5e-4),
    ("RK4 at 0.1 ms", "RK4", 1e-4),
)


@dataclasses.dataclass(frozen=True, kw_only=True)
class Tried:
    """One physics candidate and what its probe found."""

    words: str
    integrator: str
    physics_dt: float  # [s]
    problems: tuple[str, ...]  # empty: it passed


@dataclasses.dataclass(frozen=True, kw_only=True)
class Starter:
    """The written scenario, the physics chosen and every candidate tried."""

    path: Path
    chosen: Tried
    tried: tuple[Tried, ...]


def home_of(original: str | Path, joints: tuple[str, ...]) -> dict[str, float]:
    """The joints' positions in the original file's keyframe "home" (else its first one);
    {} when it has none or does not compile."""
    try:
        m = mujoco.MjModel.from_xml_path(str(original))
    except ValueError:
        return {}
    if m.nkey == 0:
        return {}
    k = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_KEY, "home")
    qpos = m.key_qpos[k if k >= 0 else 0]
    out = {}
    for name in joints:
        j = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, name)
        if j >= 0:
            out[name] = float(qpos[m.jnt_qposadr[j]])
    return out


def reference_for(info, home: dict[str, float]) -> dict[str, np.ndarray]:
    """The module docstring's reference, start and Ω for the arm ``info`` (plant/intake's
    ArmInfo)."""
    n = info.n
    lo = np.where(info.limited, info.ranges[:, 0] + info.margins, -np.inf)
    hi = np.where(info.limited, info.ranges[:, 1] - info.margins, np.inf)
    width = np.where(info.limited, hi - lo, np.inf)
    amp = np.minimum(AMPLITUDE, RANGE_SHARE * width)
    with np.errstate(invalid="ignore"):  # an unlimited joint's −∞ + ∞, not taken
        middle = np.where(info.limited, 0.5 * (lo + hi), 0.0)
    centre = np.array([home.get(name, middle[j]) for j, name in enumerate(info.joints)])
    centre = np.where(info.limited, np.clip(centre, lo + amp, hi - amp), centre)
    omega = OMEGA0 + OMEGA_STEP * np.arange(n)
    phase = 0.25 * np.pi * np.arange(n)
    q0 = centre + amp * np.sin(phase)
    qd0 = amp * omega * np.cos(phase)
    q_lo = np.maximum(centre - BOX_Q, lo)
    q_hi = np.minimum(centre + BOX_Q, hi)
    return {
        "amplitude": amp,
        "omega": omega,
        "phase": phase,
        "offset": centre,
        "q0": q0,
        "qd0": qd0,
        "low": np.concatenate([q_lo, np.full(n, -BOX_QD)]),
        "high": np.concatenate([q_hi, np.full(n, BOX_QD)]),
    }


def _list(values) -> str:
    return "[" + ", ".join(f"{float(v):.12g}" for v in values) + "]"


def scenario_text(name: str, model: str, info, ref: dict, physics: Tried, notes: list[str]) -> str:
    """The starter scenario's TOML (module docstring), ``physics`` its [sim] and ``notes``
    the physics ladder's comments."""
    why = "".join(f"# {line}\n" for line in notes)
    lines = [
        f"# A starter scenario written by `lbcl-mj adapt --scenario` for {model}: one sine per",
        "# joint around the file's home pose, Ω around it, the paper's network on the scaled",
        "# problem (lbcl_mj/studies/starter.py states the rule). Edit freely.",
        f'name = "{name}"',
        f'description = "{info.n}-joint arm from {Path(model).name}: one sine per joint"',
        'law = "alg1"',
        "",
        why + "[sim]",
        "duration = 100.0  # [s]",
        f"control_dt = {CONTROL_DT}  # [s]",
        f"physics_dt = {physics.physics_dt:g}  # MuJoCo step [s], chosen by the probe above",
        f'integrator = "{physics.integrator}"',
        "",
        "[plant]",
        'kind = "arm"',
        f'model = "{model}"',
        "",
        "[reference]",
        'label = "sines"',
        f"amplitude = {_list(ref['amplitude'])}  # [rad]",
        f"omega = {_list(ref['omega'])}  # [rad/s]",
        f"phase = {_list(ref['phase'])}  # [rad]",
        f"offset = {_list(ref['offset'])}  # the home pose, inside the ranges [rad]",
        "",
        "[initial]",
        f"q = {_list(ref['q0'])}  # on the reference [rad]",
        f"qd = {_list(ref['qd0'])}  # ẋ_d(0) [rad/s]",
        "",
        "[metrics]",
        "offtraj_points = 100",
        f"offtraj_low = {_list(ref['low'])}  # Ω: home ± {BOX_Q} rad, |q̇| ≤ {BOX_QD} rad/s",
        f"offtraj_high = {_list(ref['high'])}",
        "",
        "[network]",
        'input_scaling = "box"     # Ω → [-1, 1]',
        'output_scaling = "model"  # s_j = RMS of f_j over Ω (from the model)',
        "",
    ]
    return "\n".join(lines)


def _candidates(info) -> list[Tried]:
    """The ladder's distinct candidates whose step divides the control period."""
    out, seen = [], set()
    for words, integrator, dt in LADDER:
        integrator = integrator or info.integrator
        dt = dt or info.timestep
        steps = CONTROL_DT / dt
        if (integrator, dt) in seen or abs(steps - round(steps)) > 1e-9 or steps < 1:
            continue
        seen.add((integrator, dt))
        out.append(Tried(words=words, integrator=integrator, physics_dt=dt, problems=()))
    return out


def _probe(path: Path, cand: Tried, joints: tuple[str, ...]) -> Tried:
    """The candidate's probe run (module docstring) and what failed."""
    changes = {
        "law": "baseline",
        "sim.duration": PROBE,
        "sim.integrator": cand.integrator,
        "sim.physics_dt": cand.physics_dt,
    }
    try:
        sc = load_scenario(path, changes)
        result = whole(run(sc)[0])
    except (LbclError, ValueError) as exc:
        return dataclasses.replace(cand, problems=(f"refused: {exc}",))
    m, problems = result.metrics, []
    if result.diverged:
        problems.append(f"diverged after {m['steps']} of {m['steps_planned']} steps")
    if m.get("saturated_share", 0.0) > SATURATED_MAX:
        problems.append(f"{100 * m['saturated_share']:.0f} % of the steps at the motors' limits")
    if not m.get("truth_valid", False) and not result.diverged:
        problems.append(f"the truth rule fails ({m['truth_residual_rel_max']:.3g} relative)")
    if m.get("integration_valid") is False:
        problems.append(f"the integration rule fails ({m['integration_gap_rel_max']:.3g})")
    if m.get("tracking_ratio", 0.0) > TRACKING_MAX and not result.diverged:
        rms = np.sqrt(np.mean(np.square(result.series["e"]), axis=0))
        j = int(np.argmax(rms))
        fmax = float(np.max(np.abs(result.series["f"][:, j])))
        problems.append(
            f"no tracking (RMS ‖e‖ {m['tracking_ratio']:.3g}× the reference's size; worst "
            f"joint '{joints[j]}', {rms[j]:.3g} rad, where |f| reaches {fmax:.3g} rad/s²: "
            "too fast for the 100 Hz controller)"
        )
    return dataclasses.replace(cand, problems=tuple(problems))


def starter(original: str | Path, adapted: str | Path, out: str | Path, progress=None) -> Starter:
    """Write the starter scenario ``out`` for the adapted model ``adapted`` (made from
    ``original``, whose keyframe gives the home pose), the physics tried on the ladder; raise
    :class:`~lbcl_mj.errors.ConfigError` naming the closest candidate when none passes
    (nothing written then). ``progress(text)``: told of each candidate as it is tried."""
    out, adapted = Path(out), Path(adapted)
    if out.suffix != ".toml":
        raise ConfigError(f"--scenario {out}: a scenario file ends in .toml")
    compiled = compile_model(adapted)
    info = compiled.info
    ref = reference_for(info, home_of(original, info.joints))
    model = Path(_relative(adapted, out.parent)).as_posix()
    name = out.stem.replace("-", "_")
    tried: list[Tried] = []
    for cand in _candidates(info):
        if progress:
            progress(f"trying {cand.words} ({cand.integrator}, {cand.physics_dt:g} s)")
        text = scenario_text(name, model, info, ref, cand, [])
        tried.append(_probe_text(out, text, cand, info.joints))
        result = tried[-1]
        if not result.problems:
            notes = [f"physics: {result.words} passed a {PROBE:g} s probe (baseline law)"]
            notes += [f"  tried first: {t.words}: {'; '.join(t.problems)}" for t in tried[:-1]]
            write_text(out, scenario_text(name, model, info, ref, result, notes))
            return Starter(path=out, chosen=result, tried=tuple(tried))
    best = min(tried, key=_distance) if tried else None
    if best is None:
        raise ModelError(f"{adapted}: no physics step divides the control period {CONTROL_DT} s")
    raise ConfigError(
        f"--scenario {out}: no physics on the ladder passed its probe; the closest, "
        f"{best.words} ({best.integrator}, {best.physics_dt:g} s): {'; '.join(best.problems)}"
        + _stiff(compiled.model, ref["q0"], tried)
    )


def _distance(t: Tried) -> tuple[int, bool]:
    """How far a candidate is from passing: its problems, a divergence farther than the rest."""
    return len(t.problems), any("diverged" in p for p in t.problems)


def _stiff(model: mujoco.MjModel, q0: np.ndarray, tried: list[Tried]) -> str:
    """Why no candidate held, when the arm is too stiff for the ladder's steps: RK4 diverged
    on every step tried and damping·dt/λmin(M) at the start asks a step below the ladder's
    finest; "" otherwise."""
    rk4 = [t for t in tried if t.integrator == "RK4"]
    if not rk4 or not all(any("diverged" in p for p in t.problems) for t in rk4):
        return ""
    h = model.opt.timestep
    ratio = damping_ratio(model, q0)
    need = stable_step(RK4_LIMIT, h, ratio) if ratio > 0 else float("inf")
    if need >= min(t.physics_dt for t in rk4):
        return ""
    return (
        f" — the arm is stiff: damping·dt / λmin(M) = {ratio:.3g} at the start (dt = {h:g} s), "
        f"so RK4 is stable only for sim.physics_dt ≤ {need:.2g} s ({CONTROL_DT / need:.0f} "
        "steps per control step), and Euler's implicit damping departs from q̈ until dt is as "
        "small; set them by hand (slow), or add the motors' armature the file leaves out"
    )


def _probe_text(out: Path, text: str, cand: Tried, joints: tuple[str, ...]) -> Tried:
    """Probe ``cand`` on the scenario ``text``, written beside ``out`` for the run to read as
    the user's will (the model's relative path the same), then removed."""
    out.parent.mkdir(parents=True, exist_ok=True)
    fd, name = tempfile.mkstemp(prefix=f".{out.stem}.probe.", suffix=".toml", dir=out.parent)
    try:
        with os.fdopen(fd, "w", encoding="utf-8") as fh:
            fh.write(text)
        return _probe(Path(name), cand, joints)
    finally:
        os.unlink(name)


def _relative(path: Path, folder: Path) -> str:
    """``path`` relative to ``folder`` (both resolved)."""
    return os.path.relpath(path.resolve(), folder.resolve())
