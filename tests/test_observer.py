"""State-derivative observer: Δ̂ → ẍ with the corrected sign (E1), not with the printed one."""

from __future__ import annotations

import math

import numpy as np
import pytest
from conftest import paper_scenario

from lbcl_mj.observer import ObserverGains, observer_advance, observer_init, observer_output
from lbcl_mj.runs import run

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
    g = ObserverGains(ALPHA1, ALPHA2, K_DELTA, sign)
    st, ts, zs = None, [], []
    for k in range(round(T / dt)):
        t = k * dt
        x, xd, xdd, u = known_signal(t)
        r = xd + ALPHA1 * x
        if st is None:
            st = observer_init(r, r, u, np.zeros(1))
        r_tilde, delta_hat = observer_output(st, r, u, g)
        ts.append(t)
        zs.append(math.hypot(r_tilde[0], xdd[0] - delta_hat[0]))
        st = observer_advance(st, r_tilde, delta_hat, np.zeros(1), xd, g, dt)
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
