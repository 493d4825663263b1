"""The Foxglove live view (issue 14): the bridge's ROS-free logic, and a running graph
watched through the Foxglove WebSocket protocol by an independent client.

References: the ``.msg`` files of the installed ROS 2 message packages (the schema text must
be their definitions), the ``mcap_ros2`` decoder (not the rosbags typestore the bridge builds
its schemas with) for the payloads, and the graph's own ``suspension/state`` for the values
of ``head/accel`` at the same step.
"""

from __future__ import annotations

import asyncio
import itertools
import json
import math
import socket
import struct
import sys
import threading
import time
from pathlib import Path
from typing import Any

import pytest

from mreseat.live.channels import (
    MESSAGE_ENCODING,
    READER_DEPTH,
    SCHEMA_ENCODING,
    channel_table,
    reader_qos,
    ros2msg_schema,
)
from mreseat.live.forwarder import Forwarder
from mreseat.live.watch_plan import WatchPlan
from mreseat_core.errors import ParameterError
from mreseat_msgs_py.topics import STATE_JOINTS, TOPICS, QosSpec


def _absolute(name: str) -> str:
    return name if name.startswith("/") else f"/{name}"


def _msg_file(msg_type: str) -> Path:
    package, _, name = msg_type.split("/")
    return Path(sys.prefix) / "share" / package / "msg" / f"{name}.msg"


def _definition_lines(text: str) -> list[str]:
    """The field and constant lines of a .msg text (comments, blank lines and spacing out)."""
    lines = []
    for line in text.splitlines():
        line = line.split("#", 1)[0].strip()
        if line:
            lines.append(" ".join(line.replace("=", " = ").split()))
    return lines


def _qualified(line: str, package: str) -> str:
    """A .msg field line with its type as the schema writes it (``pkg/Type``; a bare type
    of the same package qualified, ``Header`` is ``std_msgs/Header``)."""
    kind, _, rest = line.partition(" ")
    base = kind.split("[", 1)[0]
    primitive = base in {"bool", "byte", "char", "float32", "float64", "int8", "uint8",
                         "int16", "uint16", "int32", "uint32", "int64", "uint64", "string",
                         "wstring"} or base.startswith(("string<", "wstring<"))
    if not primitive and "/" not in base:
        kind = ("std_msgs/" if base == "Header" else f"{package}/") + kind
    return f"{kind} {rest}"


def test_channel_table_serves_every_contract_topic_with_its_ros2msg_definition() -> None:
    """The default table: every contract topic, CDR payloads, ros2msg schemas named
    ``pkg/msg/Type`` whose text is the installed .msg definitions (the type's own block
    first, then each dependency under ``MSG: pkg/Type``)."""
    table = channel_table((), _absolute)
    assert [c.contract_name for c in table] == list(TOPICS)
    assert [c.topic for c in table] == [_absolute(n) for n in TOPICS]
    assert (MESSAGE_ENCODING, SCHEMA_ENCODING) == ("cdr", "ros2msg")
    checked = 0
    for channel in table:
        assert channel.schema_name == TOPICS[channel.contract_name].msg_type
        blocks = channel.schema_text.split("=" * 80 + "\n")
        pairs = [(channel.msg_type, blocks[0])]
        for block in blocks[1:]:
            header, _, body = block.partition("\n")
            assert header.startswith("MSG: "), header
            package, name = header[5:].split("/")
            pairs.append((f"{package}/msg/{name}", body))
        assert len({t for t, _ in pairs}) == len(pairs)  # each dependency once
        for msg_type, body in pairs:
            path = _msg_file(msg_type)
            if not path.is_file():
                pytest.skip(f"no installed .msg file to compare with ({path})")
            package = msg_type.split("/")[0]
            want = [_qualified(line, package) if "=" not in line else line
                    for line in _definition_lines(path.read_text())]
            assert _definition_lines(body) == want, msg_type
            checked += 1
    assert checked >= 2 * len(table)


def test_channel_table_resolves_names_and_refuses_unknown_topics() -> None:
    table = channel_table(["head/accel", "/suspension/state", "/diagnostics", "head/accel"],
                          lambda n: n if n.startswith("/") else f"/rig1/{n}")
    assert [c.topic for c in table] == ["/rig1/head/accel", "/rig1/suspension/state",
                                        "/diagnostics"]
    with pytest.raises(ParameterError, match=r"topic 'head/acc' is not in the contract; "
                                             r"expected one of \['/clock'"):
        channel_table(["head/acc"], _absolute)
    with pytest.raises(ParameterError, match=r"msg_type='std_msgs/msg/Nope' is not a ROS 2 "):
        ros2msg_schema("std_msgs/msg/Nope")


def test_reader_qos_is_best_effort_except_for_the_latched_limit() -> None:
    """Best effort never holds up a reliable writer; the latched current limit keeps its
    reliable transient-local profile so a late viewer still gets the declaration."""
    for name, spec in TOPICS.items():
        qos = reader_qos(spec)
        if name == "coil/current_limit":
            assert qos == QosSpec("reliable", "transient_local", 1)
        else:
            assert qos == QosSpec("best_effort", "volatile", READER_DEPTH), name


def test_forwarder_drops_the_oldest_when_full_and_counts_everything() -> None:
    fwd: Forwarder[int] = Forwarder(3)
    assert [fwd.offer(i) for i in range(5)] == [True, True, True, False, False]
    assert (fwd.offered, fwd.dropped, len(fwd)) == (5, 2, 3)
    sent: list[int] = []

    def send(item: int) -> None:
        if item == 3:
            raise OSError("client gone")
        sent.append(item)

    worker = threading.Thread(target=fwd.run, args=(send, 0.01))
    worker.start()
    assert fwd.offer(5)
    deadline = time.monotonic() + 5.0
    while len(fwd) and time.monotonic() < deadline:
        time.sleep(0.001)
    fwd.offer(6)
    fwd.close()
    worker.join(timeout=5.0)
    assert not worker.is_alive()
    assert sent == [2, 4, 5, 6]  # 0 and 1 dropped (oldest first), 3 failed, order kept
    assert (fwd.forwarded, fwd.failed, fwd.last_error) == (4, 1, "OSError: client gone")
    assert not fwd.offer(7)  # after the close: dropped, counted
    assert (fwd.offered, fwd.dropped) == (8, 3)
    with pytest.raises(ValueError, match=r"capacity=0 is out of range"):
        Forwarder(0)


def test_watch_plan_reads_a_topic_while_any_client_watches_it() -> None:
    plan = WatchPlan(["/a", "/b", "/c"])
    assert plan.changes(set()) == ([], [])
    plan.subscribe(1, "/b")
    plan.subscribe(2, "/b")
    plan.subscribe(2, "/a")
    assert plan.changes(set()) == (["/a", "/b"], [])
    assert plan.changes({"/b", "/c"}) == (["/a"], ["/c"])
    plan.unsubscribe(1, "/b")
    assert plan.watchers("/b") == 1
    plan.unsubscribe(2, "/b")
    plan.unsubscribe(2, "/b")  # twice: no error
    assert plan.changes({"/a", "/b"}) == ([], ["/b"])
    assert WatchPlan(["/a", "/b"], watch_all=True).changes({"/b"}) == (["/a"], [])
    with pytest.raises(KeyError, match=r"topic '/d' is not served"):
        plan.subscribe(1, "/d")


def test_foxglove_true_adds_the_bridge_to_every_shipped_graph() -> None:
    """``foxglove:=true`` (off by default) on demo, scenario, replay and hil: the bridge on
    ``foxglove_port``, remapped like the recorder (a real driver's topics under hil), and
    its own process under ``--single-process``."""
    from mreseat.launcher.description import parse_launch_file
    from mreseat.launcher.run import EXECUTABLES, OWN_PROCESS_EXECUTABLES, _own_process

    launch_dir = Path(__file__).resolve().parents[1] / "ros_ws" / "src" / "mreseat" / "launch"
    extra = {"replay": {"bag_path": "bags/x"}, "hil": {"driver_current_topic": "/d/i"}}
    for name in ("demo", "scenario", "replay", "hil"):
        path = launch_dir / f"{name}.launch.yaml"
        args = extra.get(name, {})
        off = parse_launch_file(path, args)
        assert "foxglove_bridge" not in [a.name for a in off.actions], name
        on = parse_launch_file(path, {**args, "foxglove": "true", "foxglove_port": "9001"})
        (bridge,) = [a for a in on.actions if a.name == "foxglove_bridge"]
        assert bridge.executable == "foxglove_bridge", name
        assert _own_process(bridge), name
        assert bridge.parameters[-1]["port"] == 9001, name
        remaps = dict((r.from_name, r.to_name) for r in bridge.remaps)
        assert remaps["coil/current"] == ("/d/i" if name == "hil" else "coil/current"), name
    assert set(OWN_PROCESS_EXECUTABLES) <= set(EXECUTABLES)


def _handshake(port: int, offered: str | None) -> tuple[str, str]:
    """A raw WebSocket upgrade offering ``offered`` (a Sec-WebSocket-Protocol header value,
    or none): the status line and the subprotocol the server picked ('' if none)."""
    header = f"Sec-WebSocket-Protocol: {offered}\r\n" if offered is not None else ""
    with socket.create_connection(("127.0.0.1", port), timeout=5) as sock:
        sock.sendall((f"GET / HTTP/1.1\r\nHost: 127.0.0.1:{port}\r\nUpgrade: websocket\r\n"
                      "Connection: Upgrade\r\nSec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==\r\n"
                      f"Sec-WebSocket-Version: 13\r\n{header}\r\n").encode())
        head = sock.recv(4096).decode("latin-1").split("\r\n\r\n", 1)[0].split("\r\n")
    picked = [line.split(":", 1)[1].strip() for line in head[1:]
              if line.lower().startswith("sec-websocket-protocol:")]
    return head[0], picked[0] if picked else ""


def test_the_sdk_server_speaks_foxglove_sdk_v1_and_refuses_the_old_name_alone() -> None:
    """What a client must offer (docs/node_graph.md, "Watching a run"): the foxglove-sdk
    server the bridge runs (0.30.3) accepts ``foxglove.sdk.v1`` (the protocol of
    ``foxglove.websocket.v1`` under its new name), and refuses a client that offers only the
    old name with HTTP 400, as ``foxglove_bridge`` >= 3 on a Jazzy install does."""
    foxglove = pytest.importorskip("foxglove")
    server = foxglove.start_server(host="127.0.0.1", port=0)
    try:
        assert _handshake(server.port, "foxglove.sdk.v1") == (
            "HTTP/1.1 101 Switching Protocols", "foxglove.sdk.v1")
        assert _handshake(server.port, "foxglove.websocket.v1, foxglove.sdk.v1") == (
            "HTTP/1.1 101 Switching Protocols", "foxglove.sdk.v1")
        assert _handshake(server.port, "foxglove.websocket.v1") == (
            "HTTP/1.1 400 Bad Request", "")
        assert _handshake(server.port, None) == ("HTTP/1.1 400 Bad Request", "")
    finally:
        server.stop()


@pytest.mark.ros
def test_a_port_in_use_is_a_clear_error_and_a_free_one_serves(context: Any) -> None:
    """The bridge in this process: a taken port is refused naming it (exit 2 in a node
    process), a free one serves every contract topic and reports it in its diagnostics."""
    from mreseat.nodes.foxglove_bridge_node import FoxgloveBridgeNode

    with socket.socket() as taken:
        taken.bind(("127.0.0.1", 0))
        taken.listen()
        port = taken.getsockname()[1]
        with pytest.raises(ParameterError, match=rf"port={port} on host='127.0.0.1' cannot "
                                                 r"serve the Foxglove WebSocket \(.*in use"):
            FoxgloveBridgeNode(context=context, use_global_arguments=False,
                               cli_args=["--ros-args", "-p", f"port:={port}"])
    port = _free_port()
    node = FoxgloveBridgeNode(context=context, use_global_arguments=False,
                              cli_args=["--ros-args", "-p", f"port:={port}"])
    try:
        values = node.diagnostic_values()
        assert values["url"] == f"ws://127.0.0.1:{port}"
        assert values["channels"] == len(TOPICS)
        assert values["reading"] == ""  # no client watches: nothing read from DDS
        assert (values["received"], values["dropped"], values["failed"]) == (0, 0, 0)
        assert node.diagnostic_status() == ("ok", "")
    finally:
        node.close()
        node.destroy_node()


@pytest.mark.ros
def test_a_best_effort_reader_does_not_count_as_a_reader_the_plant_waits_for(
        context: Any) -> None:
    """The plant starts once its controller (and recorder) matched ``suspension/state``: a
    watching bridge's best-effort reader must not stand in for one of them."""
    import rclpy
    from trajectory_msgs.msg import JointTrajectory

    from mreseat.runtime.graph_node import GraphNode
    from mreseat_msgs_py.qos import qos_profile
    from mreseat_msgs_py.topics import SUSPENSION_STATE

    node = GraphNode("plant_like", context=context)
    other = rclpy.create_node("readers", context=context)
    try:
        pub = node.create_publisher(JointTrajectory, SUSPENSION_STATE.name,
                                    qos_profile(SUSPENSION_STATE))
        lossy = qos_profile(reader_qos(SUSPENSION_STATE))
        other.create_subscription(JointTrajectory, SUSPENSION_STATE.name, lambda _: None,
                                  lossy, raw=True)

        def seen(n: int) -> bool:
            return pub.get_subscription_count() == n and len(
                node.get_subscriptions_info_by_topic(pub.topic_name)) == n

        deadline = time.monotonic() + 10.0
        while not seen(1) and time.monotonic() < deadline:
            time.sleep(0.02)
        assert seen(1)
        assert node.reliable_subscription_count(pub) == 0  # the bridge alone: nobody
        other.create_subscription(JointTrajectory, SUSPENSION_STATE.name, lambda _: None,
                                  qos_profile(SUSPENSION_STATE, keep_all=True), raw=True)
        while not seen(2) and time.monotonic() < deadline:
            time.sleep(0.02)
        assert seen(2)
        assert node.reliable_subscription_count(pub) == 1  # the recorder-like reader
    finally:
        other.destroy_node()
        node.destroy_node()


# ----------------------------------------------------------------------------- live graph

def _free_port() -> int:
    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        return int(sock.getsockname()[1])


async def _watch(port: int, topics: tuple[str, ...], want: int,
                 deadline: float) -> dict[str, Any]:
    """Connect as the Foxglove app does, subscribe to ``topics`` (and /diagnostics), and
    collect decoded messages until ``want`` of each and one bridge diagnostics arrived."""
    import websockets
    from mcap_ros2._dynamic import generate_dynamic

    while True:
        try:
            ws = await websockets.connect(
                f"ws://127.0.0.1:{port}", max_size=None,
                subprotocols=["foxglove.sdk.v1", "foxglove.websocket.v1"])  # type: ignore[list-item]
            break
        except OSError:
            if time.monotonic() > deadline:
                raise
            await asyncio.sleep(0.1)
    seen: dict[str, Any] = {"subprotocol": ws.subprotocol, "channels": {}, "messages": {},
                            "bridge_status": None, "server_info": None}
    subs: dict[int, tuple[str, Any]] = {}
    try:
        while time.monotonic() < deadline:
            try:
                raw = await asyncio.wait_for(ws.recv(), deadline - time.monotonic())
            except TimeoutError:
                break
            if isinstance(raw, str):
                op = json.loads(raw)
                if op["op"] == "serverInfo":
                    seen["server_info"] = op
                elif op["op"] == "advertise":
                    for channel in op["channels"]:
                        seen["channels"][channel["topic"]] = channel
                        if channel["topic"] in (*topics, "/diagnostics"):
                            sub_id = len(subs) + 1
                            decode = generate_dynamic(channel["schemaName"],
                                                      channel["schema"])[channel["schemaName"]]
                            subs[sub_id] = (channel["topic"], decode)
                            await ws.send(json.dumps({"op": "subscribe", "subscriptions": [
                                {"id": sub_id, "channelId": channel["id"]}]}))
                continue
            opcode, sub_id, log_ns = struct.unpack_from("<BIQ", raw, 0)
            assert opcode == 1  # message data
            topic, decode = subs[sub_id]
            msg = decode(raw[13:])
            if topic == "/diagnostics":
                for status in msg.status:
                    if "foxglove_bridge" in status.name:
                        seen["bridge_status"] = (status.level, status.message,
                                                 {kv.key: kv.value for kv in status.values})
                continue
            seen["messages"].setdefault(topic, []).append((log_ns, msg))
            if seen["bridge_status"] is not None and all(
                    len(seen["messages"].get(t, ())) >= want for t in topics):
                break
    finally:
        await ws.close()
    return seen


@pytest.mark.ros
@pytest.mark.slow
def test_live_graph_in_foxglove_sends_cdr_decoded_by_the_advertised_schemas(
        tmp_path: Path) -> None:
    """A lock-step graph with ``foxglove:=true``: a WebSocket client speaking the Foxglove
    protocol is advertised every contract topic (cdr / ros2msg), subscribes to
    ``suspension/state`` and ``head/accel``, decodes their payloads with the advertised
    schemas, and finds the joints, finite values, consecutive step stamps, the head
    acceleration of ``head/accel`` equal to the state's at the same step, and the bridge's
    own counters in ``/diagnostics``."""
    pytest.importorskip("rclpy")
    pytest.importorskip("websockets")
    from _ros_harness import LAUNCH_DIR, ros_env, start, stop

    port = _free_port()
    proc = start([sys.executable, "-m", "mreseat", "launch",
                  str(LAUNCH_DIR / "scenario.launch.yaml"), "controller:=skyhook",
                  "duration_s:=60.0", "record:=false", "foxglove:=true",
                  f"foxglove_port:={port}", "--timeout-s", "40"], ros_env())
    try:
        t0 = time.monotonic()
        seen = asyncio.run(_watch(port, ("/suspension/state", "/head/accel"), 300,
                                  time.monotonic() + 25.0))
        watch_s = time.monotonic() - t0
    finally:
        out = stop(proc)
    assert seen["subprotocol"] == "foxglove.sdk.v1"  # offered both: the SDK takes its own
    assert "cdr" in seen["server_info"]["supportedEncodings"]
    channels = seen["channels"]
    assert set(channels) == {_absolute(n) for n in TOPICS}, out[-3000:]
    for topic, channel in channels.items():
        spec = TOPICS[topic.lstrip("/")] if topic.lstrip("/") in TOPICS else TOPICS[topic]
        assert (channel["encoding"], channel["schemaEncoding"], channel["schemaName"]) == (
            "cdr", "ros2msg", spec.msg_type)
    states = seen["messages"].get("/suspension/state", [])
    heads = seen["messages"].get("/head/accel", [])
    assert len(states) >= 300, (len(states), out[-3000:])
    assert len(heads) >= 300, (len(heads), out[-3000:])
    stamps = []
    for _, msg in states:
        assert list(msg.joint_names) == list(STATE_JOINTS)
        assert msg.header.frame_id == "world"
        (point,) = msg.points
        values = [*point.positions, *point.velocities, *point.accelerations, *point.effort]
        assert len(values) == 16
        assert all(math.isfinite(v) for v in values)
        assert 0.0 <= point.effort[2] <= 2.0  # the measured coil current [A]
        stamps.append(msg.header.stamp.sec * 10**9 + msg.header.stamp.nanosec)
    steps = [round(s / 1e6) for s in stamps]  # 1 kHz: one step per ms
    assert all(b > a for a, b in itertools.pairwise(steps))
    # best effort may lose states under load (counted in /diagnostics): most are adjacent
    assert sum(b - a == 1 for a, b in itertools.pairwise(steps)) >= 0.5 * (len(steps) - 1)
    head_of_state = {step: msg.points[0].accelerations[3]
                     for step, (_, msg) in zip(steps, states, strict=True)}
    matched = 0
    for _, msg in heads:
        assert msg.header.frame_id == "head"
        assert math.isfinite(msg.accel.linear.z)
        step = round((msg.header.stamp.sec * 10**9 + msg.header.stamp.nanosec) / 1e6)
        if step in head_of_state:
            assert msg.accel.linear.z == head_of_state[step]  # bit for bit
            matched += 1
    assert matched >= 0.5 * min(len(heads), len(states))  # both streams may lose some
    # the rate: log times are the bridge's receive times (wall clock)
    span_s = (states[-1][0] - states[0][0]) * 1e-9
    assert 0.0 < span_s < watch_s
    assert (len(states) - 1) / span_s > 20.0  # Hz, far below the graph's on a loaded VM
    level, message, values = seen["bridge_status"]
    assert int(values["received"]) > 0, values
    assert int(values["failed"]) == 0, values
    assert values["url"] == f"ws://127.0.0.1:{port}"
    assert level in (b"\x00", b"\x01", 0, 1), (level, message)  # OK, or WARN if lossy
