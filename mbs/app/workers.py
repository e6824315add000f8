"""Local worker processes that end with the process that started them, kept for the next
sweep, and tasks streamed through them or through a dask cluster with a bounded number in
flight.

A :class:`concurrent.futures.ProcessPoolExecutor` whose main process is killed (``kill -9``, an
out-of-memory kill) leaves its workers running: nothing tells them. The pools of
:func:`process_pool` start every worker with :func:`watch_parent`, a daemon thread that ends
the worker as soon as its parent process is gone.

Starting a worker costs about a second (the interpreter, the engine's imports, the numba cache);
:func:`shared_pool` keeps one pool for the next call, as long as the number of workers and what
a new worker would inherit (``sys.path``, the environment, the working directory) are the same,
so that a second sweep in the same process starts at once on warm workers (their compiled
models too: see :mod:`mbs.app.sweep`). :func:`shutdown_pools` ends it.
"""

from __future__ import annotations

import multiprocessing
import os
import sys
import threading
import time
from collections.abc import Callable, Iterable
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait

#: How often [s] a worker checks that its parent process is still there.
PARENT_POLL = 0.5
#: The exit status of a worker that ended because its parent was gone.
EXIT_ORPHANED = 3
#: Tasks in flight per worker: one running, the next ones waiting beside it.
IN_FLIGHT_PER_WORKER = 2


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


_SHARED: dict = {}
_LOCK = threading.Lock()


def _inherited() -> tuple:
    """What a new worker would inherit and an old one does not see change."""
    return tuple(sys.path), tuple(sorted(os.environ.items())), os.getcwd()


def shared_pool(workers: int) -> ProcessPoolExecutor:
    """The process pool of ``workers`` workers kept for this process (:func:`process_pool`):
    the one of the last call when it has as many workers, is not broken and was started with
    the same ``sys.path``, environment and working directory; otherwise a new one (the old one
    is shut down)."""
    key = (int(workers), _inherited())
    with _LOCK:
        pool = _SHARED.get("pool")
        if pool is not None and (_SHARED["key"] != key or getattr(pool, "_broken", False)):
            _SHARED.clear()
            pool.shutdown(wait=False, cancel_futures=True)
            pool = None
        if pool is None:
            pool = process_pool(workers)
            _SHARED.update(pool=pool, key=key)
        return pool


def discard_pool(pool: ProcessPoolExecutor) -> None:
    """Shut ``pool`` down without waiting and forget it (after an error or an interruption:
    the next call starts a new one)."""
    with _LOCK:
        if _SHARED.get("pool") is pool:
            _SHARED.clear()
    pool.shutdown(wait=False, cancel_futures=True)


def shutdown_pools() -> None:
    """End the kept pool's workers (waits for them)."""
    with _LOCK:
        pool = _SHARED.pop("pool", None)
        _SHARED.clear()
    if pool is not None:
        pool.shutdown(wait=True)


#: ``on_result(key, result, error)``: a task's result, or the exception that stands for it.
OnResult = Callable[[object, object, BaseException | None], None]


def stream_pool(function: Callable, tasks: Iterable[tuple[object, tuple]], workers: int,
                on_result: OnResult) -> None:
    """Run ``function(*args)`` for each ``(key, args)`` of ``tasks`` (an iterable, taken as
    tasks are needed) on :func:`shared_pool`, at most ``IN_FLIGHT_PER_WORKER × workers`` in
    flight, and call ``on_result(key, result, None)`` in the order they finish. A task that
    raises, or whose worker died, gives ``on_result(key, None, exc)``; once the pool is broken
    (a worker process died), every task not yet run gives ``on_result(key, None, exc)`` too,
    and the pool is replaced at the next call. An exception of ``on_result`` or an interruption
    (Ctrl-C) cancels what waits and shuts the pool down before it propagates."""
    pool = shared_pool(workers)
    limit = max(1, IN_FLIGHT_PER_WORKER * int(workers))
    todo = iter(tasks)
    running: dict[Future, object] = {}
    broken: BaseException | None = None
    try:
        while True:
            while broken is None and len(running) < limit:
                item = next(todo, None)
                if item is None:
                    break
                key, args = item
                try:
                    running[pool.submit(function, *args)] = key
                except RuntimeError as exc:  # BrokenProcessPool, or shut down
                    broken = exc
                    on_result(key, None, exc)
            if not running:
                break
            done, _ = wait(running, return_when=FIRST_COMPLETED)
            for fut in done:
                key = running.pop(fut)
                try:
                    result = fut.result()
                except Exception as exc:  # the worker process died, or a result did not pickle
                    if getattr(pool, "_broken", False):
                        broken = broken or exc
                    on_result(key, None, exc)
                else:
                    on_result(key, result, None)
        if broken is not None:
            for key, _ in todo:
                on_result(key, None, broken)
            discard_pool(pool)
    except BaseException:
        discard_pool(pool)
        raise


def stream_dask(client, function: Callable, tasks: Iterable[tuple[object, tuple]],
                on_result: OnResult) -> None:
    """Run ``function(*args)`` for each ``(key, args)`` of ``tasks`` as tasks on the dask
    cluster of ``client`` (a ``distributed.Client``), at most ``IN_FLIGHT_PER_WORKER`` × its
    threads in flight, and call ``on_result`` as :func:`stream_pool` does (a task that failed,
    or whose workers were lost too often, gives ``on_result(key, None, exc)``). An exception of
    ``on_result`` or an interruption cancels the tasks in flight before it propagates."""
    from distributed import as_completed  # optional dependency (the caller checked)

    threads = sum(client.nthreads().values()) or 1
    limit = max(1, IN_FLIGHT_PER_WORKER * threads)
    todo = iter(tasks)
    running: dict = {}

    def submit() -> bool:
        item = next(todo, None)
        if item is None:
            return False
        key, args = item
        fut = client.submit(function, *args, pure=False)
        running[fut] = key
        return True

    while len(running) < limit and submit():
        pass
    if not running:
        return
    queue = as_completed(list(running))
    try:
        for fut in queue:
            key = running.pop(fut)
            try:
                result = fut.result()
            except Exception as exc:  # a worker was lost too often, or the task failed
                on_result(key, None, exc)
            else:
                on_result(key, result, None)
            fut.release()
            while len(running) < limit and submit():
                queue.add(next(reversed(running)))
    except BaseException:
        client.cancel(list(running))
        raise
