"""``mreseat sweep`` at scale: throughput per executor, Dask task overhead, flat memory (issue 15).

Measured side by side in one run (``python bench/bench_sweep.py [--json] [--only PART]``):

``throughput``
    runs per second of a study of 10 s runs (Bell-412 + noise, skyhook and stiffness switching,
    24 cases) on the one-case-at-a-time path (``batched=False``, as before the batch path) in
    one process, on the process pool of every core and on a 2-worker Dask ``LocalCluster``
    (the forkserver's and the cluster's start-up timed apart: the workers come from
    :mod:`mreseat_core.worker_processes`' forkserver, started once per sweep). Target: each
    parallel path keeps >= 80 % of the one-process speed per worker.
``batched``
    the vectorised batch path (:mod:`mreseat_study.batched`) on a study it applies to (10 s
    stiffness-switching runs, 4 occupant masses x 32 seeds = 128 cases, in the 2 tasks of 64
    that ``make_batches`` cuts for 2 workers): runs/s in one process batched against one
    process one case at a time (and in forced groups of 4, 8 and 16, the break-even behind
    ``MIN_GROUP_CASES``), then the same 2 tasks over the process pool and over a 2-worker
    LocalCluster. Target: >= 80 % of the batched one-process speed per worker.
``ceiling``
    what this machine allows at all: the same pure CPU work (a Python loop; small numpy
    operations like a simulation step) in 1 process, then in 2 processes at once; the
    per-process speed of the pair against the single one is the ceiling of any per-core
    efficiency here. Beside it: the topology (``lscpu`` threads per core, ``/proc/cpuinfo``
    siblings and cores) and the steal share of ``/proc/stat`` over the measurement.
``dask``
    the overhead of one Dask task (empty batches through the same ``run_batch``), and the task
    size (cases per task) that brings it under 5 % of the work, from the measured per-run cost.
``memory``
    peak RSS of ``mreseat simulate --stream`` (Bell-412, passive and skyhook) for 60 s, 600 s and
    2 h records, and of ``mreseat iso2631 evaluate`` on CSV records of the same lengths (each in
    its own process, ``ru_maxrss`` of the child). Target: < 200 MB for the 2-hour record, flat in
    the length. ``--long`` adds the 2-hour runs (minutes each).
``projection``
    a 1-million-run study on a 100-worker cluster, projected from the measured per-run cost and
    task overhead (a projection, not a measurement).
"""

from __future__ import annotations

import os

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
os.environ.setdefault("OMP_NUM_THREADS", "1")

import argparse
import math
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from bench.machine import cpu_times, steal_share  # noqa: E402
from bench.result_table import ResultTable  # noqa: E402
from mreseat_study.cases import generate_cases  # noqa: E402
from mreseat_study.engine import local_cores, make_batches, run_batches  # noqa: E402
from mreseat_study.run_case import run_batch  # noqa: E402
from mreseat_study.schema import parse_study  # noqa: E402

MEMORY_TARGET_MB = 200.0
EFFICIENCY_TARGET = 0.80


def _study(n_seeds: int) -> object:
    return parse_study({"schema": "mreseat-study", "schema_version": 1, "name": "bench",
                        "fixed": {"excitation": "bell412-noise", "duration_s": 10.0},
                        "baseline": False,
                        "axes": {"seed": list(range(n_seeds)),
                                 "controller": ["skyhook", "stiffness-switching"]}})


def _time_executor(cases: list[object], executor: str, workers: int, batch: int, *,
                   batched: bool = False, split: int = 1) -> float:
    batches = make_batches(cases, batch, batched=batched, workers=split)  # type: ignore[arg-type]
    start = time.perf_counter()
    run_batches(batches, executor=executor, workers=workers, version="bench",
                study_sha256="", on_rows=lambda rows: None, batched=batched)
    return time.perf_counter() - start


def _local_cluster() -> tuple[object, object]:
    """A 2-worker LocalCluster as ``mreseat sweep --workers 2`` starts it (forkserver)."""
    import dask
    from distributed import Client, LocalCluster

    from mreseat_core.worker_processes import WORKER_START_METHOD

    with dask.config.set({"distributed.worker.multiprocessing-method": WORKER_START_METHOD}):
        cluster = LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                               dashboard_address=None, silence_logs=40)
    return cluster, Client(cluster)


def _dask_run(cases: list[object], batch: int, *, batched: bool = False,
              split: int = 1) -> tuple[float, float]:
    """(cluster start-up [s], the batches' wall time on it [s])."""
    from distributed import as_completed

    start = time.perf_counter()
    cluster, client = _local_cluster()
    t_start = time.perf_counter() - start
    try:
        start = time.perf_counter()
        futures = [client.submit(run_batch, b.cases, "bench", "", batched=batched,  # type: ignore[attr-defined]
                                 pure=False)
                   for b in make_batches(cases, batch, batched=batched, workers=split)]  # type: ignore[arg-type]
        for future in as_completed(futures):
            future.result()
        return t_start, time.perf_counter() - start
    finally:
        client.close()  # type: ignore[attr-defined]
        cluster.close()  # type: ignore[attr-defined]


def _forkserver_start() -> float:
    """Start the forkserver the local workers come from, as the first pool of a sweep does
    (a fresh interpreter importing the simulation stack; once per process) [s]."""
    from concurrent.futures import ProcessPoolExecutor

    from mreseat_core.worker_processes import worker_context
    from mreseat_study.engine import PRELOAD

    start = time.perf_counter()
    # one trivial task: the server has imported the preload once a worker answers
    with ProcessPoolExecutor(max_workers=1, mp_context=worker_context(PRELOAD)) as pool:
        pool.submit(int).result()
    return time.perf_counter() - start


def throughput(table: ResultTable, info: dict[str, float]) -> None:
    cases = generate_cases(_study(12))  # type: ignore[arg-type]
    n = len(cases)
    cores = local_cores()
    run_batches(make_batches(cases[:2], 1), executor="serial", workers=1, version="w",
                study_sha256="", on_rows=lambda rows: None)  # warm the plant cache
    t_serial = _time_executor(cases, "serial", 1, 4)
    t_server = _forkserver_start()
    t_pool = _time_executor(cases, "pool", cores, 3)
    t_start, t_dask = _dask_run(cases, 3)
    rate_serial = n / t_serial
    rate_pool = n / t_pool
    rate_dask = n / t_dask
    info["per_run_s"] = t_serial / n
    table.row("10 s runs/s, one process", rate_serial, "runs/s", "-", None)
    table.row("local workers' forkserver start-up (once per sweep)", t_server, "s", "-", None)
    table.row(f"10 s runs/s, process pool ({cores} workers, forkserver start-up excluded)",
              rate_pool, "runs/s", "-", None)
    table.row("10 s runs/s, Dask LocalCluster 2 workers (start-up excluded)", rate_dask,
              "runs/s", "-", None)
    table.row("Dask LocalCluster start-up (2 workers from the forkserver)", t_start, "s", "-",
              None)
    eff_pool = rate_pool / (cores * rate_serial)
    eff_dask = rate_dask / (2 * rate_serial)
    table.row("pool speed per worker / one process", eff_pool, "-", ">= 0.8",
              eff_pool >= EFFICIENCY_TARGET)
    table.row("Dask speed per worker / one process", eff_dask, "-", ">= 0.8",
              eff_dask >= EFFICIENCY_TARGET)


def _batched_study() -> object:
    return parse_study({"schema": "mreseat-study", "schema_version": 1, "name": "bench-batch",
                        "fixed": {"excitation": "bell412-noise", "duration_s": 10.0},
                        "baseline": False,
                        "axes": {"occupant_mass_kg": [50.0, 65.0, 80.0, 100.0],
                                 "seed": list(range(32)),
                                 "controller": ["stiffness-switching"]}})


def batched(table: ResultTable, info: dict[str, float]) -> None:
    cases = generate_cases(_batched_study())  # type: ignore[arg-type]
    n = len(cases)
    cores = local_cores()
    # the same tasks on every path: make_batches' split for 2 workers (2 tasks of 64 cases)
    split = 2
    _time_executor(cases[:8], "serial", 1, 8)  # warm the four plants' levels
    t_one = _time_executor(cases, "serial", 1, 16, batched=False)
    t_batch = _time_executor(cases, "serial", 1, 16, batched=True, split=split)
    small = {}
    for size in (4, 8, 16):  # groups forced below MIN_GROUP_CASES, for the break-even
        start = time.perf_counter()
        for batch in make_batches(cases, size):  # type: ignore[arg-type]
            run_batch(batch.cases, "bench", "", batched=True, min_group=2)
        small[size] = time.perf_counter() - start
    _forkserver_start()  # running already when throughput ran first: then at once
    t_pool = _time_executor(cases, "pool", cores, 16, batched=True, split=split)
    _, t_dask = _dask_run(cases, 16, batched=True, split=split)
    rate_one, rate_batch = n / t_one, n / t_batch
    rate_pool, rate_dask = n / t_pool, n / t_dask
    info["batched_per_run_s"] = t_batch / n
    table.row(f"batch path: 10 s runs/s, one process, one case at a time ({n} runs)", rate_one,
              "runs/s", "-", None)
    table.row(f"batch path: 10 s runs/s, one process, batched ({n // split} per group)",
              rate_batch, "runs/s", "-", None)
    table.row("batch path: batched / one case at a time, one process", rate_batch / rate_one,
              "-", "-", None)
    for size, wall in small.items():
        table.row(f"batch path: batched in groups of {size} / one case at a time, one process",
                  (n / wall) / rate_one, "-", "-", None)
    table.row(f"batch path: 10 s runs/s, process pool ({cores} workers), batched", rate_pool,
              "runs/s", "-", None)
    table.row("batch path: 10 s runs/s, Dask 2 workers, batched", rate_dask, "runs/s", "-",
              None)
    eff_pool = rate_pool / (cores * rate_batch)
    eff_dask = rate_dask / (2 * rate_batch)
    table.row("batch path: pool speed per worker / one process batched", eff_pool, "-",
              ">= 0.8", eff_pool >= EFFICIENCY_TARGET)
    table.row("batch path: Dask speed per worker / one process batched", eff_dask, "-",
              ">= 0.8", eff_dask >= EFFICIENCY_TARGET)


def _python_work(n: int) -> float:
    total = 0.0
    for i in range(n):
        total += (i % 7) * 0.5 - (i % 3)
    return total


def _numpy_work(n: int) -> float:
    rng = np.random.default_rng(0)
    matrix = rng.standard_normal((16, 2, 14, 16)) * 0.05
    w = rng.standard_normal((16, 16))
    rows = np.arange(16)
    slots = np.zeros(16, dtype=np.intp)
    for _ in range(n):
        out = np.matmul(matrix[rows, slots], w[:, :, None])[:, :, 0]
        w[:, :14] = np.clip(out, -1.0, 1.0)
    return float(w.sum())


def _timed(work: str, n: int, start_at: float, results: object) -> None:
    while time.time() < start_at:
        time.sleep(0.001)
    t0 = time.perf_counter()
    (_python_work if work == "python" else _numpy_work)(n)
    results.put(time.perf_counter() - t0)  # type: ignore[attr-defined]


def _pair_time(work: str, n: int, processes: int) -> float:
    """Mean wall time of ``processes`` forked processes doing the work at once [s]."""
    import multiprocessing as mp

    ctx = mp.get_context("fork")
    queue = ctx.Queue()
    start_at = time.time() + 0.3
    procs = [ctx.Process(target=_timed, args=(work, n, start_at, queue))
             for _ in range(processes)]
    for proc in procs:
        proc.start()
    times = [queue.get(timeout=600.0) for _ in procs]
    for proc in procs:
        proc.join()
    return sum(times) / len(times)


def _topology() -> tuple[float, float, float]:
    """(lscpu threads per core, /proc/cpuinfo siblings, cpu cores) (nan where unknown)."""
    threads = float("nan")
    try:
        out = subprocess.run(["lscpu"], capture_output=True, text=True, check=True).stdout
        for line in out.splitlines():
            if line.startswith("Thread(s) per core:"):
                threads = float(line.split(":")[1])
    except (OSError, subprocess.SubprocessError, ValueError):
        pass
    siblings = cores = float("nan")
    with open("/proc/cpuinfo") as f:
        for line in f:
            if line.startswith("siblings"):
                siblings = float(line.split(":")[1])
            elif line.startswith("cpu cores"):
                cores = float(line.split(":")[1])
    return threads, siblings, cores


def ceiling(table: ResultTable) -> None:
    threads, siblings, cores = _topology()
    table.row("lscpu threads per core", threads, "-", "-", None)
    table.row("/proc/cpuinfo siblings per package", siblings, "-", "-", None)
    table.row("/proc/cpuinfo cpu cores per package", cores, "-", "-", None)
    before = cpu_times()
    for work, n in (("python", 6_000_000), ("numpy", 40_000)):
        one = min(_pair_time(work, n, 1) for _ in range(2))
        two = min(_pair_time(work, n, 2) for _ in range(2))
        table.row(f"ceiling: {work} work, 1 process", one, "s", "-", None)
        table.row(f"ceiling: {work} work, each of 2 processes at once", two, "s", "-", None)
        table.row(f"ceiling: {work} work, speed per process, 2 vs 1", one / two, "-", "-",
                  None)
    table.row("steal share of /proc/stat over the ceiling runs", steal_share(before, cpu_times()),
              "-", "-", None)


def dask_overhead(table: ResultTable, info: dict[str, float]) -> None:
    cluster, client = _local_cluster()
    try:
        n_tasks = 400
        submit = client.submit  # type: ignore[attr-defined]
        client.gather([submit(run_batch, [], "v", "", pure=False) for _ in range(20)])  # type: ignore[attr-defined]
        start = time.perf_counter()
        futures = [submit(run_batch, [], "v", "", pure=False) for _ in range(n_tasks)]
        client.gather(futures)  # type: ignore[attr-defined]
        wall = time.perf_counter() - start
    finally:
        client.close()  # type: ignore[attr-defined]
        cluster.close()  # type: ignore[attr-defined]
    # two workers ran the empty tasks in parallel: the overhead per task per worker
    per_task = wall * 2 / n_tasks
    info["task_overhead_s"] = per_task
    table.row("Dask overhead per task (empty batch, per worker)", per_task * 1e3, "ms", "-",
              None)
    per_run = info.get("per_run_s")
    if per_run:
        amortising = math.ceil(per_task / (0.05 * per_run))
        table.row("cases per task for < 5 % task overhead", amortising, "cases", "-", None)


def _peak_rss_mb(args: list[str]) -> tuple[float, float]:
    """(peak RSS [MB], wall [s]) of one child process."""
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    start = time.perf_counter()
    code = ("import resource, subprocess, sys\n"
            f"r = subprocess.run({args!r}, capture_output=True)\n"
            "if r.returncode:\n    sys.stderr.write(r.stderr.decode()[-500:])\n"
            "print(resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss, r.returncode)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env,
                         check=True)
    wall = time.perf_counter() - start
    kb, rc = out.stdout.split()
    if rc != "0":
        msg = f"{args} failed: {out.stderr}"
        raise RuntimeError(msg)
    return int(kb) / 1024.0, wall


def _write_csv(path: Path, seconds: float) -> None:
    fs = 1000.0
    rng = np.random.default_rng(0)
    with path.open("w") as handle:
        handle.write("time_s,accel_m_per_s2\n")
        block = 600_000
        n = round(seconds * fs)
        for start in range(0, n, block):
            k = np.arange(start, min(start + block, n))
            t = k / fs
            a = np.sin(2 * np.pi * 5.4 * t) + 0.3 * rng.standard_normal(k.size)
            np.savetxt(handle, np.column_stack([t, a]), delimiter=",", fmt="%.6f")


def memory(table: ResultTable, long: bool) -> None:
    mreseat = [sys.executable, "-m", "mreseat"]
    lengths = [60.0, 600.0] + ([7200.0] if long else [])
    for controller in ("passive", "skyhook"):
        for seconds in lengths:
            peak, wall = _peak_rss_mb([*mreseat, "simulate", "--excitation", "bell412",
                                       "--controller", controller, "--duration", str(seconds),
                                       "--stream", "--json"])
            target = seconds >= 7200.0
            table.row(f"simulate --stream {controller}, {seconds:g} s: peak RSS", peak, "MB",
                      "< 200" if target else "-", peak < MEMORY_TARGET_MB if target else None)
            table.row(f"simulate --stream {controller}, {seconds:g} s: wall", wall, "s", "-",
                      None)
    with tempfile.TemporaryDirectory() as tmp:
        for seconds in lengths:
            path = Path(tmp) / f"floor_{seconds:g}.csv"
            _write_csv(path, seconds)
            peak, wall = _peak_rss_mb([*mreseat, "iso2631", "evaluate", str(path), "--stream",
                                       "--json"])
            target = seconds >= 7200.0
            table.row(f"iso2631 evaluate --stream CSV, {seconds:g} s: peak RSS", peak, "MB",
                      "< 200" if target else "-", peak < MEMORY_TARGET_MB if target else None)
            table.row(f"iso2631 evaluate --stream CSV, {seconds:g} s: wall", wall, "s", "-",
                      None)


def projection(table: ResultTable, info: dict[str, float]) -> None:
    per_run = info.get("per_run_s")
    overhead = info.get("task_overhead_s")
    if not per_run or not overhead:
        return
    runs, workers = 1_000_000, 100
    batch = max(1, math.ceil(overhead / (0.05 * per_run)))
    tasks = math.ceil(runs / batch)
    wall = (runs * per_run + tasks * overhead) / workers
    table.row(f"PROJECTION: 1e6 runs of 10 s on {workers} workers ({batch} cases/task)",
              wall / 3600.0, "h", "-", None)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--json", action="store_true")
    parser.add_argument("--only", choices=("throughput", "batched", "ceiling", "dask", "memory",
                                           "projection"))
    parser.add_argument("--long", action="store_true", help="also the 2-hour records")
    args = parser.parse_args()
    table = ResultTable()
    info: dict[str, float] = {}
    load = os.getloadavg()[0]
    table.row("load average at start (1 min)", load, "-", "-", None)
    before = cpu_times()
    if args.only in (None, "ceiling"):
        ceiling(table)
    if args.only in (None, "throughput", "projection"):
        throughput(table, info)
    if args.only in (None, "batched"):
        batched(table, info)
    if args.only in (None, "dask", "projection"):
        dask_overhead(table, info)
    if args.only in (None, "projection"):
        projection(table, info)
    if args.only in (None, "memory"):
        memory(table, args.long)
    resource.getrusage(resource.RUSAGE_SELF)
    table.row("steal share of /proc/stat over the whole run", steal_share(before, cpu_times()),
              "-", "-", None)
    table.row("load average at end (1 min)", os.getloadavg()[0], "-", "-", None)
    return table.report(as_json=args.json)


if __name__ == "__main__":
    sys.exit(main())
