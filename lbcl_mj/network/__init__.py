"""The network Φ(X, θ) (Sec. I.A)."""

from lbcl_mj.network.activations import ACTIVATIONS, Activation, get_activation
from lbcl_mj.network.dnn import DNN

__all__ = ["ACTIVATIONS", "DNN", "Activation", "get_activation"]
