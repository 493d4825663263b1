"""Worker processes started from a clean, single-threaded process (ROS-free).

Forking the calling process copies its locks in whatever state its other threads left them
(a tqdm monitor, the DDS threads of an rclpy context, a Dask scheduler's thread writing a
log line): a forked worker that then takes such a lock waits forever. A suite run hung that
way: a Dask worker forked from a pytest process with 22 threads, stuck on stdout's buffer
lock (``_enter_buffered_busy``) in its first flush. The workers of the process pools here
come from multiprocessing's *forkserver* instead: a fresh interpreter, started once per
calling process, imports the preloaded modules single-threaded and forks every worker from
itself, so workers start warm and with no lock held. The server exits when the calling
process does (it watches a pipe to it).

Consequence for callers: a worker inherits the server's state (the modules it imported, the
environment of the calling process when the server started), not the caller's later changes
(a monkeypatch, a variable set afterwards).
"""

from __future__ import annotations

import multiprocessing
from collections.abc import Sequence
from multiprocessing.context import BaseContext

__all__ = ["WORKER_START_METHOD", "worker_context"]

WORKER_START_METHOD = "forkserver"
"""How worker processes start (also the Dask ``multiprocessing-method`` of local workers)."""


def worker_context(preload: Sequence[str] = ()) -> BaseContext:
    """The multiprocessing context of worker pools (``ProcessPoolExecutor(mp_context=...)``).

    ``preload``: modules the forkserver imports before it forks the first worker (so each
    worker starts with them imported). The server is started once per process, at the first
    worker: a later call's ``preload`` applies only if no server runs yet.
    """
    context = multiprocessing.get_context(WORKER_START_METHOD)
    if preload:
        context.set_forkserver_preload(list(preload))
    return context
