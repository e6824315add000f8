"""Atomic file writes: a file is either its old self or completely new, never half-written;
directories of files staged beside their place and moved in whole; a lock file that gives one
process a directory."""

from __future__ import annotations

import json
import os
import secrets
import shutil
import tempfile
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import IO, Any

import numpy as np

__all__ = [
    "DirectoryLock",
    "DirectoryLockedError",
    "json_default",
    "output_directory_problem",
    "replace_directory",
    "staged_directory",
    "write_atomic",
    "write_json_atomic",
]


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


def output_directory_problem(path: str | os.PathLike) -> str | None:
    """Why a directory of files cannot be written at ``path`` by :func:`staged_directory`, or
    None when it can; nothing is created (a probe directory is made and removed at once).

    ``path`` must be a writable directory or not exist, its nearest existing ancestor must be a
    directory in which this process can create directories (the run is staged beside it), and
    it must be neither a file-system root nor the current directory or one containing it.
    """
    target = Path(os.path.abspath(path))
    if target.is_symlink() and target.exists():
        target = target.resolve()
    if target.exists() or target.is_symlink():
        if not target.is_dir():
            return "it exists and is not a directory"
        if not os.access(target, os.W_OK | os.X_OK):
            return "the directory is not writable"
        if target.parent == target:
            return "it is a file-system root"
        if Path.cwd().resolve().is_relative_to(target.resolve()):
            return "it is the current directory or contains it"
    ancestor = target.parent
    while not (ancestor.exists() or ancestor.is_symlink()) and ancestor.parent != ancestor:
        ancestor = ancestor.parent
    if not ancestor.is_dir():
        return f"{str(ancestor)!r} is not a directory"
    try:
        os.rmdir(tempfile.mkdtemp(prefix=f".{target.name}.", suffix=".probe", dir=ancestor))
    except OSError as exc:
        return f"cannot create a directory in {str(ancestor)!r}: {exc.strerror or exc}"
    return None


def _fsync_directory(path: Path) -> None:
    """Flush a directory's entries (renames) to disk where the platform allows it."""
    try:
        fd = os.open(path, os.O_RDONLY)
    except OSError:
        return
    try:
        os.fsync(fd)
    except OSError:
        pass
    finally:
        os.close(fd)


def replace_directory(new: str | os.PathLike, target: str | os.PathLike) -> Path:
    """Move the directory ``new`` to ``target``, replacing a directory there: the old one is
    renamed aside, ``new`` renamed in, then the old one removed, so ``target`` always holds
    either all of its old files or all of the new ones. ``new`` and ``target`` must be on one
    file system (siblings). If ``new`` cannot be renamed in, the old directory is put back.

    Raises ``NotADirectoryError`` when ``target`` exists and is not a directory.
    """
    new, target = Path(new), Path(target)
    if not (target.exists() or target.is_symlink()):
        os.rename(new, target)
        _fsync_directory(target.parent)
        return target
    if not target.is_dir() or target.is_symlink():
        raise NotADirectoryError(f"not a directory: {str(target)!r}")
    old = target.with_name(f".{target.name}.{os.getpid()}.{secrets.token_hex(4)}.old")
    os.rename(target, old)
    try:
        os.rename(new, target)
    except BaseException:
        os.rename(old, target)
        raise
    _fsync_directory(target.parent)
    shutil.rmtree(old, ignore_errors=True)
    return target


@contextmanager
def staged_directory(path: str | os.PathLike) -> Iterator[Path]:
    """``with staged_directory(path) as work:`` write files into ``work``, a new temporary
    directory beside ``path``; when the block ends normally ``work`` replaces ``path`` (see
    :func:`replace_directory`), so ``path`` holds the files of this block and no others. When
    the block raises (also ``KeyboardInterrupt``) ``work`` is removed and ``path`` keeps its
    previous content. Missing parent directories are created; a symbolic link at ``path`` is
    followed. ``work`` has the permissions of a directory that ``mkdir`` creates.
    """
    target = Path(os.path.abspath(path))
    if target.is_symlink() and target.exists():
        target = target.resolve()
    target.parent.mkdir(parents=True, exist_ok=True)
    work = Path(tempfile.mkdtemp(prefix=f".{target.name}.", suffix=".tmp", dir=target.parent))
    try:
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(work, 0o777 & ~umask)
        yield work
        replace_directory(work, target)
    except BaseException:
        shutil.rmtree(work, ignore_errors=True)
        raise


class DirectoryLockedError(RuntimeError):
    """A directory is locked by another live process (see :class:`DirectoryLock`)."""

    def __init__(self, message: str, path: Path, pid: int | None):
        super().__init__(message)
        self.path = path
        self.pid = pid


def _pid_alive(pid: int) -> bool:
    """Whether process ``pid`` exists (POSIX signal 0; on Windows every pid counts as alive,
    since signal 0 there ends the process)."""
    if pid <= 0:
        return False
    if os.name == "nt":  # pragma: no cover (not POSIX)
        return True
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:  # it exists, owned by another user
        return True
    return True


def _read_lock(path: Path) -> tuple[str | None, int | None]:
    """(text, pid) of a lock file: text None when the file is gone, pid None when the text is
    not a process id (empty while its owner is still writing it, or garbled)."""
    try:
        text = path.read_text(encoding="ascii", errors="replace").strip()
    except FileNotFoundError:
        return None, None
    return text, int(text) if text.isdigit() else None


class DirectoryLock:
    """An exclusive lock on a directory, for one process: the file ``directory/name``, created
    atomically (``O_CREAT | O_EXCL``) holding the owner's process id.

    ``with DirectoryLock(directory):`` creates the directory if needed and takes the lock, or
    raises :class:`DirectoryLockedError` at once when a live process holds it (this one too). A
    lock whose process is gone (killed, crashed) is stale and taken over; a lock file that
    stays empty or garbled for ``stale_after`` [s] counts as stale too. The lock is released
    when the block ends, also by an exception or ``KeyboardInterrupt``; a lock that another
    process has taken over in the meantime is left alone. Two processes that take over the same
    stale lock in the same instant are not told apart (the lock is for people starting the
    same job twice, not for arbitration between machines).
    """

    def __init__(self, directory: str | os.PathLike, name: str = ".lock",
                 stale_after: float = 2.0):
        self.directory = Path(directory)
        self.path = self.directory / name
        self.stale_after = float(stale_after)
        self.held = False

    def acquire(self) -> None:
        """Take the lock; raises :class:`DirectoryLockedError` when a live process holds it."""
        self.directory.mkdir(parents=True, exist_ok=True)
        me = str(os.getpid())
        waited = 0.0
        while True:
            try:
                fd = os.open(self.path, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o644)
            except FileExistsError:
                pass
            else:
                try:
                    os.write(fd, (me + "\n").encode("ascii"))
                    os.fsync(fd)
                finally:
                    os.close(fd)
                self.held = True
                return
            text, pid = _read_lock(self.path)
            if text is None:  # released meanwhile: try again
                continue
            if pid is None and waited < self.stale_after:  # its owner may be writing it
                time.sleep(0.05)
                waited += 0.05
                continue
            if pid is not None and _pid_alive(pid):
                raise DirectoryLockedError(
                    f"{str(self.directory)!r} is in use by process {pid} (lock file "
                    f"{str(self.path)!r}); wait for it to finish, or delete the lock file if "
                    f"that process is not using the directory", self.path, pid)
            if _read_lock(self.path)[0] == text:  # stale: take it over
                self.path.unlink(missing_ok=True)

    def release(self) -> None:
        """Remove the lock file if this process still holds it."""
        if not self.held:
            return
        self.held = False
        if _read_lock(self.path)[1] == os.getpid():
            self.path.unlink(missing_ok=True)

    def __enter__(self) -> DirectoryLock:
        self.acquire()
        return self

    def __exit__(self, *exc) -> None:
        self.release()
