"""Worker processes start from the forkserver, not forked from the caller with its locks.

The failure this guards against: a Dask worker forked from a pytest process with 22 threads
hung for good on stdout's buffer lock, held by another thread at the fork. Here a thread of
this process holds a module-level lock while a pool of :func:`worker_context` runs a task
that takes the same lock: a worker forked from this process would get the lock as held
(copied with the memory) and fail to take it; a worker from the forkserver, which imported
the module itself, takes it at once.
"""

from __future__ import annotations

import threading
from concurrent.futures import ProcessPoolExecutor

import _held_lock

from mreseat_core.worker_processes import WORKER_START_METHOD, worker_context


def test_pool_workers_do_not_inherit_a_lock_another_thread_holds() -> None:
    held, release = threading.Event(), threading.Event()

    def hold() -> None:
        with _held_lock.LOCK:
            held.set()
            release.wait(60.0)

    holder = threading.Thread(target=hold, daemon=True)
    holder.start()
    assert held.wait(5.0)
    try:
        assert not _held_lock.try_lock(0.05)  # held here, by the other thread
        context = worker_context()
        assert context.get_start_method() == WORKER_START_METHOD == "forkserver"
        with ProcessPoolExecutor(max_workers=1, mp_context=context) as pool:
            assert pool.submit(_held_lock.try_lock, 5.0).result(timeout=120.0)
    finally:
        release.set()
        holder.join(5.0)
