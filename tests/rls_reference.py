"""The RLS comparator as first written: Pinocchio per point, every step — the slow reference
the batched comparator (lbcl_mj/identify/rls.py) is tested against."""

from __future__ import annotations

import numpy as np

from lbcl_mj.identify.rls import predict_f, regressor, rls_init, rls_update


def rls_comparator_pointwise(
    truth, series, t_delta, X_ot, f_ot, forget=1.0, off_every=10, exact=False
) -> dict:
    q, v, tau, t = (series[k] for k in ("q", "qd", "tau", "t"))
    acc = series["f"] + series["u"] if exact else series["delta_hat"]
    st, n = rls_init(regressor(truth, q[0], v[0], acc[0]).shape[1]), q.shape[1]
    on, off = np.empty(len(t)), np.empty(len(t))
    for k in range(len(t)):
        on[k] = np.linalg.norm(series["f"][k] - predict_f(truth, st.p, q[k], v[k]))
        if k % off_every == 0:
            pred = np.array([predict_f(truth, st.p, x[:n], x[n:]) for x in X_ot])
            off[k] = np.mean(np.linalg.norm(f_ot - pred, axis=1))
        else:
            off[k] = off[k - 1]
        if t[k] >= t_delta - 1e-9:
            st = rls_update(st, regressor(truth, q[k], v[k], acc[k]), tau[k], forget)
    late = t >= 0.5 * t[-1]
    rms = lambda a: float(np.sqrt(np.mean(a**2)))  # noqa: E731
    return {
        "rms_f": rms(on),
        "rms_f_offtraj": rms(off),
        "rms_f_late": rms(on[late]),
        "rms_f_offtraj_late": rms(off[late]),
        "params": st.p,
    }
