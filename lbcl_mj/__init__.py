"""lbcl-mj: Lyapunov-based concurrent-learning DNN control, simulated in MuJoCo.

The package follows the paper's story: ``network`` (Φ, Φ′) → ``laws`` (the family of update
laws, LS gain, projection, dither) → ``observer`` → the history stack → ``controller`` →
``plant`` (plant kinds and their truth) → ``scenario`` → ``sim`` (the control step, once, and
the 100 Hz loop) → ``scoring`` (the truth after the loop) and ``metrics`` → ``identify`` →
``runs`` → ``studies`` → ``report`` → ``cli``. A module imports only from its own layer or
below (docs/contributing.md, checked by tests/test_structure.py).

The Python API (``lbcl_mj/api.py``, docs/api.md): :func:`load_scenario`, :func:`run` → a
:class:`Run`, :func:`compare` → a :class:`Comparison`, :func:`load` for any folder the CLI
wrote. They are imported on first use, so ``import lbcl_mj`` stays light.
"""

from lbcl_mj.errors import ConfigError, LbclError, ModelError, ScenarioError
from lbcl_mj.network import DNN
from lbcl_mj.version import __version__

API = ("load_scenario", "run", "compare", "load", "adapt", "Run", "Comparison", "Folder", "UNITS")
__all__ = ["DNN", "ConfigError", "LbclError", "ModelError", "ScenarioError", "__version__", *API]


def __getattr__(name: str):
    if name in API:
        from lbcl_mj import api

        return getattr(api, name)
    raise AttributeError(f"module 'lbcl_mj' has no attribute {name!r}")
