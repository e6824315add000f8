"""Local worker processes that end with the process that started them.

A :class:`concurrent.futures.ProcessPoolExecutor` whose main process is killed (``kill -9``, an
out-of-memory kill) leaves its workers running: nothing tells them. The pools of
:func:`process_pool` start every worker with :func:`watch_parent`, a daemon thread that ends
the worker as soon as its parent process is gone.
"""

from __future__ import annotations

import multiprocessing
import os
import threading
import time
from concurrent.futures import ProcessPoolExecutor

#: How often [s] a worker checks that its parent process is still there.
PARENT_POLL = 0.5
#: The exit status of a worker that ended because its parent was gone.
EXIT_ORPHANED = 3


def _watch(parent: int, interval: float) -> None:
    while os.getppid() == parent:
        time.sleep(interval)
    os._exit(EXIT_ORPHANED)


def watch_parent(parent: int, interval: float = PARENT_POLL) -> None:
    """Pool initializer: end this process (``os._exit``, exit status :data:`EXIT_ORPHANED`)
    within ``interval`` [s] of its parent process ``parent`` (a process id) being gone, seen as
    this process's parent id changing (an orphan is adopted by another process)."""
    if os.getppid() != parent:
        os._exit(EXIT_ORPHANED)
    threading.Thread(target=_watch, args=(parent, interval), name="mbs-watch-parent",
                     daemon=True).start()


def process_pool(workers: int) -> ProcessPoolExecutor:
    """A pool of ``workers`` processes (spawn start method) that end when this process ends,
    even when it is killed (see :func:`watch_parent`)."""
    ctx = multiprocessing.get_context("spawn")
    return ProcessPoolExecutor(max_workers=workers, mp_context=ctx, initializer=watch_parent,
                               initargs=(os.getpid(),))
