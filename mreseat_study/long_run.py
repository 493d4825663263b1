"""One run of a case at memory flat in its length (``mreseat simulate --stream``).

The floor comes in chunks (:mod:`mreseat_plant.excitation.chunks`): the Bell-412 harmonics are
generated chunk by chunk in closed form; any other excitation, and every controller that tunes
itself on the whole record (best constant, offline bound), needs the record in memory, which is
then only cut into chunks. The plant runs the step engine's recursion chunk by chunk
(:func:`~mreseat_plant.simulation.chunked.simulate_chunked`) and the metrics are streamed
(:class:`~mreseat_plant.simulation.stream_metrics.StreamingRunMetrics`).
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from dataclasses import dataclass

from mreseat_control.registry import controller_options
from mreseat_plant.excitation.chunks import DEFAULT_CHUNK_SAMPLES, bell412_chunks, slice_chunks
from mreseat_plant.excitation.profiles import FloorExcitation
from mreseat_plant.simulation.chunked import simulate_chunked
from mreseat_plant.simulation.config import SimulationConfig
from mreseat_plant.simulation.metrics import RunMetrics
from mreseat_plant.simulation.stream_metrics import StreamingRunMetrics
from mreseat_study.build import build_controller, build_excitation, build_plant

__all__ = ["StreamedRun", "run_streamed"]

STREAM_SAMPLES = 1_800_000
"""``mreseat simulate`` streams on its own from this many samples (30 min at 1 kHz, about
1 GB of time histories in memory) unless ``--csv`` asks for the histories."""


@dataclass(frozen=True)
class StreamedRun:
    """What :func:`run_streamed` returns."""

    metrics: RunMetrics
    n_samples: int
    controller_name: str
    floor: str
    """``"chunked"`` (generated chunk by chunk) or ``"in memory"`` (a record cut in chunks)."""


def run_streamed(values: Mapping[str, object], controller: str,
                 options: Mapping[str, object], config: SimulationConfig, *,
                 discard_s: float = 0.0, chunk_samples: int = DEFAULT_CHUNK_SAMPLES,
                 progress: bool = False) -> StreamedRun:
    """Run one case in chunks and return its streamed metrics."""
    fs = float(values.get("fs_hz", 1000.0))  # type: ignore[arg-type]
    duration = float(values.get("duration_s", 10.0))  # type: ignore[arg-type]
    plant = build_plant(values, config)
    tunes = "excitation" in controller_options(controller)
    chunks: Iterable[FloorExcitation]
    if values.get("excitation") == "bell412" and not tunes:
        chunks = bell412_chunks(duration, fs, chunk_samples=chunk_samples,
                                rotor_speed_scale=float(values.get("rotor_speed_scale") or 1.0),  # type: ignore[arg-type]
                                amplitude_scale=float(values.get("amplitude_scale", 1.0)))  # type: ignore[arg-type]
        made = build_controller(controller, options, None, config, plant,  # type: ignore[arg-type]
                                values=values)
        floor = "chunked"
    else:
        excitation = build_excitation(values)
        made = build_controller(controller, options, excitation, config, plant,
                                values=values)
        chunks = slice_chunks(excitation, chunk_samples=chunk_samples)
        floor = "in memory"
    metrics = StreamingRunMetrics(fs, discard_s=discard_s)
    n = simulate_chunked(chunks, made, config, plant=plant, on_chunk=metrics.update,
                         total_samples=round(duration * fs), progress=progress)
    return StreamedRun(metrics.result(), n, made.name, floor)
