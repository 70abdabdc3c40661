"""The feedback-margin map (studies/margin.py): the loop's margins against their definitions
and an independent simulation of the discrete loop, and the study's outcome on a short arm run
— two steps of sensing delay break the paper's k1 = 40 loop, and k1 = 30 takes them."""

from __future__ import annotations

import math

import numpy as np
import pytest
from conftest import ARM, REPO

from lbcl_mj.report.margin import document, outcomes
from lbcl_mj.studies import margin as mg


def test_the_pd_gains_and_the_phase_margin_of_the_papers_loop():
    kp, kd = mg.pd_gains(40.0, 15.0)
    assert (kp, kd) == (601.0, 55.0)
    w = mg.crossover(kp, kd)
    assert abs(complex(kp, kd * w)) == pytest.approx(w * w, rel=1e-12)  # |L(jω_c)| = 1
    assert mg.phase_margin(kp, kd, 0.0) == pytest.approx(
        math.degrees(math.atan2(kd * w, kp)), rel=1e-12
    )
    pm = [mg.phase_margin(kp, kd, (d + 0.5) * 0.01) for d in range(3)]
    assert pm[0] == pytest.approx(62.9, abs=0.1) and pm[1] == pytest.approx(30.8, abs=0.1)
    assert pm[2] < 0  # two steps: no margin left


def discrete_growth(kp, kd, dt, delay, steps=6000):
    """The error loop stepped directly (the double integrator, ZOH, delayed PD command),
    renormalised every step: the mean per-step growth over the last half — an independent
    estimate of ρ (power iteration on the recursion itself, no matrix)."""
    e, ed, queue = 1e-3, 0.3, [0.01 * (i + 1) for i in range(delay)]
    logs = []
    for _ in range(steps):
        queue.append(-kp * e - kd * ed)
        u = queue.pop(0)
        e, ed = e + dt * ed + 0.5 * dt * dt * u, ed + dt * u
        norm = math.sqrt(e * e + ed * ed + sum(q * q for q in queue))
        e, ed, queue = e / norm, ed / norm, [q / norm for q in queue]
        logs.append(math.log(norm))
    return math.exp(float(np.mean(logs[steps // 2 :])))


@pytest.mark.parametrize("delay", [0, 1, 2, 3])
def test_the_spectral_radius_is_the_growth_of_the_loop_stepped_by_hand(delay):
    kp, kd = mg.pd_gains(40.0, 15.0)
    radius, _ = mg.spectral_radius(kp, kd, 0.01, delay)
    assert discrete_growth(kp, kd, 0.01, delay) == pytest.approx(radius, rel=2e-3)
    expected = {0: 0.865, 1: 0.872, 2: 1.007, 3: 1.086}[delay]
    assert radius == pytest.approx(expected, abs=1e-3)


def test_two_steps_of_delay_break_the_papers_loop_and_not_a_softer_one(tmp_path):
    text = (ARM / "circular.toml").read_text().replace("duration = 100.0", "duration = 12.0")
    path = tmp_path / "arm_short.toml"
    path.write_text(text.replace("../../models/", (REPO / "models").as_posix() + "/"))
    study = mg.margin_study(
        [0], workers=1, scenario=str(path), k1s=(30.0, 40.0), delays=(0, 2), laws=("alg1",)
    )
    res = outcomes(study)
    broke = res[40.0, 2, "alg1"]
    assert broke["limit_cycles"] + broke["diverged"] == 1 and broke["error_ratio"] > 5
    fine = res[30.0, 2, "alg1"]
    assert fine["limit_cycles"] == fine["diverged"] == 0 and fine["error_ratio"] < 2
    assert (
        study.analytic[40.0, 2]["spectral_radius"] > 1 > study.analytic[30.0, 2]["spectral_radius"]
    )
    md = document(study)
    assert "limit cycle 1/1" in md or "diverged 1/1" in md
    assert np.isfinite(res[40.0, 0, "alg1"]["error_ratio"])


def test_a_noise_floor_is_no_limit_cycle():
    """1e-3 rad of position noise lifts the arm's second-half error from 3e-4 to 2e-3 rad
    (> 5× nominal, the robustness study's seeds): no oscillation of the loop; two steps of
    delay lift it to 0.1 rad: a limit cycle. The reference's RMS size is 0.7 rad."""
    from lbcl_mj.studies.margin import limit_cycle

    def run(late: float, diverged: bool = False) -> dict:
        return {"rms_e_late": late, "rms_e": 0.7 * 0.008, "tracking_ratio": 0.008,
                "diverged": diverged}  # fmt: skip

    nominal = run(3e-4)
    assert not limit_cycle(run(2e-3), nominal)
    assert limit_cycle(run(0.1), nominal)
    assert not limit_cycle(run(0.1, diverged=True), nominal)  # diverged is its own outcome
    assert not limit_cycle(run(1e-3), run(0.0))  # no nominal to compare with
