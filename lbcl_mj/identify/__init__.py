"""Identification diagnostics and comparators: the FE monitor, the oracle θ*, an RLS baseline."""

from lbcl_mj.identify.fe import fe_metrics, fe_monitor, numerical_rank

__all__ = ["fe_metrics", "fe_monitor", "numerical_rank"]
