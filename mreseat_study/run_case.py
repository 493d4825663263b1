"""One case run into one row of the results table; a batch of cases into a list of rows.

A case that raises is run once more (a transient fault: a killed pool, memory); a second
failure gives a *failed row*: every input, ``status = "failed"``, the error, no metrics.
:func:`run_batch` is the task that every executor (one process, the process pool, Dask)
runs, so a row depends only on its case, not on where it ran; the cases of a task that can
run together run on the vectorised batch engine (:mod:`mreseat_study.batched`).
"""

from __future__ import annotations

import json
import math
import time
from collections.abc import Sequence

import numpy as np

from mreseat_iso2631.streaming import StreamingEvaluator
from mreseat_plant.simulation.results import SimulationResult
from mreseat_plant.simulation.run import simulate
from mreseat_study.batched import MIN_GROUP_CASES, run_groups
from mreseat_study.build import build_inputs
from mreseat_study.cases import Case

__all__ = ["METRIC_COLUMNS", "batched_row", "failed_rows", "row_metrics", "run_batch", "run_case"]

METRIC_COLUMNS = ("head_aw_m_s2", "head_mtvv_m_s2", "head_vdv_m_s175", "head_crest_factor",
                  "head_rms_m_s2", "head_peak_m_s2", "mre_strain_peak", "mean_current_a",
                  "current_sq_mean_a2", "coil_energy_per_ohm_j_per_ohm")
"""The float metrics of a row (plus ``comfort``, a label)."""

STREAM_CHUNK = 65_536
"""Samples per chunk of the streaming ISO 2631 evaluation."""


def row_metrics(result: SimulationResult, discard_s: float = 0.0) -> dict[str, object]:
    """The ISO 2631 head metrics (streamed), MRE strain peak, current and coil energy of a run.

    ``coil_energy_per_ohm_j_per_ohm`` is ``int I^2 dt`` over the kept steps [A^2 s = J/ohm]:
    the coil's I^2 R energy for a 1 ohm coil (the isolator files give no coil resistance;
    multiply by R).
    """
    fs = result.fs_hz
    evaluator = StreamingEvaluator(fs, "Wk", discard_s=discard_s)
    head = result.head_accel_m_per_s2
    for start in range(0, head.size, STREAM_CHUNK):
        evaluator.update(head[start:start + STREAM_CHUNK])
    iso = evaluator.result()
    first = round(discard_s * fs)
    h = head[first:]
    coil = result.coil_current_a[max(first, 1):]
    return {
        "head_aw_m_s2": iso.aw_m_s2,
        "head_mtvv_m_s2": iso.mtvv_m_s2,
        "head_vdv_m_s175": iso.vdv_m_s175,
        "head_crest_factor": iso.crest_factor,
        "comfort": iso.comfort,
        "head_rms_m_s2": float(np.sqrt(np.mean(h * h))),
        "head_peak_m_s2": float(np.max(np.abs(h))),
        "mre_strain_peak": float(np.max(result.mre_strain[first:])),
        "mean_current_a": float(np.mean(coil)),
        "current_sq_mean_a2": float(np.mean(coil * coil)),
        "coil_energy_per_ohm_j_per_ohm": float(np.sum(coil * coil) / fs),
    }


def _metrics(case: Case, result: SimulationResult, controller_name: str) -> dict[str, object]:
    metrics = row_metrics(result, float(case.values.get("discard_s") or 0.0))  # type: ignore[arg-type]
    metrics["controller_name"] = controller_name
    metrics["engine"] = result.engine
    return metrics


def _attempt(case: Case) -> dict[str, object]:
    inputs = build_inputs(case.values, case.controller_options)
    result = simulate(inputs.excitation, inputs.controller, inputs.config, plant=inputs.plant)
    return _metrics(case, result, inputs.controller.name)


def _base_row(case: Case, code_version: str, study_sha256: str) -> dict[str, object]:
    row: dict[str, object] = {"case_index": case.index, "case_id": case.case_id}
    row.update(case.values)
    row["controller_options"] = json.dumps(case.controller_options, sort_keys=True)
    row["input_sha256"] = case.input_sha256
    row["study_sha256"] = study_sha256
    row["code_version"] = code_version
    return row


def run_case(case: Case, code_version: str, study_sha256: str = "") -> dict[str, object]:
    """The row of one case (retried once; a failed row after a second error)."""
    row = _base_row(case, code_version, study_sha256)
    error = ""
    start = time.perf_counter()
    for attempt in (1, 2):
        start = time.perf_counter()
        try:
            row.update(_attempt(case))
        except Exception as err:  # a run's failure becomes a row, never the study's end
            error = f"{type(err).__name__}: {err}"
            continue
        row.update(status="ok", error="", attempts=attempt,
                   run_time_s=time.perf_counter() - start)
        return row
    row.update({name: math.nan for name in METRIC_COLUMNS})
    row.update(status="failed", error=error, attempts=2, comfort="", controller_name="",
               engine="", run_time_s=time.perf_counter() - start)
    return row


def batched_row(case: Case, result: SimulationResult, code_version: str,
                study_sha256: str = "") -> dict[str, object]:
    """The row of a case run on the batch engine (``run_time_s`` is set by the caller)."""
    row = _base_row(case, code_version, study_sha256)
    row.update(_metrics(case, result, result.controller))
    row.update(status="ok", error="", attempts=1)
    return row


def run_batch(cases: Sequence[Case], code_version: str, study_sha256: str = "", *,
              batched: bool = True, min_group: int = MIN_GROUP_CASES) -> list[dict[str, object]]:
    """The rows of a batch of cases (one executor task), in ``case_index`` order.

    ``batched``: the cases that can run together run on the vectorised batch engine
    (:mod:`mreseat_study.batched`; the same rows bit for bit outside ``run_time_s``), the
    rest one at a time; False: every case one at a time. ``min_group``: the fewest cases
    run together (:data:`~mreseat_study.batched.MIN_GROUP_CASES`).
    """
    if not batched:
        return [run_case(case, code_version, study_sha256) for case in cases]
    return run_groups(
        cases, row_of=lambda case, result: batched_row(case, result, code_version, study_sha256),
        single=lambda case: run_case(case, code_version, study_sha256), min_group=min_group)


def failed_rows(cases: Sequence[Case], code_version: str, study_sha256: str,
                error: str) -> list[dict[str, object]]:
    """Failed rows for a batch whose task itself failed twice (a dead worker)."""
    rows = []
    for case in cases:
        row = _base_row(case, code_version, study_sha256)
        row.update({name: math.nan for name in METRIC_COLUMNS})
        row.update(status="failed", error=error, attempts=2, comfort="", controller_name="",
                   engine="", run_time_s=math.nan)
        rows.append(row)
    return rows

