"""One graph per ROS domain on this host: a lock the launcher holds while its graph runs.

Two graphs in the same ``ROS_DOMAIN_ID`` see each other: each controller gets both plants'
states, each plant both drivers' currents, and the launcher's lifecycle client could
configure or deactivate the *other* graph's nodes of the same names. Nothing in DDS refuses
it, and the result is not an error message but two broken runs. So ``mreseat launch`` takes
an exclusive ``flock`` on one small file per domain (and network namespace: graphs in two
namespaces, the two "hosts" of tests/test_two_hosts.py, cannot meet on the loopback) before
it starts anything, and a second launch in the same domain stops at once with a message
that names the first (its pid and command) and a free domain to use instead.

The lock is the kernel's: it goes with the launcher's process however that ends (SIGKILL
included), so a stale file never blocks a later run. It covers the graphs started by
``mreseat launch`` on this host (the default discovery range, ``LOCALHOST``, reaches no
further); a graph started otherwise (``ros2 launch``, another host with
``--discovery subnet``) is not seen. ROS-free.
"""

from __future__ import annotations

import contextlib
import fcntl
import os
import tempfile
from pathlib import Path

from mreseat_core.errors import ConfigError

__all__ = ["DOMAIN_LOCK_DIR_ENV", "MAX_DOMAIN_ID", "DomainLock", "domain_id"]

DOMAIN_LOCK_DIR_ENV = "MRESEAT_DOMAIN_LOCK_DIR"
"""Where the lock files go (default: the system's temporary directory)."""

MAX_DOMAIN_ID = 232
"""The largest ``ROS_DOMAIN_ID`` (Fast DDS's port arithmetic; ROS 2 documents 0..232)."""


def domain_id(environ: dict[str, str] | None = None) -> int:
    """``ROS_DOMAIN_ID`` of ``environ`` (default ``os.environ``): 0 when unset; ConfigError
    naming the value when it is not an integer in 0..232."""
    text = (os.environ if environ is None else environ).get("ROS_DOMAIN_ID", "").strip()
    if not text:
        return 0
    try:
        value = int(text)
    except ValueError:
        value = -1
    if not 0 <= value <= MAX_DOMAIN_ID:
        msg = f"ROS_DOMAIN_ID={text!r} is invalid; expected an integer in 0..{MAX_DOMAIN_ID}"
        raise ConfigError(msg)
    return value


def _namespace() -> str:
    """The network namespace's inode ('' where /proc does not say)."""
    with contextlib.suppress(OSError):
        return str(os.stat("/proc/self/ns/net").st_ino)
    return ""


def _lock_dir() -> Path:
    return Path(os.environ.get(DOMAIN_LOCK_DIR_ENV) or tempfile.gettempdir())


class DomainLock:
    """The exclusive lock of one ROS domain on this host (a context manager).

    Parameters
    ----------
    domain : int
        The ``ROS_DOMAIN_ID`` (:func:`domain_id`).
    owner : str
        Who holds it (written into the file for the message a second launch prints).
    """

    def __init__(self, domain: int, owner: str) -> None:
        self.domain = domain
        self.owner = owner
        self.problem = ""
        """Why no lock is held although none was refused ('' normally)."""
        self._fd: int | None = None

    def path(self, domain: int | None = None) -> Path:
        net = _namespace()
        suffix = f"_net{net}" if net else ""
        return _lock_dir() / f"mreseat_ros_domain_{self.domain if domain is None else domain}" \
            f"{suffix}.lock"

    def _try(self, domain: int) -> int | None:
        """The locked file's descriptor, or None when another process holds it."""
        fd = os.open(self.path(domain), os.O_RDWR | os.O_CREAT | os.O_CLOEXEC, 0o666)
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            os.close(fd)
            return None
        return fd

    def free_domain(self) -> int | None:
        """The smallest other domain in 1..232 no ``mreseat launch`` here holds (tried and
        released at once: a suggestion, not a reservation)."""
        for candidate in range(1, MAX_DOMAIN_ID + 1):
            if candidate == self.domain:
                continue
            fd = self._try(candidate)
            if fd is not None:
                os.close(fd)
                return candidate
        return None

    def acquire(self) -> None:
        """Take the lock; ConfigError naming the holder and a free domain when it is held."""
        try:
            fd = self._try(self.domain)
        except OSError as err:  # an unwritable lock directory must not stop a launch
            self._fd = None
            self.problem = f"no domain lock ({err.strerror})"
            return
        if fd is None:
            holder = ""
            with contextlib.suppress(OSError):
                holder = self.path().read_text().strip()
            free = self.free_domain()
            retry = (f"; stop it, or run this graph in another domain, e.g. "
                     f"ROS_DOMAIN_ID={free} mreseat launch ...") if free is not None else ""
            msg = (f"another graph runs on ROS_DOMAIN_ID={self.domain} on this host "
                   f"({holder or 'an mreseat launch'}): the two graphs would exchange "
                   f"messages and both runs would break{retry}")
            raise ConfigError(msg)
        os.ftruncate(fd, 0)
        os.pwrite(fd, self.owner.encode(), 0)
        self._fd = fd

    def release(self) -> None:
        if self._fd is not None:
            os.close(self._fd)  # the kernel drops the lock with the last descriptor
            self._fd = None

    def __enter__(self) -> DomainLock:
        self.acquire()
        return self

    def __exit__(self, *exc: object) -> None:
        self.release()
