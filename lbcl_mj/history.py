"""History stack of the CL laws (Sec. IV.A, Sec. VI).

Samples (X_i, u_i, Δ̂_i) are recorded once per control step, and only from t_Δ on, into a
sliding window of the last ``window`` samples. The stack the laws use is a snapshot of that
window, refreshed every ``refresh`` new samples (paper: window 200 = 2 s, refresh 5 = 0.05 s).

Decision D5: by default the laws re-evaluate Φ(X_i, θ̂) and Φ′(X_i, θ̂) at the current θ̂
every control step ("dynamically reconstructing the history stack"); with
``reevaluate = false`` the values computed when each sample was recorded are kept instead.
"""

from __future__ import annotations

import numpy as np

from lbcl_mj.errors import ConfigError

Array = np.ndarray


class HistoryStack:
    """Sliding-window buffer plus the snapshot the update laws read."""

    def __init__(
        self, n_state: int, n_out: int, rho: int, window: int, refresh: int, t_delta: float
    ) -> None:
        if window < 1 or refresh < 1:
            raise ConfigError(
                f"history stack: window and refresh must be ≥ 1, got {window}, {refresh}"
            )
        if t_delta < 0:
            raise ConfigError(f"history stack: t_delta must be ≥ 0 s, got {t_delta}")
        self.window, self.refresh, self.t_delta = window, refresh, t_delta
        self._buf = {
            "X": np.zeros((window, n_state)),
            "u": np.zeros((window, n_out)),
            "delta": np.zeros((window, n_out)),
            "phi": np.zeros((window, n_out)),
            "jac": np.zeros((window, n_out, rho)),
        }
        self._count = 0  # samples in the window
        self._next = 0  # ring-buffer write index
        self._since_refresh = 0
        self.total_recorded = 0
        self._keep: tuple[str, ...] = ("X", "u", "delta", "phi")  # + "jac" once one is recorded
        self.snapshot: dict[str, Array] = {k: v[:0].copy() for k, v in self._buf.items()}

    def __len__(self) -> int:
        """Number of samples the laws currently see (N)."""
        return len(self.snapshot["X"])

    def accepts(self, t: float) -> bool:
        """True once the observer has settled (t ≥ t_Δ)."""
        return t >= self.t_delta - 1e-9

    def record(self, X: Array, u: Array, delta: Array, phi: Array, jac: Array | None) -> bool:
        """Add one sample; return True when the snapshot was refreshed."""
        i = self._next
        for key, value in (("X", X), ("u", u), ("delta", delta), ("phi", phi)):
            self._buf[key][i] = value
        if jac is not None:
            self._buf["jac"][i] = jac
            self._keep = (*self._keep[:4], "jac")
        self._next = (i + 1) % self.window
        self._count = min(self._count + 1, self.window)
        self.total_recorded += 1
        self._since_refresh += 1
        if self._since_refresh < self.refresh:
            return False
        self._since_refresh = 0
        order = (self._next - self._count + np.arange(self._count)) % self.window  # oldest first
        snap = {k: v[order] for k, v in self._buf.items() if k in self._keep}
        snap.setdefault("jac", self._buf["jac"][:0])  # frozen Φ′ only when D5 is off
        self.snapshot = snap
        return True
