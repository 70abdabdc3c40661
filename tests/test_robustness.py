"""The robustness study: rows that differ from the nominal run by their perturbation alone,
the comparator beside the laws, recovery after a payload, and verdicts that follow the data."""

from __future__ import annotations

import json

import numpy as np
from conftest import REPO

from lbcl_mj.report.robustness import degradation, document, stops, write_robustness
from lbcl_mj.studies.robustness import (
    MAXMIN,
    PERTURBATIONS,
    VARIANTS,
    Perturbation,
    Robustness,
    robustness_study,
    row_name,
)


def short_scenario(tmp_path, duration: float = 3.0):
    text = (REPO / "scenarios" / "arm" / "circular.toml").read_text()
    text = text.replace("duration = 100.0", f"duration = {duration}")
    text = text.replace("../../models/", (REPO / "models").as_posix() + "/")
    path = tmp_path / "short.toml"
    path.write_text(text)
    return path


def test_a_small_study_runs_every_law_and_the_comparator_and_writes_its_files(tmp_path):
    rows = (
        PERTURBATIONS[0],
        Perturbation("position noise", "σ = 1e-3 rad", (("sensing.position_noise", 1e-3),)),
        Perturbation(
            "payload",
            "+2 kg at 1.5 s",
            (("events.payload_mass", 2.0), ("events.payload_time", 1.5)),
        ),
    )
    study = robustness_study([0], workers=1, scenario=short_scenario(tmp_path), rows=rows)
    assert set(study.rows) == {(row_name(p), v) for p in rows for v in VARIANTS}
    assert set(study.rls) == {row_name(p) for p in rows}
    nominal, noisy = (study.rows[row_name(p), "alg1"][0] for p in rows[:2])
    assert nominal["rms_f"] != noisy["rms_f"]  # the perturbation changed the run
    payload = study.rows[row_name(rows[2]), MAXMIN][0]
    assert payload["event_t"] == 1.5 and "event_recovery_s" in payload
    assert "event_t" not in nominal
    assert all(study.rls[row_name(p)][0]["rms_f"] > 0 for p in rows)
    text = write_robustness(study, tmp_path / "out")
    for title in ("RMS ‖f − f̂‖ on / off", "Diverged runs", "Recovered after the payload"):
        assert title in text
    assert text.count("- **") == len(VARIANTS) + 1  # a verdict per law and the comparator
    recovery = text.split("Recovered after the payload")[1].split("###")[0]
    assert "payload" in recovery and "nominal" not in recovery  # only the payload's rows
    data = json.loads((tmp_path / "out" / "robustness.json").read_text())
    assert len(data["runs"]) == len(rows) * len(VARIANTS)
    assert (tmp_path / "out" / "robustness.csv").read_text().count("\n") == 1 + 12


def fake(values: dict[tuple[str, str], list[float]], diverged=()) -> Robustness:
    rows = (PERTURBATIONS[0], PERTURBATIONS[5], PERTURBATIONS[6])
    table = {}
    for p in rows:
        for v in VARIANTS:
            errs = values.get((p.level, v), [1.0, 2.0, 4.0])
            table[row_name(p), v] = [
                {
                    "rms_f": e,
                    "rms_f_offtraj": e,
                    "f_band0": e,
                    "f_band_omega": e,
                    "rms_e": 1e-3,
                    "rel_f": 0.5,
                    "diverged": (p.level, v, i) in diverged,
                    "fe_time": None,
                }
                for i, e in enumerate(errs)
            ]
    one = {k: 1.0 for k in ("rms_f", "rms_f_offtraj", "rms_f_late", "rms_f_offtraj_late")}
    rls = {row_name(p): [one] * 3 for p in rows}
    return Robustness(seeds=[0, 1, 2], scenario=REPO, perturbations=rows, rows=table, rls=rls)


def test_degradation_is_paired_by_seed_and_the_verdicts_follow_it():
    noise = PERTURBATIONS[5].level  # σ = 1e-4 rad
    big = PERTURBATIONS[6].level  # σ = 1e-3 rad
    study = fake({(big, "alg2"): [3.0, 6.0, 12.0]}, diverged={(noise, "baseline", 1)})
    nominal = study.rows[row_name(PERTURBATIONS[0]), "alg2"]
    assert degradation(study.rows[row_name(PERTURBATIONS[6]), "alg2"], nominal, "rms_f") == 3.0
    assert stops(study, "alg2") == {"position noise": f"{big} (3.0× its nominal error)"}
    assert "worse than f̂ ≡ 0" not in str(stops(study, "alg2"))  # rel_f 0.5 in the fake data
    assert stops(study, "baseline") == {"position noise": f"{noise} (1/3 diverged)"}
    assert stops(study, "alg1") == {}
    text = document(study)
    assert f"hurt most by position noise: {big} (3.00×" in text
    assert "no perturbation raised" in text  # the laws the fake data leave unchanged
    assert np.isfinite(
        degradation(
            study.rls[row_name(PERTURBATIONS[5])], study.rls[row_name(PERTURBATIONS[0])], "rms_f"
        )
    )
