"""Check: the oracle's compiled solver against a library's, on every shipped scenario.

For each scenario and each region θ* is fitted on (Ω and the trajectory; the trajectory alone),
the sample and the starts of ``identify.oracle.oracle_for`` (the scenario's random starts and
the paper laws' θ̂(T) at its seed) are fitted by ``fit_oracle`` (the compiled trust region) and
by a library on the same residual with the analytic Jacobian: ``--against mujoco``
(default: ``mujoco.minimize.least_squares``, Levenberg–Marquardt, ≈ 10 min on 2 processes) or
``--against scipy`` (``scipy.optimize.least_squares(method="trf", x_scale="jac")``, the solver
before; ≈ 45 min). Prints the best cost of each, their relative difference (positive: the
compiled solver's is higher), the seconds of each, and a summary. The bar: every difference
≤ 0.1 % and the library no slower (docs/decisions.md, "The oracle's solver"). ``--scenarios``
to check a few. Not part of ``make bench``.
"""

from __future__ import annotations

import argparse
import json
import time
from multiprocessing import Pool
from pathlib import Path

import numpy as np
from scipy.optimize import least_squares
from threadpoolctl import threadpool_limits

from lbcl_mj.identify.oracle import REGIONS, draw_starts, fit_oracle, oracle_sample
from lbcl_mj.scenario import load_scenario
from lbcl_mj.sim import build
from lbcl_mj.studies.oracle import warm_starts

ROOT = Path(__file__).resolve().parents[1]


def scipy_fits(setup, warm: list, region: str) -> float:
    """The best cost 2·½‖R‖² of ``region``'s fit by scipy's trf (max_nfev 2000, as before),
    from oracle_for's sample and starts."""
    net, o, init = setup.net, setup.scenario.oracle, setup.scenario.initial
    X, F, rng = oracle_sample(setup, region)
    starts = draw_starts(
        net, rng, o.restarts, init.theta_low, init.theta_high, init.theta_init, warm
    )
    scale, root = 1.0 / np.sqrt(len(X)), np.sqrt(o.sigma)

    def fun(th):
        return np.concatenate([((F - net.forward(X, th)) * scale).ravel(), root * th])

    def jac(th):
        J = net.jacobian(X, th).reshape(-1, net.rho) * -scale
        return np.vstack([J, root * np.eye(net.rho)])

    fits = [
        least_squares(fun, s, jac=jac, method="trf", max_nfev=2000, x_scale="jac") for s in starts
    ]
    return min(2.0 * f.cost for f in fits)


def mujoco_fits(setup, warm: list, region: str) -> float:
    """The best cost 2·½‖R‖² of ``region``'s fit by ``mujoco.minimize.least_squares``
    (max_iter 2000, its default tolerances), from oracle_for's sample and starts."""
    from mujoco import minimize

    net, o, init = setup.net, setup.scenario.oracle, setup.scenario.initial
    X, F, rng = oracle_sample(setup, region)
    starts = draw_starts(
        net, rng, o.restarts, init.theta_low, init.theta_high, init.theta_init, warm
    )
    scale, root = 1.0 / np.sqrt(len(X)), np.sqrt(o.sigma)

    def fun(th):  # vectorised: (ρ, k) → (m, k)
        cols = [np.concatenate([((F - net.forward(X, t)) * scale).ravel(), root * t]) for t in th.T]
        return np.stack(cols, axis=1)

    def jac(th, _r):
        J = net.jacobian(X, th.ravel()).reshape(-1, net.rho) * -scale
        return np.vstack([J, root * np.eye(net.rho)])

    best = np.inf
    for s in starts:
        x, _ = minimize.least_squares(s, fun, jacobian=jac, max_iter=2000, verbose=0)
        r = fun(x.reshape(-1, 1))[:, 0]
        best = min(best, float(r @ r))
    return best


LIBRARIES = {"mujoco": mujoco_fits, "scipy": scipy_fits}
AGAINST = ["mujoco"]  # set by --against (the pool's workers are forked: they see it)


def ours(setup, warm: list, region: str) -> float:
    """The best cost of the same fit by ``fit_oracle``."""
    net, o, init = setup.net, setup.scenario.oracle, setup.scenario.initial
    X, F, rng = oracle_sample(setup, region)
    fit = fit_oracle(
        net, X, F, o.sigma, rng, o.restarts, init.theta_low, init.theta_high, warm,
        init=init.theta_init,
    )  # fmt: skip
    return min(fit.costs)


def one(path: str) -> tuple[str, dict]:
    sc = load_scenario(path)
    out = {}
    with threadpool_limits(limits=1, user_api="blas"):
        warm = warm_starts(sc)
        with build(sc, "alg1") as setup:
            for region in REGIONS:
                t0 = time.perf_counter()
                mine = ours(setup, warm, region)
                t1 = time.perf_counter()
                theirs = LIBRARIES[AGAINST[0]](setup, warm, region)
                t2 = time.perf_counter()
                out[region] = {"ours": mine, "lib": theirs, "s_ours": t1 - t0, "s_lib": t2 - t1}
    return str(Path(path).relative_to(ROOT)), out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scenarios", nargs="*", help="scenario files (default: every shipped one)")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--json", help="also write the numbers to this file")
    ap.add_argument("--against", choices=sorted(LIBRARIES), default="mujoco")
    args = ap.parse_args()
    AGAINST[0] = args.against
    paths = args.scenarios or sorted(str(p) for p in (ROOT / "scenarios").rglob("*.toml"))
    paths = [str(Path(p).resolve()) for p in paths]
    with Pool(args.workers) as pool:
        results = dict(pool.imap_unordered(one, paths))
    lib = args.against
    print(f"{'scenario':<44} {'region':<17} {'ours':>11} {lib:>11} {'rel':>10} {'s ours':>7} "
          f"{'s ' + lib:>9}")  # fmt: skip
    rels, ratios = [], []
    for name in sorted(results):
        for region, r in results[name].items():
            rel = (r["ours"] - r["lib"]) / r["lib"]
            rels.append(rel)
            ratios.append(r["s_lib"] / r["s_ours"])
            print(f"{name:<44} {region:<17} {r['ours']:>11.6g} {r['lib']:>11.6g} {rel:>+10.2e} "
                  f"{r['s_ours']:>7.2f} {r['s_lib']:>9.2f}")  # fmt: skip
    rels = np.array(rels)
    print(
        f"{len(rels)} fits: within 0.1 % {np.sum(abs(rels) <= 1e-3)}, ours lower "
        f"{np.sum(rels < -1e-3)} (by up to {-rels.min():.1%}), {lib}'s lower "
        f"{np.sum(rels > 1e-3)} (by up to {rels.max():.1%}); {lib}'s time / ours: median "
        f"{np.median(ratios):.2f}, {min(ratios):.2f}–{max(ratios):.2f}"
    )
    if args.json:
        Path(args.json).write_text(json.dumps(results, indent=1))


if __name__ == "__main__":
    main()
