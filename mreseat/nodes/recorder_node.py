"""Recorder node: every topic of the graph, serialized as received, into a rosbag2 MCAP bag.

The bag is a rosbag2 directory (``metadata.yaml`` + one ``.mcap`` file, bag version 8 as
written by Jazzy's rosbag2) produced by :class:`rosbags.rosbag2.Writer` with
``StoragePlugin.MCAP`` and the message definitions of the Jazzy typestore embedded, so
``rosbags``, the ``mcap`` CLI, Foxglove, PlotJuggler and ``ros2 bag play`` read it.

Subscriptions are *raw* (``raw=True``): the CDR bytes DDS delivered are written untouched, no
deserialization. The log time (``log_time=stamp``, default) is the message's own header stamp
(read from the CDR bytes) or, for header-less types such as ``std_msgs/Float64``, the latest
stamp seen on any topic: in lock-step mode that is the simulated time of the step, so a bag is
deterministic and ``ros2 bag play --clock`` replays it in simulated time. ``log_time=wall``
uses the reception wall time, like ``ros2 bag record``.

The records go into the writer's open MCAP chunk directly
(:func:`mreseat.recording.mcap_append.bag_appender`: the same bag bytes as
``Writer.write``) with the rosbags version that was checked, else through ``Writer.write``;
``/diagnostics`` (``recorder_path``) and the launcher's run summary say which.

Crash safety: the open chunk is closed and the file flushed to the OS every
``chunk_period_s`` (default 0.1 s of wall time; also at 1 MiB as before), on both write
paths, so a SIGKILLed recorder leaves a bag whose complete chunks (schemas and channels
included: they travel in the first chunk) ``mreseat bag recover`` salvages; what is lost is
the open chunk, at most ``chunk_period_s`` plus the deferral of a busy loop (<= 0.05 s).

The run's first commands are in the bag: the recorder subscribes to ``suspension/state``
only once the writers of ``coil/current_cmd`` and ``coil/current`` (as remapped) have matched
its readers (``states_after_writers``), and the plant starts a run only when the recorder reads
its states. DDS matches each pair of participants on its own, so a recorder that had matched
the plant but not yet the controller missed the first commands of a CI run.

Bad input is never fatal: a message whose stamp cannot be a log time (negative, nanosec
>= 1e9, more than a day ahead of the wall clock) or whose bytes are too short to hold one is
recorded as received with the latest usable stamp as its log time
(:class:`mreseat.recording.log_time.LogClock`), counted (``bad_stamps`` and
``bad_messages`` in ``/diagnostics``, which then says WARN) and logged (throttled).
"""

from __future__ import annotations

import contextlib
import datetime as _dt
import shutil
import time
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from rclpy.qos import HistoryPolicy, QoSProfile

from mreseat.recording.command_tally import CommandTally
from mreseat.recording.log_time import LogClock
from mreseat.recording.mcap_append import bag_appender
from mreseat.recording.stamps import stamp_offset
from mreseat.recording.step_gaps import StepGaps
from mreseat.runtime.graph_node import GraphNode
from mreseat.runtime.parameters import declare_parameters, param
from mreseat.runtime.spin import run_node
from mreseat_core.errors import BagError, ParameterError
from mreseat_msgs_py.conversions import message_class
from mreseat_msgs_py.qos import qos_profile
from mreseat_msgs_py.topics import (
    COIL_CURRENT,
    COIL_CURRENT_CMD,
    DIAGNOSTICS,
    SUSPENSION_STATE,
    TOPICS,
)
from mreseat_msgs_py.wire import is_end_of_run_cdr

__all__ = ["RecorderNode", "RecorderParameters", "create_node", "main"]

LOG_TIMES = ("stamp", "wall")

WRITERS_CHECK_PERIOD_S = 0.005
"""How often the deferred state subscription checks for its writers [s, wall clock]."""


@dataclass(frozen=True, slots=True)
class RecorderParameters:
    """Parameters of the recorder node (ROS parameters of the same names)."""

    output_dir: str = param("bags", "Directory that receives the bag directory")
    bag_name: str = param(
        "", "Bag directory name; '' = mreseat_<UTC date>_<time>. Must not exist yet"
    )
    topics: tuple[str, ...] = param(
        (), "Topics to record (resolved in the node's namespace); empty = every contract topic"
    )
    discover_period_s: float = param(
        0.0,
        "Also record any other topic that appears, checking every this many seconds (0 = off)",
        low=0.0,
        high=60.0,
    )
    states_after_writers: bool = param(
        True,
        "Subscribe to suspension/state only once the writers of coil/current_cmd and "
        "coil/current (as remapped) are matched: the plant starts a run only when the "
        "recorder reads its states, so no run starts whose first commands the bag would miss",
    )
    log_time: str = param(
        "stamp",
        "Bag log time: stamp (header stamp; latest stamp seen for header-less types) or wall",
    )
    diagnostics_period_s: float = param(
        1.0, "Wall-clock period of /diagnostics [s] (0 = off)", low=0.0, high=60.0
    )
    rate_hz: float = param(
        1000.0, "The plant's step rate [Hz]: lost suspension/state messages are counted from "
        "the gaps in their step stamps", low=1.0, high=100000.0,
    )
    chunk_period_s: float = param(
        0.1,
        "Close the open MCAP chunk and flush the file at least this often [s, wall clock]: "
        "the most a SIGKILL loses (0 = only at 1 MiB)",
        low=0.0,
        high=60.0,
    )

    def __post_init__(self) -> None:
        if self.log_time not in LOG_TIMES:
            msg = f"log_time={self.log_time!r} is invalid; expected one of {LOG_TIMES}"
            raise ParameterError(msg)
        if not self.output_dir:
            msg = "output_dir='' is invalid; expected a directory path"
            raise ParameterError(msg)
        if "/" in self.bag_name:
            msg = f"bag_name={self.bag_name!r} is invalid; expected a plain directory name"
            raise ParameterError(msg)


class RecorderNode(GraphNode):
    """Records the graph into ``<output_dir>/<bag_name>`` (see module docstring)."""

    def __init__(self, **kwargs: Any) -> None:
        super().__init__("recorder", **kwargs)
        from rosbags.rosbag2 import StoragePlugin, Writer
        from rosbags.typesys import Stores, get_typestore

        self.params = declare_parameters(self, RecorderParameters)
        name = self.params.bag_name or _dt.datetime.now(_dt.UTC).strftime(
            "mreseat_%Y%m%d_%H%M%S"
        )
        self.bag_path = Path(self.params.output_dir) / name
        output = self.bag_path.parent
        if output.exists() and not output.is_dir():
            msg = (f"output_dir={str(output)!r} is a file; expected the directory that "
                   "receives the bag directory (bag_dir:=<folder>)")
            raise ParameterError(msg)
        if (output / "metadata.yaml").is_file():
            msg = (f"output_dir={str(output)!r} is a bag itself; expected the folder that "
                   f"receives bags, e.g. bag_dir:={str(output.parent)!r}")
            raise ParameterError(msg)
        if self.bag_path.exists():
            msg = f"bag {str(self.bag_path)!r} already exists; choose another bag_name"
            raise ParameterError(msg)
        try:
            self.bag_path.parent.mkdir(parents=True, exist_ok=True)
        except OSError as err:  # e.g. output_dir:=/proc/x (issue 12: a traceback)
            msg = (f"output_dir={self.params.output_dir!r} cannot be created ({err.strerror}); "
                   "expected a writable directory")
            raise ParameterError(msg) from err
        self._typestore = get_typestore(Stores.ROS2_JAZZY)
        self._writer = Writer(self.bag_path, version=8, storage_plugin=StoragePlugin.MCAP)
        try:
            self._writer.open()
        except Exception as err:
            msg = f"cannot create bag {str(self.bag_path)!r}: {err}"
            raise BagError(msg) from err
        appender = bag_appender(self._writer)
        self._bag_write = appender.write
        self._bag_flush = appender.flush
        self.record_path("recorder", appender.path, appender.fallback_reason)
        self._open = True
        self.write_error = ""
        """Why the bag could no longer be written (``""`` while it can)."""
        self.drain_problem = ""
        """Set when the drain after the run was cut at its bound with messages still
        arriving (``""`` otherwise)."""
        # the states' step stamps (log_time: stamp) tell how many never arrived
        self._state_topic = self.resolve_topic_name(SUSPENSION_STATE.name)
        self._state_gaps = StepGaps(self.params.rate_hz)
        # one command per state (the contract): the commands missing are counted against them
        self._command_topic = self.resolve_topic_name(COIL_CURRENT_CMD.name)
        self._commands = CommandTally()
        self._log_clock = LogClock()
        self.chunks_closed = 0
        self._subs: dict[str, Any] = {}
        self._conns: dict[str, Any] = {}
        self.counts: dict[str, int] = {}
        self._deferred: dict[str, Any] = {}
        names = self.params.topics or tuple(s.name for s in TOPICS.values() if s.recorded)
        resolved_names = {self.resolve_topic_name(name) for name in names}
        writers = [self.resolve_topic_name(spec.name) for spec in (COIL_CURRENT_CMD, COIL_CURRENT)]
        self._writers_first = (
            [topic for topic in writers if topic in resolved_names]
            if self.params.states_after_writers and self._state_topic in resolved_names
            else [])
        for topic_name in names:
            spec = TOPICS.get(topic_name.lstrip("/")) or TOPICS.get(topic_name)
            if spec is None:
                msg = f"topic {topic_name!r} is not in the contract; its type is unknown"
                raise ParameterError(msg)
            self._record(
                topic_name, spec.msg_type, qos_profile(spec, keep_all=True),
                sim_stamped=spec.name != DIAGNOSTICS.name,
                defer=bool(self._writers_first) and spec.name == SUSPENSION_STATE.name,
            )
        if self._deferred:
            self._gate_timer = self.create_timer(WRITERS_CHECK_PERIOD_S, self._open_gate)
            self.get_logger().info(
                f"reading {self._state_topic} once writers of "
                f"{' and '.join(self._writers_first)} are matched (states_after_writers)")
        if self.params.discover_period_s > 0.0:
            self.create_timer(self.params.discover_period_s, self._discover)
        if self.params.chunk_period_s > 0.0:
            from rclpy.clock import Clock
            from rclpy.clock_type import ClockType

            self.create_timer(self.params.chunk_period_s, lambda: self.defer(self.flush),
                              clock=Clock(clock_type=ClockType.STEADY_TIME))
        self.start_diagnostics(self.params.diagnostics_period_s)
        self.get_logger().info(f"recording {len(self._subs)} topics into {self.bag_path}")

    def _record(
        self, topic_name: str, msg_type: str, qos: QoSProfile, *, sim_stamped: bool = False,
        defer: bool = False,
    ) -> None:
        """Add the bag's connection of ``topic_name`` and subscribe (``defer``: the
        subscription waits for :meth:`_open_gate`)."""
        resolved = self.resolve_topic_name(topic_name)
        if resolved in self._subs:
            return
        conn = self._writer.add_connection(
            resolved, msg_type, typestore=self._typestore, serialization_format="cdr"
        )
        self._conns[resolved] = conn
        self.counts[resolved] = 0
        # Only the graph's simulated-time topics stamp in simulated time; /diagnostics and
        # foreign topics are stamped by their node's (wall) clock, so they get the latest
        # simulated stamp instead, which keeps the bag on one time base.
        offset = (
            stamp_offset(msg_type, self._typestore)
            if self.params.log_time == "stamp" and sim_stamped else None
        )

        def callback(data: bytes, topic: str = resolved, offset: int | None = offset,
                     graph: bool = sim_stamped) -> None:
            self._write(topic, data, offset, graph)

        def subscribe() -> Any:
            return self.create_subscription(
                message_class(msg_type), topic_name, callback, qos, raw=True)

        if defer:
            self._subs[resolved] = None
            self._deferred[resolved] = subscribe
        else:
            self._subs[resolved] = subscribe()

    def _open_gate(self) -> None:
        """Subscribe to the states once every writer in :attr:`_writers_first` is matched
        (the controller's commands, the coil driver's current): the plant waits for this
        reader, so its run starts only when the bag can hold every command and current."""
        if any(self._subs[topic].get_publisher_count() < 1 for topic in self._writers_first):
            return
        self._gate_timer.cancel()
        for topic, subscribe in self._deferred.items():
            self._subs[topic] = subscribe()
        self._deferred.clear()
        self.get_logger().info(
            f"writers of {', '.join(self._writers_first)} matched: reading {self._state_topic}")

    def _write(self, topic: str, data: bytes, offset: int | None, graph: bool) -> None:
        if not self._open:
            return
        if graph:
            # graph traffic (not the periodic /diagnostics) decides when a drain is complete
            self.last_receive_s = time.monotonic()
        if self.params.log_time == "wall":
            log_ns = time.time_ns()
        else:
            bad = self._log_clock.bad_stamps
            log_ns = self._log_clock.from_bytes(data, offset)
            if self._log_clock.bad_stamps != bad:
                # recorded all the same (the bytes as received), with the fallback log time
                self.bad_message(topic, ValueError(
                    f"{self._log_clock.last_problem}; recorded at log time {log_ns} ns"))
        try:
            self._bag_write(self._conns[topic], log_ns, data)
        except OSError as err:  # a full chunk is written to the file here
            self._write_failed(err)
            return
        self.counts[topic] += 1
        if topic == self._command_topic:
            self._commands.command()
        elif topic == self._state_topic and offset is not None:
            lost = self._state_gaps.feed(log_ns)
            if is_end_of_run_cdr(data):
                self._commands.end()
            else:
                self._commands.state(lost)
            if lost:
                self.get_logger().warning(
                    f"{lost} message(s) lost on {topic!r} before the state stamped "
                    f"{log_ns * 1e-9:.3f} s ({self._state_gaps.lost} so far)",
                    throttle_duration_sec=1.0)

    def flush(self) -> None:
        """Close the open chunk (if it holds a message) and flush the bag file to the OS."""
        try:
            if self._open and self._bag_flush():
                self.chunks_closed += 1
        except OSError as err:
            self._write_failed(err)

    def _write_failed(self, err: OSError) -> None:
        """The bag cannot be written (a full disk, a lost drive): stop writing, keep what is
        on disk (its complete chunks: ``mreseat bag recover``), report ERROR and end the
        node with status 1, so the launcher stops the graph (actuation first)."""
        if self.write_error:
            return
        self._open = False
        self.write_error = (f"cannot write {str(self.bag_path)!r}: {err.strerror or err} "
                            f"after {sum(self.counts.values())} messages; recording stopped "
                            f"(recover what is on disk: mreseat bag recover '{self.bag_path}')")
        self.get_logger().error(self.write_error)
        self.publish_diagnostics()
        with contextlib.suppress(OSError, ValueError):  # nothing more can be written
            self._writer.storage.bio.close()  # type: ignore[union-attr]
        if not self.done.done():
            self.done.set_result(False)

    @property
    def failed(self) -> str:
        """Why recording failed (``""`` if it did not): the exit status and the
        single-process launcher's verdict."""
        return self.write_error

    def diagnostic_status(self) -> tuple[str, str]:
        """ERROR once the bag could not be written; else the base class's level."""
        if self.write_error:
            return "error", self.write_error
        gaps = self._state_gaps
        problems = []
        if gaps.lost:
            problems.append(f"{gaps.lost} message(s) lost on {self._state_topic} in "
                            f"{gaps.gaps} gap(s), the longest {gaps.largest_gap_steps} steps")
        if self.drain_problem:
            problems.append(self.drain_problem)
        if self._commands.missing:
            problems.append(f"{self._commands.missing} command(s) missing on "
                            f"{self._command_topic} ({self._commands.commands} for "
                            f"{self._commands.steps} states: lost or never sent)")
        if problems:
            return "warn", "; ".join(problems)
        return super().diagnostic_status()

    def _discover(self) -> None:
        for name, types in self.get_topic_names_and_types():
            if name in self._subs or not types:
                continue
            if name.endswith(("/parameter_events", "/rosout")) or name in ("/parameter_events",):
                continue
            try:
                self._record(name, types[0], QoSProfile(history=HistoryPolicy.KEEP_ALL))
            except Exception as err:  # an unknown type in the typestore: skip it, once
                self.get_logger().warning(f"not recording {name!r} ({types[0]}): {err}")
                self._subs[name] = None

    def diagnostic_values(self) -> dict[str, float | int | str]:
        values = super().diagnostic_values()
        values["messages"] = sum(self.counts.values())
        values["bad_stamps"] = self._log_clock.bad_stamps
        values["chunks_closed"] = self.chunks_closed
        values["lost_states"] = self._state_gaps.lost
        values["state_gaps"] = self._state_gaps.gaps
        values["missing_commands"] = self._commands.missing
        values["drain_cut"] = "yes" if self.drain_problem else "no"
        values["states_read"] = (
            "no: waiting for writers of " + " and ".join(self._writers_first)
            if self._deferred else "yes")
        values["bag_path"] = str(self.bag_path)
        return values

    def wants_drain(self) -> bool:
        return True

    def drain_cut(self, drained_s: float, last_receive_ago_s: float) -> None:
        """The drain ended at its bound with messages still arriving (a backlog behind a
        flood, a graph that does not stop): say so on stderr and in the bag, as the
        recorder's last ``/diagnostics`` status (WARN), since what the graph sent last may
        not have been taken and a topic whose messages carry no sequence (the commands,
        mixed with a stranger's) cannot count it."""
        self.drain_problem = (
            f"the drain was cut at its bound after {drained_s:.1f} s with messages still "
            f"arriving ({last_receive_ago_s * 1e3:.0f} ms before the cut): the last messages "
            "the graph sent may be missing from the bag")
        self.get_logger().warning(self.drain_problem)
        if not self._open:
            return
        from rclpy.serialization import serialize_message

        from mreseat_msgs_py.conversions import diagnostics_to_msg

        topic = self.resolve_topic_name(DIAGNOSTICS.name)
        if topic not in self._conns:
            self._conns[topic] = self._writer.add_connection(
                topic, DIAGNOSTICS.msg_type, typestore=self._typestore,
                serialization_format="cdr")
            self.counts[topic] = 0
        level, message = self.diagnostic_status()
        status = diagnostics_to_msg(self.get_clock().now().nanoseconds,
                                    self.get_fully_qualified_name(),
                                    self.diagnostic_values(), level=level, message=message)
        self._write(topic, serialize_message(status), None, False)

    def close(self) -> None:
        """Close the bag (writes the MCAP summary and ``metadata.yaml``); a bag that holds no
        message at all (a run that failed before anything was published) is removed, so a
        failed run leaves no empty bag folder behind."""
        if not self._open:
            return
        self._open = False
        try:
            self._writer.close()
        except OSError as err:
            self._open = True  # _write_failed closes the file and reports
            self._write_failed(err)
            return
        total = sum(self.counts.values())
        if total == 0:
            shutil.rmtree(self.bag_path, ignore_errors=True)
            self.get_logger().warning(f"no message was recorded: removed {self.bag_path}")
            return
        self.get_logger().info(f"wrote {total} messages to {self.bag_path}")


def create_node(**kwargs: Any) -> RecorderNode:
    """Build the node (used by the in-process launcher)."""
    return RecorderNode(**kwargs)


def main(args: Sequence[str] | None = None) -> int:
    """Run the recorder alone (``ros2 run mreseat recorder``); exit 1 if the bag could not
    be written."""
    return run_node(RecorderNode, args)


if __name__ == "__main__":
    raise SystemExit(main())
