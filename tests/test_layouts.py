"""The Foxglove and PlotJuggler layouts of ``layouts/`` against the topic contract.

Every topic a layout plots must be a topic of :mod:`mreseat_msgs_py.topics` (as the graph
resolves it: a leading ``/``), every field path must exist in the message definition the
recorder embeds in its MCAP bags (the rosbags Jazzy typestore) and end on a number, and the
fields must mean what the plot says: each path is evaluated on a message the graph itself
serializes (:mod:`mreseat_msgs_py.wire`), decoded the way a bag is read.
"""

from __future__ import annotations

import json
import re
import xml.etree.ElementTree as ET
from pathlib import Path
from typing import Any

import pytest
from rosbags.typesys import Stores, get_typestore

from mreseat_msgs_py.topics import DIAGNOSTICS, STATE_JOINTS, TOPICS

ROOT = Path(__file__).resolve().parents[1]
FOXGLOVE = ROOT / "layouts" / "mreseat.foxglove.json"
PLOTJUGGLER = ROOT / "layouts" / "mreseat.plotjuggler.xml"
STORE = get_typestore(Stores.ROS2_JAZZY)
NUMERIC = {"float32", "float64", "int8", "uint8", "int16", "uint16", "int32", "uint32",
           "int64", "uint64", "bool", "byte", "char"}
_STEP = re.compile(r"^(?P<name>[A-Za-z_][A-Za-z0-9_]*)(?:\[(?P<index>\d+)\])?$")


def _contract_topic(topic: str) -> str:
    """The contract type of a resolved topic name (``/head/accel``); fails if unknown."""
    name = topic.lstrip("/")
    spec = TOPICS.get(name) or TOPICS.get(topic)
    assert spec is not None, f"{topic!r} is not a topic of the contract ({sorted(TOPICS)})"
    assert topic.startswith("/"), f"{topic!r}: viewers show resolved names, with a '/'"
    return spec.msg_type


def _field_steps(steps: list[str], msg_type: str) -> list[tuple[str, int | None]]:
    """Check ``steps`` (``points[0]``, ``positions[2]``, ...) against the definition of
    ``msg_type``: each field exists, an index only on a sequence or array, the last field a
    number. Returns ``(field, index)`` pairs."""
    out: list[tuple[str, int | None]] = []
    current: Any = (2, msg_type)  # (Nodetype.NAME, type)
    for i, step in enumerate(steps):
        match = _STEP.match(step)
        assert match, f"{step!r} of {steps} is not a field[index] step"
        assert current[0] == 2, f"{steps[:i]} of {msg_type} is not a message"
        fields = dict(STORE.fielddefs[current[1]][1])
        name, index = match["name"], match["index"]
        assert name in fields, f"{msg_type}: no field {name!r} ({sorted(fields)}) in {steps}"
        kind = fields[name]
        if index is not None:
            assert kind[0] in (3, 4), f"{name!r} of {steps} is indexed but not an array"
            kind = kind[1][0]
        else:
            assert kind[0] not in (3, 4), f"{name!r} of {steps} is an array: give an index"
        out.append((name, None if index is None else int(index)))
        current = (int(kind[0]), kind[1])
    assert current[0] == 1, f"{steps} of {msg_type} is no number"
    assert current[1][0] in NUMERIC, f"{steps} of {msg_type} is no number"
    return out


def _value(msg: Any, steps: list[tuple[str, int | None]]) -> float:
    for name, index in steps:
        msg = getattr(msg, name)
        if index is not None:
            msg = msg[index]
    return float(msg)


def _samples() -> dict[str, Any]:
    """One message per plotted topic, as the graph serializes it and a bag reader decodes
    it: distinct values, so a wrong index picks a wrong number."""
    wire = pytest.importorskip("mreseat_msgs_py.wire")
    conv = pytest.importorskip("mreseat_msgs_py.conversions")
    state = conv.SuspensionState(2_000_000_007, (0.001, 0.002, 0.003, 0.004),
                                 (0.011, 0.012, 0.013, 0.014), (0.021, 0.022, 0.023, 0.024),
                                 1.25)
    data = {
        "/suspension/state": (wire.state_to_cdr(state), "trajectory_msgs/msg/JointTrajectory"),
        "/floor/accel": (wire.accel_to_cdr(7, "floor", -1.5), "geometry_msgs/msg/AccelStamped"),
        "/seat/accel": (wire.accel_to_cdr(7, "seat", -2.5), "geometry_msgs/msg/AccelStamped"),
        "/head/accel": (wire.accel_to_cdr(7, "head", -3.5), "geometry_msgs/msg/AccelStamped"),
        "/coil/current_cmd": (wire.current_to_cdr(1.75), "std_msgs/msg/Float64"),
        "/coil/current": (wire.current_to_cdr(1.5), "std_msgs/msg/Float64"),
    }
    return {topic: STORE.deserialize_cdr(raw, kind) for topic, (raw, kind) in data.items()}


EXPECTED = {  # what each plotted field must hold in _samples()
    ("/head/accel", "accel.linear.z"): -3.5,
    ("/seat/accel", "accel.linear.z"): -2.5,
    ("/floor/accel", "accel.linear.z"): -1.5,
    ("/coil/current_cmd", "data"): 1.75,
    ("/coil/current", "data"): 1.5,
    ("/suspension/state", "points[0].effort[2]"): 1.25,  # the measured current, connector
    ("/suspension/state", "points[0].positions[0]"): 0.001,  # floor
    ("/suspension/state", "points[0].positions[2]"): 0.003,  # connector
    ("/suspension/state", "points[0].velocities[0]"): 0.011,  # floor
    ("/suspension/state", "points[0].velocities[1]"): 0.012,  # seat
}


def _check_plotted(topic: str, steps: list[str], samples: dict[str, Any]) -> None:
    parsed = _field_steps(steps, _contract_topic(topic))
    key = (topic, ".".join(steps))
    assert key in EXPECTED, f"{key} is plotted: add what it must hold to EXPECTED"
    assert _value(samples[topic], parsed) == EXPECTED[key], key


# ------------------------------------------------------------------------------ Foxglove

def _script_io(source: str) -> tuple[list[str], str, set[str]]:
    """``(inputs, output topic, output fields)`` of a Foxglove user script."""
    inputs = re.search(r"export const inputs = \[(.*?)\];", source, re.S)
    output = re.search(r'export const output = "([^"]+)";', source)
    fields = re.search(r"type Output = \{(.*?)\};", source, re.S)
    assert inputs, "a user script declares its inputs"
    assert output, "a user script declares its output"
    assert fields, "a user script declares its Output type"
    return (re.findall(r'"([^"]+)"', inputs[1]), output[1],
            set(re.findall(r"(\w+)\s*:\s*number;", fields[1])))


def test_foxglove_layout_plots_contract_fields_that_mean_what_they_say() -> None:
    layout = json.loads(FOXGLOVE.read_text())
    panels = layout["configById"]
    samples = _samples()
    scripts = {}
    for node in layout["userNodes"].values():
        inputs, output, fields = _script_io(node["sourceCode"])
        for topic in inputs:
            _contract_topic(topic)
        scripts[output] = fields
    # the deflection script's indices are the contract's joints
    source = layout["userNodes"]["mre_deflection"]["sourceCode"]
    assert "point.positions[2] - point.positions[0]" in source
    assert "point.velocities[1] - point.velocities[0]" in source
    assert STATE_JOINTS[:3] == ("floor", "seat", "connector")
    plotted = set()
    for panel_id, config in panels.items():
        if not panel_id.startswith("Plot!"):
            continue
        assert config["paths"], panel_id
        for path in config["paths"]:
            # receive time = the bag's log time (the step stamp) or, live, the arrival
            assert path["timestampMethod"] == "receiveTime", path
            topic, _, rest = path["value"].partition(".")
            plotted.add(topic)
            if topic in scripts:
                assert rest in scripts[topic], (path, scripts[topic])
                continue
            _check_plotted(topic, re.split(r"\.(?![^\[]*\])", rest), samples)
    assert {"/head/accel", "/seat/accel", "/floor/accel", "/coil/current_cmd",
            "/coil/current", "/studio_script/mre_deflection"} <= plotted
    diagnostics = [c for i, c in panels.items() if i.startswith("DiagnosticSummary!")]
    assert diagnostics
    assert all(c["topicToRender"] == DIAGNOSTICS.name
               for i, c in panels.items() if i.startswith("Diagnostic"))

    def leaves(node: Any) -> list[str]:
        if isinstance(node, str):
            return [node]
        return leaves(node["first"]) + leaves(node["second"])

    assert sorted(leaves(layout["layout"])) == sorted(panels)  # every panel placed once


# --------------------------------------------------------------------------- PlotJuggler

def _pj_split(series: str) -> tuple[str, list[str]]:
    """``/head/accel/accel/linear/z`` -> (``/head/accel``, [accel, linear, z]): the longest
    contract topic the series name starts with."""
    topics = sorted((f"/{n.lstrip('/')}" for n in TOPICS), key=len, reverse=True)
    for topic in topics:
        if series.startswith(topic + "/"):
            return topic, series[len(topic) + 1:].split("/")
    raise AssertionError(f"series {series!r} names no contract topic")


def _pj_diagnostics(series: str) -> tuple[str, str, str]:
    """``(hardware_id, status name, key)`` of a PlotJuggler /diagnostics series: its ROS
    parser names a DiagnosticArray value ``<topic>/<hardware_id>/<status name>/<key>``."""
    rest = series[len(DIAGNOSTICS.name) + 1:]
    hardware_id, _, name_key = rest.partition("/")
    name, _, key = name_key.rpartition("/")
    return hardware_id, name, key


def test_plotjuggler_layout_plots_contract_fields_that_mean_what_they_say() -> None:
    """(Its /diagnostics keys are checked against a recorded bag's in test_ros_graph.)"""
    import inspect

    root = ET.parse(PLOTJUGGLER).getroot()
    samples = _samples()
    conv = pytest.importorskip("mreseat_msgs_py.conversions")
    hardware_id = inspect.signature(conv.diagnostics_to_msg).parameters["hardware_id"].default
    snippets = {s.get("name"): s for s in root.iter("snippet")
                if s.get("name") is not None}
    assert {"mre_deflection_mm", "relative_velocity_m_s"} <= set(snippets)
    for snippet in snippets.values():
        sources = [snippet.findtext("linked_source", "")] + [
            s.text or "" for s in snippet.find("additional_sources") or []]
        for source in sources:
            _check_plotted(*_pj_split(source), samples)
    deflection = snippets["mre_deflection_mm"]
    assert deflection.findtext("function") == "return 1000 * (value - v1)"
    assert deflection.findtext("linked_source") == "/suspension/state/points[0]/positions[2]"
    assert deflection.findtext("additional_sources/v1") == (
        "/suspension/state/points[0]/positions[0]")
    curves = [c.get("name", "") for c in root.iter("curve")]
    assert curves
    diagnostics = 0
    for curve in curves:
        if curve.startswith(DIAGNOSTICS.name + "/"):
            # the plant's status: the graph's hardware id and the node's full name
            assert _pj_diagnostics(curve)[:2] == (hardware_id, "/plant"), curve
            diagnostics += 1
        elif curve not in snippets:
            _check_plotted(*_pj_split(curve), samples)
    assert diagnostics >= 3
    assert {"/head/accel/accel/linear/z", "/seat/accel/accel/linear/z",
            "/floor/accel/accel/linear/z", "/coil/current_cmd/data", "/coil/current/data",
            "mre_deflection_mm"} <= set(curves)
    areas = list(root.iter("DockArea"))
    splitter = root.find(".//DockSplitter")
    assert splitter is not None
    assert int(splitter.get("count", "0")) == len(areas)
    assert len(splitter.get("sizes", "").split(";")) == len(areas)
