"""Runs that exercise every branch of the control step, for the compiled-vs-interpreted test.

Imported by ``tests/test_step.py`` (compiled, in-process) and run by it in a subprocess under
``LBCL_MJ_NO_JIT=1`` (every function interpreted: the network kernel, the step, the laws, and
the plant's forces written from Python instead of the native callback).
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np
from conftest import REPO, arm_scenario, paper_scenario

from lbcl_mj.scoring.metrics import deterministic

NAMES = (
    "paper_alg1_tanh",
    "paper_alg2_sigmoid",
    "paper_baseline_swish",
    "paper_frozen_stack_options",
    "paper_gain_at_bound",
    "paper_diverging",
    "paper_diverging_to_a_mujoco_warning",
    "arm_alg1",
    "arm_saturating",
    "arm_maxmin_group_dither_xavier",
    "paper_stack_at_current_state",
)
STACK = {"t_delta": 0.5}  # the stack fills from 0.5 s on: the CL terms act in a short run


def unlimited_paper_plant(folder: Path) -> str:
    """The paper plant without motor limits (nothing saturates to hide an instability)."""
    xml = (REPO / "models" / "paper_plant.xml").read_text()
    path = Path(folder) / "paper_plant_unlimited.xml"
    path.write_text(xml.replace('ctrlrange="-1000 1000"', 'ctrllimited="false"'))
    return str(path)


def cases(folder: Path):
    """name → (scenario, law, seed); ``folder`` takes the edited model."""
    free = {"model": unlimited_paper_plant(folder)}  # k1·dt = 3 > 2: the discrete loop is unstable
    return {
        "paper_alg1_tanh": (paper_scenario("f1_circular", 2.0, stack=STACK), "alg1", 3),
        "paper_alg2_sigmoid": (
            paper_scenario("f2_sinusoid", 2.0, stack=STACK, network={"activation": "sigmoid"}),
            "alg2",
            1,
        ),
        "paper_baseline_swish": (
            paper_scenario("f1_sinusoid", 2.0, network={"activation": "swish"}),
            "baseline",
            2,
        ),
        "paper_frozen_stack_options": (
            paper_scenario(
                "f1_circular",
                2.0,
                stack={**STACK, "reevaluate": False},
                dither={"placement": "gamma"},
                observer={"input_sign": "printed", "r_hat0": "zero"},
            ),
            "alg1",
            4,
        ),
        "paper_gain_at_bound": (
            paper_scenario("f1_circular", 2.0, stack=STACK, gains={"Gamma_lambda_min": 0.05}),
            "alg1",
            0,
        ),
        "paper_diverging": (
            paper_scenario("f1_circular", 2.0, gains={"k1": 300.0}, plant=free),
            "alg1",
            0,
        ),
        "paper_diverging_to_a_mujoco_warning": (
            paper_scenario(
                "f1_circular", 2.0, gains={"k1": 300.0}, plant=free, sim={"max_state": 1e300}
            ),
            "baseline",
            0,
        ),
        "arm_alg1": (arm_scenario("circular", 2.0, stack=STACK), "alg1", 0),
        "arm_saturating": (
            arm_scenario("vertical_circular", 2.0, stack=STACK, initial={"q": [2.2, -1.6]}),
            "alg2",
            5,
        ),
        "arm_maxmin_group_dither_xavier": (  # a small stack, full after 0.2 s: swaps happen
            arm_scenario(
                "circular",
                3.0,
                stack={**STACK, "policy": "maxmin", "window": 20},
                dither={"shape": "group", "placement": "gamma"},
                initial={"theta_init": "xavier"},
                gains={"gamma3": 0.02},
            ),
            "alg1",
            0,
        ),
        "paper_stack_at_current_state": (
            paper_scenario("f2_circular", 2.0, stack={**STACK, "evaluate_at": "current_state"}),
            "alg2",
            6,
        ),
    }


def run_all(folder: Path) -> dict:
    from lbcl_mj.runs import run

    out, todo = {}, cases(folder)
    assert tuple(todo) == NAMES
    for name, (sc, law, seed) in todo.items():
        result, _ = run(sc, law, seed)
        out[name] = result
    return out


def main(path: str) -> None:
    """Write every case's series (npz) and metrics (json) under ``path``."""
    results = run_all(Path(path).parent)
    arrays = {f"{n}/{k}": v for n, r in results.items() for k, v in r.series.items()}
    arrays.update({f"{n}/theta_final": r.theta_final for n, r in results.items()})
    np.savez(path + ".npz", **arrays)
    metrics = {n: deterministic(r.metrics) for n, r in results.items()}
    with open(path + ".json", "w") as fh:
        json.dump(metrics, fh)


if __name__ == "__main__":
    main(sys.argv[1])
