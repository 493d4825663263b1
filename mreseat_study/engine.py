"""Run a study's cases: in this process, on a local process pool, or on a Dask cluster.

Cases go out in batches (``batch_size`` cases per task, :func:`run_batch`); each finished
batch is written at once as a part file (:mod:`mreseat_study.table`). The cases that can
run together on the vectorised batch engine are put in the same tasks
(:mod:`mreseat_study.batched`). The executors:

``serial``
    one process, this one (``workers=1``);
``pool``
    ``concurrent.futures.ProcessPoolExecutor`` with ``workers`` processes (default: every
    core), the embedded default;
``dask``
    ``dask.distributed``: a ``LocalCluster`` of ``workers`` single-threaded worker processes
    (``mreseat sweep --workers N``), or an existing cluster's scheduler
    (``--scheduler tcp://HOST:8786``); the workers need this package installed and the
    study's input files at the same paths.

A task whose worker dies is retried once (Dask: ``retries=1``; the pool: alone in a new pool),
then its cases become failed rows. Every row depends only on its case, so the table
is the same, bit for bit outside :data:`~mreseat_study.table.TIMING_COLUMNS`, whatever ran it.

Local workers (the pool's and the ``LocalCluster``'s) start from multiprocessing's forkserver
(:mod:`mreseat_core.worker_processes`), never forked from this process: forked from a
process with threads, a Dask worker hung on a lock that another thread held at the fork.
"""

from __future__ import annotations

import math
import os
import sys
import time
from collections.abc import Callable, Iterator, Sequence
from concurrent.futures import Future, ProcessPoolExecutor, as_completed
from concurrent.futures.process import BrokenProcessPool
from dataclasses import dataclass

from mreseat_core.errors import ConfigError, ParameterError
from mreseat_core.worker_processes import WORKER_START_METHOD, worker_context
from mreseat_study.batched import MIN_GROUP_CASES, group_cap, group_hint
from mreseat_study.cases import Case
from mreseat_study.run_case import failed_rows, run_batch

__all__ = ["EXECUTORS", "Batch", "default_batch_size", "make_batches", "run_batches"]

PRELOAD = ("mreseat_study.run_case",)
"""Imported by the forkserver once, so every pool worker starts with the simulation stack."""

EXECUTORS = ("serial", "pool", "dask")

Rows = list[dict[str, object]]


@dataclass(frozen=True)
class Batch:
    """A task: a few cases run one after the other by one worker."""

    cases: tuple[Case, ...]


def default_batch_size(n_cases: int, workers: int) -> int:
    """About four tasks per worker, 1 to 16 cases each (Dask's task overhead amortised)."""
    return max(1, min(16, math.ceil(n_cases / max(1, 4 * workers))))


def make_batches(cases: Sequence[Case], batch_size: int, *, batched: bool = False,
                 workers: int = 1) -> list[Batch]:
    """``cases`` cut into batches of ``batch_size`` (in study order).

    ``batched``: the cases that may run together on the batch engine
    (:func:`~mreseat_study.batched.group_hint`) go into tasks of their own, larger ones (the
    batch loop's cost per step is nearly flat in the number of cases): a group of ``L >=
    MIN_GROUP_CASES`` cases is cut into tasks of ``max(batch_size, min(group_cap,
    ceil(L / workers)))`` cases (:func:`~mreseat_study.batched.group_cap`: at most 64, fewer
    for long records), so that every worker gets a share; the other cases are cut into
    ``batch_size`` in study order. Tasks are listed by their first case.
    """
    if batch_size < 1:
        msg = f"batch_size={batch_size!r} is out of range; expected an integer >= 1"
        raise ParameterError(msg)
    if not batched:
        return [Batch(tuple(cases[i:i + batch_size])) for i in range(0, len(cases), batch_size)]
    groups: dict[tuple[object, ...], list[Case]] = {}
    plain: list[Case] = []
    for case in cases:
        hint = group_hint(case)
        if hint is None:
            plain.append(case)
        else:
            groups.setdefault(hint, []).append(case)
    tasks: list[tuple[Case, ...]] = []
    for members in groups.values():
        cap = group_cap(members[0])
        if len(members) < MIN_GROUP_CASES or cap < MIN_GROUP_CASES:
            plain.extend(members)
            continue
        size = max(batch_size, min(cap, math.ceil(len(members) / max(1, workers))))
        tasks += [tuple(members[i:i + size]) for i in range(0, len(members), size)]
    plain.sort(key=lambda c: c.index)
    tasks += [tuple(plain[i:i + batch_size]) for i in range(0, len(plain), batch_size)]
    return [Batch(t) for t in sorted(tasks, key=lambda t: t[0].index)]


def _serial(batches: Sequence[Batch], version: str, study: str,
            batched: bool) -> Iterator[Rows]:
    for batch in batches:
        yield run_batch(batch.cases, version, study, batched=batched)


def _pool(batches: Sequence[Batch], version: str, study: str, workers: int,
          batched: bool) -> Iterator[Rows]:
    """The pool; batches lost with a broken pool are retried once, each in a pool of its own.

    A dying worker breaks the whole pool, so every batch in flight fails with it; running
    each of those once more alone tells the batch that kills its worker (failed rows) from
    the ones that were only in its way.
    """
    broken: list[Batch] = []
    with ProcessPoolExecutor(max_workers=workers, mp_context=worker_context(PRELOAD)) as pool:
        futures: dict[Future[Rows], Batch] = {
            pool.submit(run_batch, b.cases, version, study, batched=batched): b
            for b in batches}
        for future in as_completed(futures):
            try:
                yield future.result()
            except (BrokenProcessPool, OSError, RuntimeError):
                broken.append(futures[future])
    for batch in sorted(broken, key=lambda b: b.cases[0].index):
        try:
            with ProcessPoolExecutor(max_workers=1, mp_context=worker_context(PRELOAD)) as alone:
                yield alone.submit(run_batch, batch.cases, version, study,
                                   batched=batched).result()
        except (BrokenProcessPool, OSError, RuntimeError) as err:
            yield failed_rows(batch.cases, version, study,
                              f"worker failed twice: {type(err).__name__}: {err}")


def _dask(batches: Sequence[Batch], version: str, study: str, workers: int,
          scheduler: str | None, batched: bool) -> Iterator[Rows]:
    from distributed import Client, LocalCluster
    from distributed import as_completed as dask_completed

    cluster = None
    if scheduler is None:
        import dask

        # Local workers come from the forkserver (module docstring); distributed ships no
        # type hints for these (untyped calls).
        with dask.config.set({"distributed.worker.multiprocessing-method": WORKER_START_METHOD}):
            cluster = LocalCluster(n_workers=workers, threads_per_worker=1,  # type: ignore[no-untyped-call]
                                   processes=True, dashboard_address=None, silence_logs=40)
        client = Client(cluster)  # type: ignore[no-untyped-call]
    else:
        try:
            client = Client(scheduler, timeout="10s")  # type: ignore[no-untyped-call]
        except (OSError, TimeoutError, ValueError) as err:
            msg = (f"--scheduler {scheduler!r}: cannot reach a Dask scheduler there ({err}); "
                   "expected tcp://HOST:PORT of a running `dask scheduler`")
            raise ConfigError(msg) from err
    try:
        futures = {client.submit(run_batch, b.cases, version, study, batched=batched,
                                 retries=1, pure=False): b for b in batches}
        for future in dask_completed(futures):  # type: ignore[no-untyped-call]
            batch = futures[future]
            try:
                yield future.result()
            except Exception as err:  # the task failed twice (a dead worker): failed rows
                yield failed_rows(batch.cases, version, study,
                                  f"task failed twice: {type(err).__name__}: {err}")
    finally:
        client.close()  # type: ignore[no-untyped-call]
        if cluster is not None:
            cluster.close()


def run_batches(batches: Sequence[Batch], *, executor: str, workers: int, version: str,
                study_sha256: str, scheduler: str | None = None,
                on_rows: Callable[[Rows], None], batched: bool = True) -> None:
    """Run every batch; ``on_rows`` gets each finished batch's rows as soon as it is done.

    ``batched``: see :func:`~mreseat_study.run_case.run_batch`.
    """
    if executor not in EXECUTORS:
        msg = f"executor={executor!r} is unknown; expected one of {EXECUTORS}"
        raise ParameterError(msg)
    if executor == "serial":
        stream = _serial(batches, version, study_sha256, batched)
    elif executor == "pool":
        stream = _pool(batches, version, study_sha256, workers, batched)
    else:
        stream = _dask(batches, version, study_sha256, workers, scheduler, batched)
    for rows in stream:
        on_rows(rows)


def local_cores() -> int:
    """Cores this process may use."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # pragma: no cover - not Linux
        return os.cpu_count() or 1


def eta_text(done: int, total: int, started: float) -> str:
    """Expected end time ``HH:MM:SS`` from the rate so far (or ``?``)."""
    if done == 0:
        return "?"
    remaining = (time.monotonic() - started) / done * (total - done)
    return time.strftime("%H:%M:%S", time.localtime(time.time() + remaining))


def progress_enabled(quiet: bool) -> bool:
    """tqdm on stderr only for a terminal and without ``--json``."""
    return not quiet and sys.stderr.isatty()
