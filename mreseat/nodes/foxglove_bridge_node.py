"""Foxglove bridge node: the graph's topics, live, over the Foxglove WebSocket protocol.

An optional node (``foxglove:=true`` on the launch files, or ``ros2 run mreseat
foxglove_bridge``) that serves the contract's topics on ``ws://<host>:<port>`` (default
``ws://127.0.0.1:8765``: this host only) with the ``foxglove-sdk`` WebSocket server
(subprotocol ``foxglove.sdk.v1``: the ``foxglove.websocket.v1`` protocol under its new name;
a client offering only the old name is refused with HTTP 400, docs/node_graph.md), as the
``foxglove_bridge`` package (>= 3) of a ROS install
does: one channel per topic, message encoding ``cdr``, schema encoding ``ros2msg`` with the
message definition the MCAP bags carry (:mod:`mreseat.live.channels`), and as payload the CDR
bytes DDS delivered, received by *raw* subscriptions and forwarded untouched. The Foxglove app
(``Open connection`` -> ``Foxglove WebSocket`` -> ``ws://localhost:8765``) then plots the
running rig with the layout ``layouts/mreseat.foxglove.json``.

It never slows the control loop:

- it is its own process, also under ``mreseat launch --single-process``
  (:data:`mreseat.launcher.run.OWN_PROCESS_EXECUTABLES`);
- it reads a topic only while a client watches it (:mod:`mreseat.live.watch_plan`;
  ``watch_all:=true`` reads all), with **best-effort** readers (a reliable writer never waits
  for them; the latched ``coil/current_limit`` keeps its reliable, transient-local profile);
- the DDS callback only queues the bytes; a thread of its own sends them, through a queue of
  ``queue_size`` messages that drops the oldest when full (:mod:`mreseat.live.forwarder`).

Nothing is lost silently: ``/diagnostics`` (every ``diagnostics_period_s``) counts the
messages received, forwarded, dropped from the full queue, failed sends (with the last
error) and the states DDS never delivered to the bridge (gaps in the ``suspension/state``
step stamps); any of them makes the status WARN. The Foxglove server's own per-client
backlog (1024 messages, oldest dropped) is the SDK's and not counted here.
"""

from __future__ import annotations

import threading
import time
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

from rclpy.clock import Clock as RosClock
from rclpy.clock import ClockType

from mreseat.live.channels import MESSAGE_ENCODING, SCHEMA_ENCODING, BridgeChannel, channel_table
from mreseat.live.forwarder import Forwarder
from mreseat.live.watch_plan import WatchPlan
from mreseat.recording.stamps import STAMP
from mreseat.recording.step_gaps import StepGaps
from mreseat.runtime.graph_node import GraphNode
from mreseat.runtime.parameters import declare_parameters, param
from mreseat.runtime.spin import run_node
from mreseat_core.errors import ParameterError
from mreseat_msgs_py.conversions import message_class
from mreseat_msgs_py.qos import qos_profile
from mreseat_msgs_py.topics import SUSPENSION_STATE

__all__ = ["FoxgloveBridgeNode", "FoxgloveBridgeParameters", "create_node", "main"]

RECONCILE_PERIOD_S = 0.05
"""How often [s, wall clock] the node applies the clients' subscriptions to its readers."""


@dataclass(frozen=True, slots=True)
class FoxgloveBridgeParameters:
    """Parameters of the Foxglove bridge node."""

    host: str = param("127.0.0.1", "Address the WebSocket server binds (127.0.0.1 = this "
                      "host only; 0.0.0.0 opens it to the network)")
    port: int = param(8765, "TCP port of the WebSocket server (Foxglove's default 8765)",
                      low=1, high=65535)
    topics: tuple[str, ...] = param(
        (), "Contract topics to serve (resolved in the node's namespace); empty = every one")
    watch_all: bool = param(
        False, "Read every served topic from DDS even while no client watches it")
    queue_size: int = param(
        2000, "Messages waiting to be sent at most; the oldest is dropped (and counted) "
        "beyond", low=1, high=1000000)
    rate_hz: float = param(
        1000.0, "The plant's step rate [Hz]: states DDS did not deliver are counted from the "
        "gaps in their step stamps", low=1.0, high=100000.0)
    diagnostics_period_s: float = param(
        1.0, "Wall-clock period of /diagnostics [s] (0 = off)", low=0.0, high=60.0)

    def __post_init__(self) -> None:
        if not self.host:
            msg = "host='' is invalid; expected an address to bind, e.g. '127.0.0.1'"
            raise ParameterError(msg)


class _Listener:
    """The WebSocket server's subscription events, into the :class:`WatchPlan` (called from
    the server's threads; they only update the plan)."""

    def __init__(self, plan: WatchPlan) -> None:
        self._plan = plan

    def on_subscribe(self, client: Any, channel: Any) -> None:
        if channel.topic in self._plan.topics:
            self._plan.subscribe(client.id, channel.topic)

    def on_unsubscribe(self, client: Any, channel: Any) -> None:
        if channel.topic in self._plan.topics:
            self._plan.unsubscribe(client.id, channel.topic)


class FoxgloveBridgeNode(GraphNode):
    """Serves the graph over the Foxglove WebSocket protocol (see module docstring)."""

    def __init__(self, **kwargs: Any) -> None:
        super().__init__("foxglove_bridge", **kwargs)
        import foxglove

        self.params = p = declare_parameters(self, FoxgloveBridgeParameters)
        self.table: list[BridgeChannel] = channel_table(p.topics, self.resolve_topic_name)
        self.plan = WatchPlan([c.topic for c in self.table], watch_all=p.watch_all)
        self.forwarder: Forwarder[tuple[Any, bytes, int]] = Forwarder(p.queue_size)
        self.received = 0
        self._state_topic = self.resolve_topic_name(SUSPENSION_STATE.name)
        self._state_gaps = StepGaps(p.rate_hz)
        self._specs = {c.topic: c for c in self.table}
        self._channels = {
            c.topic: foxglove.Channel(
                c.topic, message_encoding=MESSAGE_ENCODING,
                schema=foxglove.Schema(name=c.schema_name, encoding=SCHEMA_ENCODING,
                                       data=c.schema_text.encode()))
            for c in self.table
        }
        try:
            self.server = foxglove.start_server(
                name=f"mreseat {self.get_fully_qualified_name()}", host=p.host, port=p.port,
                server_listener=_Listener(self.plan), supported_encodings=[MESSAGE_ENCODING])
        except RuntimeError as err:  # FoxgloveError: Failed to bind port: Address in use
            for channel in self._channels.values():
                channel.close()
            msg = (f"port={p.port} on host={p.host!r} cannot serve the Foxglove WebSocket "
                   f"({err}); expected a free port (is another bridge running? choose "
                   "another with foxglove_port:=...)")
            raise ParameterError(msg) from err
        self.url = f"ws://{p.host}:{self.server.port}"
        self._subs: dict[str, Any] = {}
        self._sender = threading.Thread(target=self.forwarder.run, args=(self._send,),
                                        name="foxglove_forward", daemon=True)
        self._sender.start()
        self.create_timer(RECONCILE_PERIOD_S, self._reconcile,
                          clock=RosClock(clock_type=ClockType.STEADY_TIME))
        self._reconcile()
        self.start_diagnostics(p.diagnostics_period_s)
        self.get_logger().info(
            f"Foxglove WebSocket on {self.url} serving {len(self.table)} topics "
            f"(open it in Foxglove: Open connection -> Foxglove WebSocket -> "
            f"ws://localhost:{self.server.port})")

    @staticmethod
    def _send(item: tuple[Any, bytes, int]) -> None:
        channel, data, log_ns = item
        channel.log(data, log_time=log_ns)

    def _reconcile(self) -> None:
        """Read the topics the clients watch now, stop reading the others."""
        to_read, to_stop = self.plan.changes(self._subs.keys())
        for topic in to_stop:
            self.destroy_subscription(self._subs.pop(topic))
        for topic in to_read:
            spec = self._specs[topic]
            channel = self._channels[topic]
            if topic == self._state_topic:
                def callback(data: bytes, channel: Any = channel) -> None:
                    self.received += 1
                    if len(data) >= 12:
                        sec, nanosec = STAMP.unpack_from(data, 4)
                        self._state_gaps.feed(sec * 1_000_000_000 + nanosec)
                    self.forwarder.offer((channel, data, time.time_ns()))
            else:
                def callback(data: bytes, channel: Any = channel) -> None:
                    self.received += 1
                    self.forwarder.offer((channel, data, time.time_ns()))
            self._subs[topic] = self.create_subscription(
                message_class(spec.msg_type), topic, callback, qos_profile(spec.reader_qos),
                raw=True)

    def diagnostic_values(self) -> dict[str, float | int | str]:
        values = super().diagnostic_values()
        f = self.forwarder
        values.update({
            "url": self.url,
            "channels": len(self.table),
            "reading": ",".join(sorted(self._subs)),
            "received": self.received,
            "forwarded": f.forwarded,
            "dropped": f.dropped,
            "failed": f.failed,
            "queued": len(f),
            "lost_states": self._state_gaps.lost,
        })
        if f.last_error:
            values["last_error"] = f.last_error
        return values

    def diagnostic_status(self) -> tuple[str, str]:
        """WARN once a message was dropped, failed or never delivered; else the base's."""
        f = self.forwarder
        problems = [text for count, text in (
            (f.dropped, f"{f.dropped} dropped (queue of {f.capacity} full)"),
            (f.failed, f"{f.failed} failed to send ({f.last_error})"),
            (self._state_gaps.lost, f"{self._state_gaps.lost} states not delivered by DDS"),
        ) if count]
        if problems:
            return "warn", "live view lossy: " + "; ".join(problems)
        return super().diagnostic_status()

    def close(self) -> None:
        """Send what is queued (at most 1 s), then stop the server."""
        self.forwarder.close()
        self._sender.join(timeout=1.0)
        self.server.stop()
        for channel in self._channels.values():
            channel.close()


def create_node(**kwargs: Any) -> FoxgloveBridgeNode:
    """Build the node (used by the in-process launcher)."""
    return FoxgloveBridgeNode(**kwargs)


def main(args: Sequence[str] | None = None) -> int:
    """Run the bridge alone (``ros2 run mreseat foxglove_bridge``)."""
    return run_node(FoxgloveBridgeNode, args)


if __name__ == "__main__":
    raise SystemExit(main())
