"""lbcl-mj: Lyapunov-based concurrent-learning DNN control, simulated in MuJoCo.

The package follows the paper's story: ``network`` (Φ, Φ′) → ``laws`` (the family of update
laws, LS gain, projection, dither) → ``observer`` → the history stack → ``controller`` →
``plant`` (plant kinds and their truth) → ``scenario`` → ``sim`` (the control step, once, and
the 100 Hz loop) → ``scoring`` (the truth after the loop) and ``metrics`` → ``identify`` →
``runs`` → ``studies`` → ``report`` → ``cli``. A module imports only from its own layer or
below (docs/contributing.md, checked by tests/test_structure.py).
"""

from lbcl_mj.errors import ConfigError, LbclError, ModelError, ScenarioError
from lbcl_mj.network import DNN
from lbcl_mj.version import __version__

__all__ = ["DNN", "ConfigError", "LbclError", "ModelError", "ScenarioError", "__version__"]
