"""Identification diagnostics and comparators: the FE monitor, the oracle θ*, an RLS baseline."""

from lbcl_mj.identify.fe import fe_metrics, fe_monitor, numerical_rank
from lbcl_mj.identify.oracle import OracleFit, fit_oracle, oracle_for
from lbcl_mj.identify.rls import predict_f, regressor, rls_comparator, rls_init, rls_update

__all__ = [
    "OracleFit",
    "fe_metrics",
    "fe_monitor",
    "fit_oracle",
    "numerical_rank",
    "oracle_for",
    "predict_f",
    "regressor",
    "rls_comparator",
    "rls_init",
    "rls_update",
]
