"""State-derivative observer: Δ̂ → ẍ with the corrected sign (E1), not with the printed one."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from conftest import REPO, paper_scenario

from lbcl_mj.control.observer import (
    DELTA0,
    INTEGRAL,
    R_HAT,
    R_TILDE0,
    U0,
    advance_form,
    observer_start,
    output_form,
    settling_time,
)
from lbcl_mj.errors import ConfigError, ScenarioError
from lbcl_mj.runs import run
from lbcl_mj.scenario import load_scenario

MODEL = REPO / "models" / "paper_plant.xml"

ALPHA1, ALPHA2, K_DELTA = 15.0, 50.0, 20.0  # the paper's gains [1/s]
LAMBDA1 = min(K_DELTA, 2 * ALPHA2)  # Lemma ObserverLemma


def known_signal(t: float):
    """x(t) with ẍ = f + u, f(t) = sin(0.5t) slow (|ḟ| ≤ δ_f = 0.5), u(t) = 5 sin(3t) fast."""
    x = -4 * math.sin(0.5 * t) - (5 / 9) * math.sin(3 * t)
    xd = -2 * math.cos(0.5 * t) - (5 / 3) * math.cos(3 * t)
    xdd = math.sin(0.5 * t) + 5 * math.sin(3 * t)
    return np.array([x]), np.array([xd]), np.array([xdd]), np.array([5 * math.sin(3 * t)])


def observer_error(sign: float, dt: float, T: float) -> tuple[np.ndarray, np.ndarray]:
    """‖z‖ = ‖[r̃; Δ̃]‖ along the known signal (x_d = 0, so e = x, r = ẋ + α1 x)."""
    obs, ts, zs = None, [], []
    for k in range(round(T / dt)):
        t = k * dt
        x, xd, xdd, u = known_signal(t)
        r = xd + ALPHA1 * x
        if obs is None:
            obs = observer_start(r, u, False, 0.0)
        r_tilde, delta_hat = output_form(
            r,
            u,
            obs[R_HAT],
            obs[INTEGRAL],
            obs[R_TILDE0],
            obs[U0],
            obs[DELTA0],
            K_DELTA,
            ALPHA2,
            sign,
        )
        ts.append(t)
        zs.append(math.hypot(r_tilde[0], xdd[0] - delta_hat[0]))
        obs[R_HAT], obs[INTEGRAL] = advance_form(
            obs[R_HAT], obs[INTEGRAL], r_tilde, delta_hat, np.zeros(1), xd, ALPHA1, ALPHA2, dt
        )
    return np.array(ts), np.array(zs)


def test_corrected_observer_meets_the_lemma_bound():
    """z(t0) = 0, so Lemma ObserverLemma bounds ‖z‖ by δ_f/√(k_Δ Λ1) = 0.025 (continuous time);
    the Euler discretisation at dt = 1e-4 s may add at most 20 %."""
    bound = 0.5 / math.sqrt(K_DELTA * LAMBDA1)
    t, z = observer_error(+1.0, 1e-4, 3.0)
    assert z[t >= 0.5].max() <= 1.2 * bound


def test_printed_sign_does_not_track():
    """With −(u(t) − u(t0)) the error is driven by 2u̇ (= 30 cos 3t) and stays ≥ 1 rad/s²."""
    t, z = observer_error(-1.0, 1e-4, 3.0)
    assert z[t >= 0.5].max() > 1.0


@pytest.fixture(scope="module")
def loop_errors():
    out = {}
    for sign in ("corrected", "printed"):
        sc = paper_scenario("f1_circular", duration=8.0, observer={"input_sign": sign})
        result, _ = run(sc, "baseline", 0)
        s = result.series
        out[sign] = (s["t"], np.linalg.norm(s["delta_tilde"], axis=1))
    return out


def test_observer_tracks_qdd_in_the_loop_after_t_delta(loop_errors):
    """On the paper plant (f1, circular, 100 Hz): ‖ẍ − Δ̂‖ ≤ 0.05 rad/s² for t ≥ t_Δ = 3 s."""
    t, err = loop_errors["corrected"]
    assert err[t >= 3.0].max() <= 0.05
    assert err[0] > 100  # it starts far off: Δ̂(t0) = 0 while ẍ(t0) = f + u(t0)


def test_printed_sign_is_worse_in_the_loop(loop_errors):
    t, ok = loop_errors["corrected"]
    _, bad = loop_errors["printed"]
    assert bad[t >= 3.0].max() > 1.5 * ok[t >= 3.0].max()
    early = (t >= 0.5) & (t < 3.0)
    assert bad[early].max() > 5 * ok[early].max()


def test_settling_time_is_where_the_lemma_bound_meets_the_accuracy():
    k, a2, df, acc, z0 = 20.0, 50.0, 3.0, 0.2, 40.0
    t = settling_time(k, a2, df, acc, z0, t0=1.0)
    lam1 = min(k, 2 * a2)
    tau = t - 1.0
    bound2 = z0**2 * np.exp(-lam1 * tau) + df**2 / (k * lam1) * (1 - np.exp(-lam1 * tau))
    assert np.isclose(bound2, acc**2, rtol=1e-12)
    assert settling_time(k, a2, df, 50.0, z0) == 0.0  # already inside: t0
    with pytest.raises(ConfigError, match="infeasible"):
        settling_time(k, a2, df, df / np.sqrt(k * lam1), z0)  # k Λ1 = δ_f²/δ_Δ² exactly


def test_closed_loop_observer_error_stays_inside_the_accuracy_after_lemma_t_delta():
    """δ_f and ‖z(t0)‖ measured on a run; after its t_Δ, ‖[Δ̃; r̃]‖ ≤ δ_Δ (and the Lemma's
    bound holds at every step, with 20 % slack for the 100 Hz discretisation)."""
    result, _ = run(paper_scenario("f1_circular", duration=6.0), "alg1", 0)
    s, g = result.series, paper_scenario("f1_circular").gains
    z = np.sqrt(np.sum(s["delta_tilde"] ** 2, 1) + np.sum(s["r_tilde"] ** 2, 1))
    delta_f = np.max(np.linalg.norm(np.diff(s["f"], axis=0), axis=1)) / 0.01
    lam1 = min(g.k_delta, 2 * g.alpha2)
    for acc in (1.5, 3.0):
        acc *= delta_f / np.sqrt(g.k_delta * lam1)
        t_delta = settling_time(g.k_delta, g.alpha2, delta_f, acc, z[0])
        assert 0 < t_delta < 1.0 and np.max(z[s["t"] >= t_delta]) <= acc
    decay = np.exp(-lam1 * s["t"])
    bound = np.sqrt(z[0] ** 2 * decay + delta_f**2 / (g.k_delta * lam1) * (1 - decay))
    assert np.all(z <= 1.2 * bound)


def test_scenario_can_take_t_delta_from_the_lemma(tmp_path):
    def scenario(observer: str) -> Path:
        path = tmp_path / "lemma.toml"
        path.write_text(
            f'[plant]\nmodel = "{MODEL.as_posix()}"\n[stack]\nt_delta_from = "lemma"\n'
            f"[observer]\n{observer}\n"
        )
        return path

    sc = load_scenario(scenario("delta_f = 3.0\naccuracy = 0.2\nz0_norm = 40.0"))
    assert sc.stack.t_delta == settling_time(20.0, 50.0, 3.0, 0.2, 40.0)
    with pytest.raises(ScenarioError, match=r"observer.accuracy.*infeasible"):
        load_scenario(scenario("delta_f = 30.0\naccuracy = 0.2\nz0_norm = 40.0"))
    with pytest.raises(ScenarioError, match=r"observer.accuracy.*must be > 0"):
        load_scenario(scenario("delta_f = 3.0"))
