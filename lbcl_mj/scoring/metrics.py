"""Run metrics, exactly as decision D6.

RMS over every control step of [0, T): ‖e‖, ‖u‖ (the paper's "τ"), ‖f(X) − Φ(X, θ̂)‖; the
off-trajectory metric takes, at each step, the mean over the test points of ‖f − Φ‖ and then
the RMS over time. Improvement over the baseline = 1 − metric(law) / metric(baseline).
"""

from __future__ import annotations

import math

import numpy as np

from lbcl_mj._jit import jit

Array = np.ndarray

# clock readings, and whether this process compiled the step: the only metrics a rerun may change
TIMINGS = frozenset({"wall_s", "compile_s", "step_compiled"})


def deterministic(metrics: dict) -> dict:
    """The metrics without clock readings: equal, bit for bit, for the same scenario and seed."""
    return {k: v for k, v in metrics.items() if k not in TIMINGS}


def rms_norm(v: Array) -> float:
    """sqrt(mean_k ‖v_k‖²) for v of shape (K, n); NaN for K = 0."""
    if len(v) == 0:
        return float("nan")
    return float(np.sqrt(np.mean(np.sum(v * v, axis=1))))


def rms(v: Array) -> float:
    """sqrt(mean_k v_k²) for a scalar series."""
    if len(v) == 0:
        return float("nan")
    return float(np.sqrt(np.mean(v * v)))


@jit
def offtraj_error(f_ot: Array, phi_ot: Array) -> float:
    """mean_j ‖f(X_OT,j) − Φ(X_OT,j, θ̂)‖ at one step."""
    d = f_ot - phi_ot
    return float(np.mean(np.sqrt(np.sum(d * d, axis=1))))


def ratio(value: float, reference: float) -> float:
    """value / reference, NaN (undefined) where the reference is 0 or not finite."""
    if not (np.isfinite(reference) and reference != 0):
        return float("nan")
    return float(value / reference)


def improvement(value: float | None, baseline: float | None) -> float:
    """1 − value/baseline (positive = better than the baseline); NaN if the baseline is 0 or
    either is missing (None)."""
    if value is None or baseline is None or baseline == 0:
        return float("nan")
    return float(1.0 - value / baseline)


def _worst(residual: Array) -> float:
    """The largest residual measured (NaN when none was: no step reached the physics)."""
    finite = residual[np.isfinite(residual)]
    return float(finite.max()) if len(finite) else float("nan")


def _offtraj_extremes(t: Array, off: Array) -> dict[str, float]:
    """min over the run of e_OT(t), when, and e_OT at the last step that has it (NaN: none)."""
    ok = np.isfinite(off)
    if not ok.any():
        return dict.fromkeys(("f_offtraj_min", "f_offtraj_min_t", "f_offtraj_final"), math.nan)
    k = int(np.argmin(np.where(ok, off, np.inf)))
    return {
        "f_offtraj_min": float(off[k]),
        "f_offtraj_min_t": float(t[k]),
        "f_offtraj_final": float(off[ok][-1]),
    }


def run_metrics(series: dict[str, Array], t_delta: float, f_ot: Array) -> dict[str, float]:
    """The D6 metrics of one run (partial runs included) from its recorded series.

    ``rms_f_reference`` and ``offtraj_f_reference`` are what f̂ ≡ 0 would score (RMS‖f‖ along
    the run, mean ‖f(X_OT)‖): the scale that says whether an error is small; ``rel_f`` and
    ``rel_f_offtraj`` are the errors relative to them. ``truth_residual_max`` is the largest
    |q̈_MuJoCo − (f + u)| seen along the run: how exactly the truth describes the plant.
    ``rms_f_late`` and ``rms_f_offtraj_late`` are the same RMS over the second half of the run
    only: what was learned, without the start-up transient. ``f_offtraj_min`` (at
    ``f_offtraj_min_t``) and ``f_offtraj_final`` are the off-trajectory error e_OT(t) at its
    best and at the end: a late drift away from what was learned shows as final > min.
    """
    after = series["t"] >= t_delta - 1e-9
    f_err = series["f"] - series["f_hat"]
    out = {
        "rms_e": rms_norm(series["e"]),
        "rms_u": rms_norm(series["u"]),
        "rms_tau": rms_norm(series["tau"]),
        "rms_f": rms_norm(f_err),
        "rms_f_offtraj": rms(series["f_off_err"]),
        "rms_f_reference": rms_norm(series["f"]),
        "offtraj_f_reference": float(np.mean(np.linalg.norm(f_ot, axis=1))),
        "rms_observer_error_after_t_delta": rms_norm(series["delta_tilde"][after]),
        "truth_residual_max": _worst(series["truth_residual"]),
    }
    late = series["t"] >= 0.5 * (series["t"][-1] if len(f_err) else 0.0)
    out["rms_f_late"] = rms_norm(f_err[late])
    out["rms_f_offtraj_late"] = rms(series["f_off_err"][late])
    out["rms_e_late"] = rms_norm(series["e"][late])  # tracking without the start's transient
    out["rms_e_settled"] = rms_norm(series["e"][series["t"] >= SETTLED])
    out.update(_offtraj_extremes(series["t"], series["f_off_err"]))
    out["rel_f"] = ratio(out["rms_f"], out["rms_f_reference"])  # undefined for f ≡ 0
    out["rel_f_offtraj"] = ratio(out["rms_f_offtraj"], out["offtraj_f_reference"])
    return out


SETTLED = 5.0  # [s]: rms_e_settled is RMS ‖e‖ from here on, after the initial transient
RECOVERY_WINDOW = 1.0  # trailing RMS window of the recovery test [s]
RECOVERY_SPAN = 5.0  # the spans "before" (just before the event) and "after" (the run's end) [s]
RECOVERY_BAND = 1.2  # recovered: back within 20 % of the level before the event [-]
NOTHING_TO_RECOVER = 0.9  # before the event at ≥ this × f̂ ≡ 0's error: nothing learned [-]


def trailing_rms(t: Array, v: Array, window: float) -> Array:
    """sqrt(mean of ‖v‖² over (t_k − window, t_k]) at every step (K,), v of shape (K, n)."""
    c = np.concatenate(([0.0], np.cumsum(np.sum(v * v, axis=1))))
    start = np.searchsorted(t, t - window + 1e-9)
    count = np.arange(1, len(t) + 1) - start
    return np.sqrt((c[1:] - c[start]) / count)


def recovery_metrics(series: dict[str, Array], t_event: float) -> dict[str, float | None]:
    """Before and after an event at ``t_event`` (a payload, a disturbance's start): RMS of
    ‖f − f̂‖ (f of the moment) and of ‖e‖ over the 5 s before it and the run's last 5 s, the
    peak of the 1-s trailing RMS of ‖f − f̂‖ after it, and two times, from the event:

    - ``event_settled_s``: until the 1-s trailing RMS stays within 20 % of the level before to
      the end of the run (None: not settled) — recovery;
    - ``event_first_dip_s``: to the first step whose 1-s window lies after the event and is
      within 20 % (None: never) — a first dip, which may not last (``event_recovery_s``, its
      earlier name, kept with the same value for earlier results).

    ``event_nothing_to_recover``: the error before the event was within 10 % of f̂ ≡ 0's
    (RMS ‖f‖ there): the law had learned nothing to recover. The shortest time either can
    report is the 1-s window. The run reaches t_event (runs.finish checks)."""
    t = series["t"]
    f_err = series["f"] - series["f_hat"]
    before = (t >= t_event - RECOVERY_SPAN) & (t < t_event)
    after = t >= max(t_event, t[-1] - RECOVERY_SPAN)
    level = trailing_rms(t, f_err, RECOVERY_WINDOW)
    past = t >= t_event + RECOVERY_WINDOW - 1e-9
    pre = rms_norm(f_err[before])
    within = past & (level <= RECOVERY_BAND * pre)
    back = np.flatnonzero(within)
    outside = np.flatnonzero(past & ~within)
    first_in = outside[-1] + 1 if len(outside) else (np.flatnonzero(past)[0] if past.any() else 0)
    settled = float(t[first_in] - t_event) if first_in < len(t) and within[-1] else None
    dip = float(t[back[0]] - t_event) if len(back) else None
    zero = rms_norm(series["f"][before])
    return {
        "event_t": float(t_event),
        "event_f_before": pre,
        "event_f_after": rms_norm(f_err[after]),
        "event_f_peak": float(np.max(level[t >= t_event])) if np.any(t >= t_event) else math.nan,
        "event_e_before": rms_norm(series["e"][before]),
        "event_e_after": rms_norm(series["e"][after]),
        "event_recovery_s": dip,
        "event_first_dip_s": dip,
        "event_settled_s": settled,
        "event_nothing_to_recover": bool(pre >= NOTHING_TO_RECOVER * zero) if zero else True,
    }


TRACKING_FAILED = 0.5  # RMS ‖e‖ above this fraction of the reference's RMS size: failed [-]


def validity_metrics(
    series: dict[str, Array], truth_tol: float, integration_tol: float, first_order: bool = True
) -> dict:
    """The truth rule and the integration rule (docs/decisions.md, "The truth rule"): the
    residual |q̈_MuJoCo − (f + u)| and the integration gap |Δq̇/h − q̈| per step, each over
    max(1, |q̈|); their worst values, and whether they hold. The integration rule applies to a
    ``first_order`` step only (not RK4: scoring.integration_gap)."""
    scale = series["truth_scale"]
    rel = _worst(series["truth_residual"] / scale) if len(scale) else float("nan")
    gap = _worst(series["integration_gap"])
    gap_rel = _worst(series["integration_gap"] / scale) if len(scale) else float("nan")
    return {
        "truth_residual_rel_max": rel,
        "truth_tolerance": truth_tol,
        "truth_valid": bool(rel <= truth_tol),  # NaN (no q̈ measured): False
        "integration_gap_max": gap,
        "integration_gap_rel_max": gap_rel,
        "integration_tolerance": integration_tol,
        "integration_valid": bool(gap_rel <= integration_tol) if first_order else True,
        "integration_rule": "first-order step" if first_order else "not tested (RK4)",
    }


def tracking_metrics(series: dict[str, Array], offset: Array) -> dict:
    """Whether the arm tracked at all: RMS ‖e‖ against the reference's own RMS size
    (RMS ‖x_d − offset‖); failed above :data:`TRACKING_FAILED` of it."""
    size = rms_norm(series["x_d"] - offset)
    ratio = rms_norm(series["e"]) / size if size and size > 0 else float("nan")
    return {"tracking_ratio": ratio, "tracking_failed": bool(ratio > TRACKING_FAILED)}
