"""Identification diagnostics and comparators: the FE metrics, the oracle θ*, an RLS baseline."""

from lbcl_mj.identify.fe import fe_metrics
from lbcl_mj.identify.oracle import OracleFit, fit_oracle, oracle_for
from lbcl_mj.identify.rls import predict_f, regressor, rls_comparator, rls_init, rls_update

__all__ = [
    "OracleFit",
    "fe_metrics",
    "fit_oracle",
    "oracle_for",
    "predict_f",
    "regressor",
    "rls_comparator",
    "rls_init",
    "rls_update",
]
