"""A graph run's progress: the plant's progress file, the ETA, the bar, one real launch.

ROS-free parts on hand-set clocks: the document (:mod:`mreseat.plant_loop.progress`) written
and parsed, the plant loop's own progress through a lock-step run, the step rate and the
time left (:class:`mreseat.launcher.progress.StepRate`) against the closed form
``(steps - step) / rate`` for a piecewise-constant rate, the bar drawn on a terminal and
silent off one or under ``--json``; and one short lock-step launch whose summary says the
plant reached 100 % (and whose stderr, not a terminal, holds no bar).
"""

from __future__ import annotations

import io
import json
import os
import threading
import time
from pathlib import Path

import pytest
from _ros_harness import launch, ros_env
from test_plant_loop_run import Rig

from mreseat.launcher.description import LaunchDescription, NodeAction
from mreseat.launcher.progress import (
    PROGRESS_FILE,
    ProgressBar,
    ProgressMonitor,
    StepRate,
    format_eta,
    with_progress_file,
)
from mreseat.plant_loop.progress import (
    RECORD_BYTES,
    ProgressWriter,
    RunProgress,
    read_progress,
    write_progress,
)


class Terminal(io.StringIO):
    """A text stream that says it is a terminal (what tqdm's ``disable=None`` asks)."""

    def isatty(self) -> bool:
        return True


# ------------------------------------------------------------------ the document
def test_a_document_round_trips_as_one_fixed_width_record(tmp_path: Path) -> None:
    path = tmp_path / "p.json"
    assert read_progress(path) is None  # none yet
    writer = ProgressWriter(path)
    assert read_progress(path) is None  # created, nothing written yet
    first = RunProgress("running", 250, 1000, 0.25, 0.05)
    writer.write(first)
    assert read_progress(path) == first
    assert json.loads(path.read_text()) == {"state": "running", "step": 250, "steps": 1000,
                                            "sim_time_s": 0.25, "wall_s": 0.05}
    longest = RunProgress("finished", 8_640_000_000, 8_640_000_000, 86_399.999_999_9,
                          1e7 / 3)
    writer.write(longest)  # rewritten in place: no stale tail of the longer document
    assert path.stat().st_size == RECORD_BYTES
    assert read_progress(path) == RunProgress("finished", 8_640_000_000, 8_640_000_000,
                                              86_400.0, 3_333_333.333333)
    writer.write(RunProgress("finished", 1, 1, 0.001, 0.5))
    assert read_progress(path) == RunProgress("finished", 1, 1, 0.001, 0.5)
    writer.close()
    writer.write(first)  # closed: a no-op
    assert read_progress(path) == RunProgress("finished", 1, 1, 0.001, 0.5)
    assert first.fraction == 0.25
    assert RunProgress("running", 3, None, 0.003, 0.1).fraction is None


def test_a_reader_never_sees_a_mix_of_two_documents(tmp_path: Path) -> None:
    """A writer thread rewrites the record as fast as it can while this thread reads: every
    document read is one that was written (its fields agree), never half of each."""
    path = tmp_path / "p.json"
    writer = ProgressWriter(path)
    writer.write(RunProgress("running", 0, None, 0.0, 0.0))
    stop = threading.Event()

    def write() -> None:
        k = 0
        while not stop.is_set():
            k = (k * 7919 + 104_729) % 1_000_003  # digits change all over the record
            writer.write(RunProgress("running", k, None, k / 1000, k / 100))

    thread = threading.Thread(target=write)
    thread.start()
    reads = []
    try:
        deadline = time.monotonic() + 0.3
        while time.monotonic() < deadline:
            reads.append(read_progress(path))
    finally:
        stop.set()
        thread.join()
        writer.close()
    documents = [r for r in reads if r is not None]
    assert len(documents) > len(reads) / 2  # mostly read whole
    for doc in documents:
        assert (doc.sim_time_s, doc.wall_s) == (doc.step / 1000, doc.step / 100), doc


def test_a_read_that_overlapped_a_write_is_dropped(tmp_path: Path,
                                                  monkeypatch: pytest.MonkeyPatch) -> None:
    """Two reads that disagree (the record changed in between) give None, not either one;
    on Linux a single read of the record was never torn here (0 of 25 374 under the writer
    above), the second read guards where the kernel does not promise it."""
    import mreseat.plant_loop.progress as progress_module

    path = tmp_path / "p.json"
    write_progress(path, RunProgress("running", 5, 10, 0.005, 0.05))
    real_pread = os.pread
    calls = []

    def pread_then_write(fd: int, n: int, offset: int) -> bytes:
        data = real_pread(fd, n, offset)
        calls.append(data)
        if len(calls) == 1:  # a write lands between the two reads
            write_progress(path, RunProgress("running", 6, 10, 0.006, 0.06))
        return data

    monkeypatch.setattr(progress_module.os, "pread", pread_then_write)
    assert read_progress(path) is None
    assert len(calls) == 2
    assert read_progress(path) == RunProgress("running", 6, 10, 0.006, 0.06)  # next poll


def test_a_malformed_document_reads_as_none_and_names_what_is_wrong(tmp_path: Path) -> None:
    path = tmp_path / "p.json"
    for text in ("", "{", "[1, 2]", '{"state": "running"}',
                 '{"state": "dancing", "step": 1, "steps": 2, "sim_time_s": 0, "wall_s": 0}'):
        path.write_text(text)
        assert read_progress(path) is None, text
    with pytest.raises(ValueError, match="lacks 'step', 'steps', 'sim_time_s', 'wall_s'"):
        RunProgress.from_json('{"state": "running"}')
    with pytest.raises(ValueError, match="'dancing' is unknown"):
        RunProgress("dancing", 0, 1, 0.0, 0.0)


def test_the_plant_loop_reports_its_progress_through_a_lockstep_run() -> None:
    """Waiting, then running with the steps taken of duration_s * rate_hz and the wall time
    since the start on the loop's clock, then finished at 100 %."""
    rig = Rig(duration_s=4 / 1024)  # 4 steps at 1024 Hz
    assert rig.loop.progress() == RunProgress("waiting", 0, 4, 0.0, 0.0)
    rig.floor([0, 1, 2, 3, 4])
    rig.start()  # step 0 published, its reply awaited
    t0 = rig.loop.pacer.t0_s
    rig.clock.t_s += 0.5
    rig.loop.current(0.0)  # step 1
    assert rig.loop.progress() == RunProgress("running", 2, 4, 2 / 1024, rig.clock.t_s - t0)
    rig.loop.current(0.0)
    rig.loop.current(0.0)
    assert rig.loop.progress().state == "running"
    rig.loop.current(0.0)  # the reply to the last state: the run ends
    end = rig.loop.progress()
    assert (end.state, end.step, end.steps, end.fraction) == ("finished", 4, 4, 1.0)


def test_a_stopped_or_failed_run_says_so_and_an_open_run_learns_its_end() -> None:
    rig = Rig()  # duration_s 0: until the floor record ends
    rig.floor([0, 1, 2])
    rig.start()
    assert rig.loop.progress().steps is None  # the end marker has not come
    assert rig.loop.floor.mark_end(round(2 * 1e9 / 1024))
    assert rig.loop.progress().steps == 3
    rig.loop.stop("signal SIGINT")
    assert rig.loop.progress().state == "stopped"
    rig = Rig(command_timeout_s=0.5)
    rig.floor([0, 1])
    rig.start()
    rig.loop.current(0.0)
    rig.wait(0.6)  # no reply to step 1: the coil driver is silent
    assert rig.loop.error
    assert rig.loop.progress().state == "failed"


# ------------------------------------------------------------------ the time left
def test_the_time_left_is_the_steps_left_over_the_measured_rate() -> None:
    rate = StepRate(window_s=2.0, min_span_s=0.5)
    rate.add(0, 0.0)
    assert rate.steps_per_s() is None  # one sample
    rate.add(400, 0.25)
    assert rate.eta_s(400, 10_000) is None  # spans 0.25 s < 0.5 s
    for k in range(2, 9):  # 1600 steps/s for 2 s (a 4 Hz file)
        rate.add(400 * k, 0.25 * k)
    assert rate.steps_per_s() == pytest.approx(1600.0)
    assert rate.eta_s(3200, 10_000) == pytest.approx((10_000 - 3200) / 1600)
    # the graph slows to 400 steps/s: after one window the rate is the new one alone
    step, t = 3200, 2.0
    for _ in range(8):
        step, t = step + 100, t + 0.25
        rate.add(step, t)
    assert rate.steps_per_s() == pytest.approx(400.0)
    assert rate.eta_s(step, 10_000) == pytest.approx((10_000 - step) / 400)
    assert rate.eta_s(10_000, 10_000) == 0.0
    assert rate.eta_s(step, None) is None  # no total: no ETA
    rate.add(step, t + 1.0)  # stalled: nothing moved over the window's end
    for _ in range(8):
        t += 0.25
        rate.add(step, t + 1.0)
    assert rate.steps_per_s() == 0.0
    assert rate.eta_s(step, 10_000) is None
    rate.add(10, 0.1)  # a new run (its clock went back): a fresh window
    assert rate.steps_per_s() is None
    with pytest.raises(ValueError, match="window_s"):
        StepRate(window_s=0.1, min_span_s=0.5)


def test_format_eta() -> None:
    assert [format_eta(s) for s in (None, 0.0, 4.4, 65.0, 3723.0)] == [
        "?", "00:00", "00:04", "01:05", "1:02:03"]


# ------------------------------------------------------------------ the bar
def _feed(bar: ProgressBar, steps: int | None = 10_000) -> None:
    """2 s of a run at 2000 steps/s (1 kHz steps: 2x real time), read at 4 Hz."""
    bar.update(RunProgress("waiting", 0, steps, 0.0, 0.0))
    for k in range(1, 9):
        bar.update(RunProgress("running", 500 * k, steps, 0.5 * k, 0.25 * k))


def test_the_bar_shows_steps_speed_and_time_left_on_a_terminal() -> None:
    out = Terminal()
    bar = ProgressBar(None, out, show_after_s=0.0, redraw_s=0.0)
    _feed(bar)
    text = out.getvalue()
    # 6000 steps left at 2000 steps/s (the plant's clock): 3 s
    assert "4000/10000 steps" in text
    assert "sim 4.0 s, 2.0x real time, ETA 00:03" in text
    assert "40%" in text
    bar.update(RunProgress("finished", 10_000, 10_000, 10.0, 5.0))
    assert out.getvalue().endswith("\r")  # cleared (leave=False)
    out = Terminal()
    _feed(ProgressBar(None, out, show_after_s=0.0, redraw_s=0.0), steps=None)  # no total: no ETA
    assert "4000 steps" in out.getvalue()
    assert "ETA ?" in out.getvalue()
    assert "%" not in out.getvalue()


@pytest.mark.parametrize(("enabled", "stream", "show_after_s"), [
    (None, io.StringIO(), 0.0),  # not a terminal
    (False, Terminal(), 0.0),  # --json
    (None, Terminal(), 60.0),  # a terminal, but the run is shorter than the delay
], ids=["not-a-tty", "json", "short-run"])
def test_the_bar_is_silent(enabled: bool | None, stream: io.StringIO,
                           show_after_s: float) -> None:
    bar = ProgressBar(enabled, stream, show_after_s=show_after_s, redraw_s=0.0)
    _feed(bar)
    bar.update(RunProgress("finished", 10_000, 10_000, 10.0, 5.0))
    assert stream.getvalue() == ""


def test_the_monitor_reads_the_file_as_the_plant_rewrites_it(tmp_path: Path) -> None:
    path = tmp_path / PROGRESS_FILE
    seen: list[RunProgress] = []

    class Recording(ProgressBar):
        def update(self, progress: RunProgress) -> None:
            seen.append(progress)
            super().update(progress)

    written = [RunProgress("running", k, 50, k / 1000, k / 100) for k in range(0, 50, 10)]
    done = threading.Event()
    with ProgressMonitor(path, Recording(False), period_s=0.01) as monitor:
        for progress in written:
            write_progress(path, progress)
            while progress not in seen and not done.wait(0.005):
                pass
        write_progress(path, RunProgress("finished", 50, 50, 0.05, 0.5))
    assert seen == [*written, RunProgress("finished", 50, 50, 0.05, 0.5)]  # each once
    assert monitor.last == RunProgress("finished", 50, 50, 0.05, 0.5)  # the read at the end


def test_the_launcher_gives_the_plant_its_progress_file(tmp_path: Path) -> None:
    def node(executable: str, *blocks: dict[str, object]) -> NodeAction:
        return NodeAction("mreseat", executable, executable, "", tuple(blocks), (), (), (),
                          executable == "plant")

    plant = node("plant", {"rate_hz": 1000.0})
    description = LaunchDescription((node("excitation"), plant))
    changed, path = with_progress_file(description, tmp_path)
    assert path == tmp_path / PROGRESS_FILE
    assert changed.actions[0] == description.actions[0]
    assert changed.actions[1].parameters == ({"progress_path": str(path)}, {"rate_hz": 1000.0})
    own = LaunchDescription((node("plant", {"progress_path": "/tmp/mine.json"}),))
    assert with_progress_file(own, tmp_path) == (own, Path("/tmp/mine.json"))  # kept
    none = LaunchDescription((node("excitation"),))
    assert with_progress_file(none, tmp_path) == (none, None)


# ------------------------------------------------------------------ one real launch
@pytest.mark.ros
def test_a_lockstep_launch_reaches_100_percent_and_json_has_no_bar(tmp_path: Path) -> None:
    summary, err = launch("scenario.launch.yaml", {
        "controller": "passive", "duration_s": 1, "record": "false"}, ros_env(),
        single_process=True, timeout_s=60.0)
    assert summary["returncode"] == 0, err[-3000:]
    progress = summary["progress"]
    assert progress["state"] == "finished", progress
    assert progress["step"] == progress["steps"] == 1000  # duration_s * rate_hz
    assert progress["sim_time_s"] == pytest.approx(1.0)
    assert 0.0 < progress["wall_s"] < 60.0
    assert "graph run" not in err  # --json, stderr a pipe: no bar
    assert "ETA" not in err


def test_the_demo_follows_its_child_launch_through_the_progress_file() -> None:
    """``mreseat demo`` runs its graphs as ``mreseat launch --json`` children: the child's
    plant writes where ``MRESEAT_LAUNCH_PROGRESS_PATH`` says (here a stand-in child writes
    as the plant does) and the demo's bar gets each document, the last one included."""
    import sys

    from mreseat.launcher.demo import _run_watched

    code = ("import json, os, time\n"  # the documented record, written as the plant does
            "fd = os.open(os.environ['MRESEAT_LAUNCH_PROGRESS_PATH'], os.O_WRONLY | os.O_CREAT)\n"
            "def write(state, k):\n"
            "    doc = json.dumps({'state': state, 'step': k, 'steps': 1000,\n"
            "                      'sim_time_s': k / 1000, 'wall_s': k / 4000})\n"
            f"    os.pwrite(fd, doc.encode().ljust({RECORD_BYTES - 1}) + b'\\n', 0)\n"
            "for k in (0, 500):\n"
            "    write('running', k)\n"
            "    time.sleep(0.35)\n"
            "write('finished', 1000)\n"
            "print('{\"returncode\": 0}')\n")
    seen: list[RunProgress] = []
    proc = _run_watched([sys.executable, "-c", code], dict(os.environ), 30.0, seen.append)
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.strip() == '{"returncode": 0}'
    steps = [p.step for p in seen]
    assert steps == sorted(set(steps))  # each document once, in order (4 Hz polls)
    assert 500 in steps  # a running document, read while the child ran
    assert (seen[-1].state, seen[-1].step) == ("finished", 1000)  # the read at the end
