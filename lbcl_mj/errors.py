"""The project's exception types.

Every error a user can cause (a bad scenario, a wrong file, a bad argument) is raised as a
subclass of :class:`LbclError`, so the CLI can print one clear line and exit non-zero instead
of a traceback.
"""

from __future__ import annotations


class LbclError(Exception):
    """Base class of every error lbcl-mj raises on purpose."""


class ConfigError(LbclError, ValueError):
    """A constructor argument or scenario value is invalid."""


class ScenarioError(ConfigError):
    """A scenario file is missing, unreadable, or has a bad key or value.

    The message always names the file and the dotted key.
    """

    def __init__(self, path: str, key: str | None, message: str) -> None:
        self.path = path
        self.key = key
        where = f"{path}: key '{key}'" if key else str(path)
        super().__init__(f"{where}: {message}")


class OutputError(LbclError):
    """An output cannot be written (a full disk, no permission, a folder where a file goes):
    the message names the path and the cause; nothing partial is left, an earlier file stays."""


class ModelError(LbclError):
    """An MJCF model lacks something lbcl-mj needs (joints, actuators, parameters)."""


class NativeCallbackError(LbclError):
    """MuJoCo's passive-force callback is taken by someone else, or fails its self-check."""


def one_line(message: object) -> str:
    """A library's message (MuJoCo's, Pinocchio's, TOML's) folded onto one line."""
    return "; ".join(part.strip() for part in str(message).splitlines() if part.strip())
