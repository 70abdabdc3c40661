"""Reports: the paper's tables and figures."""
