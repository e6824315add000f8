"""Atomic file writes: a file is either its old self or completely new, never half-written."""

from __future__ import annotations

import json
import os
import tempfile
from collections.abc import Callable
from pathlib import Path
from typing import IO, Any

import numpy as np

__all__ = ["json_default", "write_atomic", "write_json_atomic"]


def write_atomic(
    path: str | os.PathLike,
    write: Callable[[IO[bytes]], object],
    *,
    mode: int | None = None,
    make_dirs: bool = True,
) -> Path:
    """Write a file by ``write(fileobj)`` into a temporary file beside ``path``, then rename it
    over ``path``: an interrupted write never leaves a half-written file.

    The temporary file is flushed and fsynced before ``os.replace``; on any error (including
    ``KeyboardInterrupt``) it is removed and ``path`` keeps its previous content.

    Parameters
    ----------
    path : path-like
        The file to write.
    write : callable
        ``write(f)`` writes the content to the binary file object ``f``.
    mode : int, optional
        Permission bits of the written file; by default ``0o666`` less the umask, as for a file
        that ``open`` creates (``mkstemp``'s own ``0o600`` would hide it from other users).
    make_dirs : bool
        Create missing parent directories; if False, a missing directory is a
        ``FileNotFoundError``.

    Returns
    -------
    Path
        ``path``.
    """
    path = Path(path)
    if make_dirs:
        path.parent.mkdir(parents=True, exist_ok=True)
    elif not path.parent.is_dir():
        raise FileNotFoundError(f"directory does not exist: {str(path.parent)!r}")
    if mode is None:
        umask = os.umask(0)
        os.umask(umask)
        mode = 0o666 & ~umask
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    try:
        with os.fdopen(fd, "wb") as f:
            os.chmod(tmp, mode)
            write(f)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise
    return path


def json_default(x: Any) -> Any:
    """``json.dumps(..., default=json_default)``: numpy scalars and arrays as Python values."""
    if isinstance(x, np.generic):
        return x.item()
    if isinstance(x, np.ndarray):
        return x.tolist()
    raise TypeError(f"not JSON serializable: {type(x).__name__}")


def write_json_atomic(path: str | os.PathLike, data: Any) -> Path:
    """Write ``data`` as indented JSON (numpy values converted) atomically to ``path``."""
    text = json.dumps(data, indent=2, sort_keys=False, default=json_default) + "\n"
    return write_atomic(path, lambda f: f.write(text.encode()))
