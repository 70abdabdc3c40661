"""The regression study (``lbcl-mj regress``): the regression setting of Sec. II
(``lbcl_mj/identify/regression.py``) over seeds.

For each seed, θ̂(0) is drawn as ``initial.theta_init`` says and shared by the three laws; θ* is
the oracle fit of the same network (identify/oracle.py). ``report/regression.py`` writes it.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from lbcl_mj.identify.oracle import oracle_for
from lbcl_mj.identify.regression import LAWS, regress, summary
from lbcl_mj.scenario import Scenario, load_scenario
from lbcl_mj.sim import build, initial_theta

Array = np.ndarray


@dataclass(frozen=True, kw_only=True)
class Regression:
    scenario: Scenario
    seeds: list[int]
    runs: dict[str, list[dict[str, Any]]]  # law → summary per seed
    series: dict[str, dict[str, Array]]  # law → the first seed's series
    theta_star: Array
    rms_train: float  # the oracle's training RMS
    offtraj_floor: float  # the oracle's mean ‖f − Φ(·, θ*)‖ over X_OT [rad/s²]


def regression_study(
    scenario: str | Path, seeds: list[int], changes: dict | None = None, progress=None
) -> Regression:
    """Every regression law × seed on one scenario (``changes`` as ``--set``); ``progress(i,
    n, what)`` after each run."""
    sc = load_scenario(scenario, changes)
    with build(sc) as setup:
        if progress is not None:
            progress(0, len(seeds) * len(LAWS), "fitting θ* (the oracle) first")
        fit = oracle_for(setup)
        runs: dict[str, list[dict]] = {law: [] for law in LAWS}
        first: dict[str, dict] = {}
        for seed in seeds:
            theta0 = initial_theta(sc, setup.net, seed)
            for law in LAWS:
                series = regress(setup, law, theta0, fit.theta)
                runs[law].append(summary(series))
                if progress is not None:
                    done = sum(len(v) for v in runs.values())
                    progress(done, len(seeds) * len(LAWS), f"{law} seed {seed}")
                first.setdefault(law, series)
        off = setup.final_f_ot - setup.net.forward(setup.X_ot, fit.theta)
    return Regression(
        scenario=sc,
        seeds=seeds,
        runs=runs,
        series=first,
        theta_star=fit.theta,
        rms_train=fit.rms_train,
        offtraj_floor=float(np.mean(np.linalg.norm(off, axis=1))),
    )
