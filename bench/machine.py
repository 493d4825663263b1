"""What the benchmarks read off the machine: the host's steal time from ``/proc/stat``.

On a shared VM the hypervisor gives part of the guest's CPU time to other guests ("steal");
a latency measured while that share is high says more about the host than about the code,
so every graph benchmark prints it beside its figures.
"""

from __future__ import annotations

__all__ = ["cpu_times", "steal_share"]


def cpu_times() -> list[int]:
    """The aggregate ``cpu`` line of ``/proc/stat`` (clock ticks per state)."""
    with open("/proc/stat") as f:
        return [int(x) for x in f.readline().split()[1:]]


def steal_share(before: list[int], after: list[int]) -> float:
    """Share of all CPU time between two :func:`cpu_times` readings that was stolen [0..1]."""
    delta = [b - a for a, b in zip(before, after, strict=False)]
    total = sum(delta[:8])  # user nice system idle iowait irq softirq steal
    return delta[7] / total if total > 0 and len(delta) > 7 else float("nan")
