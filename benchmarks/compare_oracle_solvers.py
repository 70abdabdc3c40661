"""Check: the oracle's compiled solver against scipy's, on every shipped scenario (issue 24).

For each scenario and each region θ* is fitted on (Ω and the trajectory; the trajectory alone),
the sample and the starts of ``identify.oracle.oracle_for`` (the scenario's random starts and
the paper laws' θ̂(T) at its seed) are fitted twice: by ``fit_oracle`` (the compiled trust
region) and by ``scipy.optimize.least_squares(method="trf", x_scale="jac")`` on the same
residual with the analytic Jacobian (the solver before). Prints the best cost of each, their
relative difference (positive: the compiled solver's is higher) and the seconds of each, and
the worst difference over all. The bar: every difference ≤ 0.1 %. Takes ≈ 45 min on 2
processes (scipy's fits dominate); ``--scenarios`` to check a few. Not part of ``make bench``.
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

from lbcl_mj.identify.oracle import REGIONS, fit_oracle, training_set
from lbcl_mj.network.init import draw_theta
from lbcl_mj.scenario import load_scenario
from lbcl_mj.sim import build
from lbcl_mj.studies.oracle import warm_starts

ROOT = Path(__file__).resolve().parents[1]


def scipy_best(net, X, F, sigma: float, starts: list) -> float:
    """The best cost 2·½‖R‖² over ``starts`` by scipy's trf (max_nfev 2000, as before)."""
    scale, root = 1.0 / np.sqrt(len(X)), np.sqrt(sigma)

    def fun(th):
        return np.concatenate([((F - net.forward(X, th)) * scale).ravel(), root * th])

    def jac(th):
        J = net.jacobian(X, th).reshape(-1, net.rho) * -scale
        return np.vstack([J, root * np.eye(net.rho)])

    fits = [
        least_squares(fun, s, jac=jac, method="trf", max_nfev=2000, x_scale="jac") for s in starts
    ]
    return min(2.0 * f.cost for f in fits)


def one(path: str) -> tuple[str, dict]:
    sc = load_scenario(path)
    out = {}
    with threadpool_limits(limits=1, user_api="blas"):
        warm = warm_starts(sc)
        with build(sc, "alg1") as setup:
            o, init, net = sc.oracle, sc.initial, setup.net
            for region in REGIONS:
                rng = np.random.default_rng(o.seed)
                n_omega = o.omega_points if region == REGIONS[0] else 0
                X, F = training_set(setup, n_omega, max(o.trajectory_points, 1), rng)
                state = rng.bit_generator.state
                t0 = time.perf_counter()
                ours = fit_oracle(
                    net, X, F, o.sigma, rng, o.restarts, init.theta_low, init.theta_high,
                    warm, init=init.theta_init,
                )  # fmt: skip
                t_ours = time.perf_counter() - t0
                rng.bit_generator.state = state  # the same random starts again
                starts = [
                    draw_theta(net, rng, init.theta_init, init.theta_low, init.theta_high)
                    for _ in range(o.restarts)
                ] + list(warm)
                t0 = time.perf_counter()
                theirs = scipy_best(net, X, F, o.sigma, starts)
                t_scipy = time.perf_counter() - t0
                out[region] = {
                    "ours": min(ours.costs), "scipy": theirs, "s_ours": t_ours, "s_scipy": t_scipy
                }  # fmt: skip
    return str(Path(path).relative_to(ROOT)), out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scenarios", nargs="*", help="scenario files (default: every shipped one)")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--json", help="also write the numbers to this file")
    args = ap.parse_args()
    paths = args.scenarios or sorted(str(p) for p in (ROOT / "scenarios").rglob("*.toml"))
    paths = [str(Path(p).resolve()) for p in paths]
    with Pool(args.workers) as pool:
        results = dict(pool.imap_unordered(one, paths))
    worst = -np.inf
    print(f"{'scenario':<42} {'region':<17} {'ours':>11} {'scipy':>11} {'rel':>10} {'s ours':>7} "
          f"{'s scipy':>8}")  # fmt: skip
    for name in sorted(results):
        for region, r in results[name].items():
            rel = (r["ours"] - r["scipy"]) / r["scipy"]
            worst = max(worst, rel)
            print(f"{name:<42} {region:<17} {r['ours']:>11.6g} {r['scipy']:>11.6g} {rel:>+10.2e} "
                  f"{r['s_ours']:>7.2f} {r['s_scipy']:>8.2f}")  # fmt: skip
    print(f"worst relative difference: {worst:+.2e} (bar: ≤ +1e-3)")
    if args.json:
        Path(args.json).write_text(json.dumps(results, indent=1))


if __name__ == "__main__":
    main()
