"""A module-level lock for tests/test_worker_processes.py (importable by a worker process)."""

from __future__ import annotations

import threading

LOCK = threading.Lock()


def try_lock(timeout_s: float = 0.5) -> bool:
    """True if this process can take :data:`LOCK` within ``timeout_s`` (then it lets go)."""
    if not LOCK.acquire(timeout=timeout_s):
        return False
    LOCK.release()
    return True
