"""Output files and folders.

Atomic writes: a temporary file in the same folder, then a rename — a crash or Ctrl-C
mid-write leaves the previous file intact, never a truncated one. Output locations are checked
before a command computes anything (:func:`check_output_dir`, :func:`check_output_file`: of the
right kind, and writable, without writing) and created once every input has passed
(:func:`make_output_dir`), so a bad ``--out`` never costs a finished simulation.
"""

from __future__ import annotations

import contextlib
import json
import os
import tempfile
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import IO, Any

import numpy as np

from lbcl_mj.errors import ConfigError, OutputError

_UMASK = os.umask(0)  # read the process umask (there is no getter) …
os.umask(_UMASK)  # … and put it back


def _ancestor(path: Path) -> Path:
    """The nearest existing folder (or file) at or above ``path``."""
    path = path.absolute()
    while not path.exists() and path != path.parent:
        path = path.parent
    return path


def check_output_dir(path: str | Path, arg: str, files: tuple[str, ...] = ()) -> Path:
    """``path`` can be (or become) a folder we write into, and none of the ``files`` the
    command will write in it is taken by a folder — checked before any work; one-line error
    naming ``arg``."""
    path = Path(path)
    if path.exists() and not path.is_dir():
        raise ConfigError(f"{arg} {path}: exists and is not a folder")
    for name in files:
        if (path / name).is_dir():
            raise ConfigError(f"{arg} {path}: {name} there is a folder; the run writes a file")
    base = _ancestor(path)
    if not base.is_dir():
        raise ConfigError(f"{arg} {path}: {base} is a file, so no folder can be made there")
    if not os.access(base, os.W_OK | os.X_OK):
        raise ConfigError(f"{arg} {path}: {base} is not writable")
    return path


def check_output_file(path: str | Path, arg: str) -> Path:
    """``path`` can be (over)written as a file; one-line error naming ``arg``."""
    path = Path(path)
    if path.is_dir():
        raise ConfigError(f"{arg} {path}: is a folder; expected a file name")
    check_output_dir(path.parent, arg)
    return path


def make_output_dir(path: str | Path, arg: str) -> Path:
    """Create the output folder (after every input was checked); a clear error if we cannot."""
    path = check_output_dir(path, arg)
    try:
        path.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise ConfigError(f"{arg} {path}: cannot create this folder ({exc.strerror})") from None
    return path


@contextlib.contextmanager
def atomic_path(path: str | Path, suffix: str = "") -> Iterator[Path]:
    """Yield a temporary path next to ``path``; rename it onto ``path`` on success."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    try:
        fd, tmp = tempfile.mkstemp(
            prefix=f".{path.name}.", suffix=suffix or path.suffix, dir=path.parent
        )
    except OSError as exc:
        raise OutputError(f"{path}: not written ({exc.strerror or exc})") from None
    os.close(fd)
    os.chmod(tmp, 0o666 & ~_UMASK)  # mkstemp makes 0600; give the file the usual mode
    try:
        yield Path(tmp)
        os.replace(tmp, path)
    except OSError as exc:  # a full disk, no permission, a folder in the way: one line
        raise OutputError(f"{path}: not written ({exc.strerror or exc})") from None
    finally:
        if os.path.exists(tmp):
            os.unlink(tmp)


def _write(path: str | Path, fill: Callable[[IO[str]], Any]) -> None:
    with atomic_path(path) as tmp, open(tmp, "w", encoding="utf-8", newline="") as fh:
        fill(fh)


def write_text(path: str | Path, text: str) -> None:
    _write(path, lambda fh: fh.write(text))


def _jsonable(obj: Any) -> Any:
    if isinstance(obj, np.ndarray):
        return obj.tolist()
    if isinstance(obj, np.generic):
        return obj.item()
    raise TypeError(f"not JSON serialisable: {type(obj).__name__}")


def write_json(path: str | Path, data: Any) -> None:
    """JSON with NaN written as null (strict JSON)."""
    text = json.dumps(_nan_to_none(data), indent=2, default=_jsonable, allow_nan=False)
    write_text(path, text + "\n")


def _nan_to_none(obj: Any) -> Any:
    if isinstance(obj, float) and not np.isfinite(obj):
        return None
    if isinstance(obj, dict):
        return {k: _nan_to_none(v) for k, v in obj.items()}
    if isinstance(obj, list | tuple):
        return [_nan_to_none(v) for v in obj]
    return obj


def write_npz(path: str | Path, arrays: dict[str, np.ndarray]) -> None:
    with atomic_path(path) as tmp:
        np.savez_compressed(tmp, **arrays)


def write_npy(path: str | Path, array: np.ndarray) -> None:
    with atomic_path(path) as tmp:
        np.save(tmp, array)


def save_figure(fig: Any, path: str | Path, dpi: int = 120) -> None:
    with atomic_path(path) as tmp:
        fig.savefig(tmp, dpi=dpi, format=Path(path).suffix.lstrip(".") or "png")
