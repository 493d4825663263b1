"""The ``/diagnostics`` of a recorded graph run (``diagnostic_msgs/DiagnosticArray``).

Every node of the graph publishes one status per period (its name ``/plant``, ``/recorder``,
...; a level OK/WARN/ERROR/STALE; key/value strings of its counters: latencies, deadline
misses, late and bad messages, lost states). :func:`read_diagnostics` returns every status in
log-time order; :func:`last_by_node` the last one of each node (its counters at the end of
the run) and :func:`worst_by_node` the worst level each node reported during the run.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from mreseat.bags.reader import iter_topics

__all__ = ["LEVEL_NAMES", "DiagnosticEntry", "last_by_node", "read_diagnostics",
           "worst_by_node"]

DIAGNOSTICS_TOPIC = "/diagnostics"

LEVEL_NAMES = {0: "OK", 1: "WARN", 2: "ERROR", 3: "STALE"}
"""``diagnostic_msgs/DiagnosticStatus`` levels (a byte) by value."""

_SEVERITY = {"OK": 0, "STALE": 1, "WARN": 2, "ERROR": 3}
"""Order used to pick the worst level (STALE: no news, milder than WARN)."""


@dataclass(frozen=True, slots=True)
class DiagnosticEntry:
    """One status of one ``/diagnostics`` message."""

    log_time_ns: int
    node: str
    level: str
    """``"OK"``, ``"WARN"``, ``"ERROR"`` or ``"STALE"`` (``"LEVEL<n>"`` for another byte)."""
    message: str
    values: dict[str, str]


def read_diagnostics(path: str | Path) -> list[DiagnosticEntry]:
    """Every ``/diagnostics`` status of the bag at ``path`` ([] if it has no such topic)."""
    entries: list[DiagnosticEntry] = []
    for _, log_ns, _, message in iter_topics(path, (DIAGNOSTICS_TOPIC,),
                                             optional=(DIAGNOSTICS_TOPIC,)):
        for status in message.status:
            level = int(status.level)
            entries.append(DiagnosticEntry(
                int(log_ns), str(status.name), LEVEL_NAMES.get(level, f"LEVEL{level}"),
                str(status.message), {str(kv.key): str(kv.value) for kv in status.values}))
    return entries


def last_by_node(entries: list[DiagnosticEntry]) -> dict[str, DiagnosticEntry]:
    """The last status of each node (by log time), in the order the nodes first reported."""
    last: dict[str, DiagnosticEntry] = {}
    for entry in sorted(entries, key=lambda e: e.log_time_ns):
        last[entry.node] = entry
    return last


def worst_by_node(entries: list[DiagnosticEntry]) -> dict[str, DiagnosticEntry]:
    """The first status of each node at the worst level it reported."""
    worst: dict[str, DiagnosticEntry] = {}
    for entry in sorted(entries, key=lambda e: e.log_time_ns):
        held = worst.get(entry.node)
        if held is None or _SEVERITY.get(entry.level, 3) > _SEVERITY.get(held.level, 3):
            worst[entry.node] = entry
    return worst
