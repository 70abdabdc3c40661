"""lbcl-mj: Lyapunov-based concurrent-learning DNN control, simulated in MuJoCo.

The package follows the paper's story: ``network`` (Φ, Φ′) → ``laws`` (update laws, LS gain,
projection, dither) → ``observer`` → ``controller`` → ``plant`` (MuJoCo plant and its truth)
→ ``sim`` (the control step, once, and the 100 Hz loop) → ``scoring`` (the truth after the
loop) → ``metrics`` → ``report`` → ``cli``.
"""

from lbcl_mj.errors import ConfigError, LbclError, ModelError, ScenarioError
from lbcl_mj.network import DNN

__all__ = ["DNN", "ConfigError", "LbclError", "ModelError", "ScenarioError"]
__version__ = "0.1.0"
