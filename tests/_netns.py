"""Two network namespaces joined by a veth pair: two "hosts" on one machine, for the tests.

:func:`netns_pair` creates ``mreseat_<random>_a`` and ``mreseat_<random>_b``, each with
``lo`` up and one end of a veth pair, addressed on a private /30 (``10.213.x.(4k+1)/30`` in
A, ``.(4k+2)`` in B; the namespaces have no other interface, so nothing sent there leaves
them), and removes both in a ``finally``: every process still inside is SIGKILLed first
(``ip netns pids``), deleting a namespace destroys its veth end and with it the pair.
``<random>`` is ``p<pid>x<hex>``: the creating process's id and a random tag, so a pair
left behind by a test process that was killed (no ``finally`` ran) is removed by the next
:func:`netns_pair` once that process is gone.
Creating them needs root (CAP_SYS_ADMIN, CAP_NET_ADMIN) and iproute2's ``ip``;
:func:`netns_unavailable` says why they cannot be created here (the tests skip with that
reason printed).

:func:`netns_pair` returns once both veth ends are operationally up (``state UP``: the
kernel's link watch sets it, and ``IFF_RUNNING``, some time after ``ip link set up``; 0.1-1 s
under load here). A DDS participant started before that does not see the veth: Fast DDS
2.14 listed only ``lo`` then, bound no socket to the veth's address, and the two
namespaces never discovered each other (measured: the B end was still ``down``, flags
without RUNNING, when a process started at once; such runs failed intermittently, more
often under load).

Commands run inside with :meth:`NetnsPair.command` (``ip netns exec <ns> ...``: ``ip``
enters the namespace and execs the command, so the process started is the command itself
and can be stopped with its group).
"""

from __future__ import annotations

import contextlib
import os
import re
import secrets
import shutil
import signal
import subprocess
import time
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

__all__ = ["NetnsPair", "netns_pair", "netns_unavailable", "ns_list"]

_IP_TIMEOUT_S = 10.0
_NAME = re.compile(r"mreseat_p(\d+)x[0-9a-f]+_[ab]")
"""A namespace this module created: ``mreseat_p<creator pid>x<hex>_a`` / ``_b``."""


def _ip(*args: str, fifo_priority: int = 0) -> None:
    """Run ``ip args...`` (under ``chrt -f fifo_priority`` when given and ``chrt`` exists);
    raise RuntimeError naming the command and its error."""
    chrt = shutil.which("chrt") if fifo_priority else None
    prefix = [chrt, "-f", str(fifo_priority)] if chrt else []
    proc = subprocess.run([*prefix, "ip", *args], capture_output=True, text=True, check=False,
                          timeout=_IP_TIMEOUT_S)
    if proc.returncode != 0:
        msg = f"'ip {' '.join(args)}' failed ({proc.returncode}): {proc.stderr.strip()}"
        raise RuntimeError(msg)


def netns_unavailable() -> str:
    """Why network namespaces cannot be created here ('' when they can: root, ``ip`` found
    and a probe namespace created and deleted)."""
    if shutil.which("ip") is None:
        return "iproute2's 'ip' is not installed (apt-get install iproute2)"
    if os.geteuid() != 0:
        return f"creating network namespaces needs root (euid {os.geteuid()})"
    probe = f"mreseat_p{os.getpid()}x{secrets.token_hex(3)}_a"
    try:
        _ip("netns", "add", probe)
    except (RuntimeError, OSError, subprocess.TimeoutExpired) as err:
        return f"cannot create a network namespace: {err}"
    with contextlib.suppress(RuntimeError, OSError, subprocess.TimeoutExpired):
        _ip("netns", "del", probe)
    return ""


@dataclass(frozen=True, slots=True)
class NetnsPair:
    """Two namespaces ``ns_a`` / ``ns_b`` joined by ``veth_a`` (in A) and ``veth_b`` (in B),
    addressed ``addr_a`` / ``addr_b`` on one /30."""

    ns_a: str
    ns_b: str
    veth_a: str
    veth_b: str
    addr_a: str
    addr_b: str

    def command(self, ns: str, cmd: list[str]) -> list[str]:
        """``cmd`` run inside namespace ``ns``."""
        return ["ip", "netns", "exec", ns, *cmd]

    def set_link(self, ns: str, up: bool, *, fifo_priority: int = 0) -> None:
        """Take the veth end in namespace ``ns`` up or down (``ip -n ns link set ...``);
        ``fifo_priority`` > 0 runs ``ip`` SCHED_FIFO (an ordinary ``ip`` took up to 0.6 s to
        return beside a real-time graph's FIFO processes on two vCPUs)."""
        dev = self.veth_a if ns == self.ns_a else self.veth_b
        _ip("-n", ns, "link", "set", dev, "up" if up else "down", fifo_priority=fifo_priority)

    def pids(self) -> list[int]:
        """The processes still inside either namespace."""
        return _ns_pids(self.ns_a) + _ns_pids(self.ns_b)

    def exists(self) -> bool:
        """Whether either namespace still exists."""
        return bool(ns_list() & {self.ns_a, self.ns_b})


_RUNNING_TIMEOUT_S = 10.0
"""How long :func:`netns_pair` waits for both veth ends to be operationally up [s]."""


def _wait_running(ns: str, dev: str) -> None:
    """Until ``dev`` in ``ns`` is operationally up (``state UP``); RuntimeError after
    :data:`_RUNNING_TIMEOUT_S`."""
    deadline = time.monotonic() + _RUNNING_TIMEOUT_S
    out = ""
    while time.monotonic() < deadline:
        out = subprocess.run(["ip", "-n", ns, "-o", "link", "show", "dev", dev],
                             capture_output=True, text=True, check=False,
                             timeout=_IP_TIMEOUT_S).stdout
        if " state UP " in out:
            return
        time.sleep(0.02)
    msg = f"{dev} in {ns} not operationally up after {_RUNNING_TIMEOUT_S:g} s: {out.strip()}"
    raise RuntimeError(msg)


def _ns_pids(ns: str) -> list[int]:
    proc = subprocess.run(["ip", "netns", "pids", ns], capture_output=True, text=True,
                          check=False, timeout=_IP_TIMEOUT_S)
    return [int(p) for p in proc.stdout.split() if p.isdigit()]


def _kill_and_delete(ns: str) -> None:
    """SIGKILL every process inside ``ns``, then delete it (errors ignored)."""
    with contextlib.suppress(RuntimeError, OSError, subprocess.TimeoutExpired):
        for pid in _ns_pids(ns):
            with contextlib.suppress(ProcessLookupError):
                os.kill(pid, signal.SIGKILL)
    with contextlib.suppress(RuntimeError, OSError, subprocess.TimeoutExpired):
        _ip("netns", "del", ns)


def ns_list() -> set[str]:
    """The names of the network namespaces that exist (``ip netns list``)."""
    proc = subprocess.run(["ip", "netns", "list"], capture_output=True, text=True,
                          check=False, timeout=_IP_TIMEOUT_S)
    return {line.split()[0] for line in proc.stdout.splitlines() if line.strip()}


def _remove_stale() -> None:
    """Remove the namespaces of creators that are gone (killed before their ``finally``)."""
    for name in ns_list():
        match = _NAME.fullmatch(name)
        if match and not Path(f"/proc/{match.group(1)}").exists():
            _kill_and_delete(name)


@contextlib.contextmanager
def netns_pair() -> Iterator[NetnsPair]:
    """Create the two namespaces and the veth pair (module docstring); remove them on exit,
    also when the body or the creation fails.

    Raises
    ------
    RuntimeError
        An ``ip`` command failed (its command line and error in the message), or a veth
        end did not come up.
    """
    _remove_stale()
    tag = secrets.token_hex(4)
    block = 4 * secrets.randbelow(64)  # one /30 of 10.213.x.0/24
    subnet = f"10.213.{secrets.randbelow(256)}"
    name = f"mreseat_p{os.getpid()}x{tag}"
    pair = NetnsPair(ns_a=f"{name}_a", ns_b=f"{name}_b",
                     veth_a=f"mrs{tag[:6]}a", veth_b=f"mrs{tag[:6]}b",  # <= 15 characters
                     addr_a=f"{subnet}.{block + 1}", addr_b=f"{subnet}.{block + 2}")
    try:
        _ip("netns", "add", pair.ns_a)
        _ip("netns", "add", pair.ns_b)
        _ip("-n", pair.ns_a, "link", "add", pair.veth_a, "type", "veth",
            "peer", "name", pair.veth_b, "netns", pair.ns_b)
        for ns, dev, addr in ((pair.ns_a, pair.veth_a, pair.addr_a),
                              (pair.ns_b, pair.veth_b, pair.addr_b)):
            _ip("-n", ns, "addr", "add", f"{addr}/30", "dev", dev)
            _ip("-n", ns, "link", "set", "lo", "up")
            _ip("-n", ns, "link", "set", dev, "up")
        _wait_running(pair.ns_a, pair.veth_a)
        _wait_running(pair.ns_b, pair.veth_b)
        yield pair
    finally:  # whatever is left inside is killed; the veth pair goes with the namespaces
        _kill_and_delete(pair.ns_a)
        _kill_and_delete(pair.ns_b)
