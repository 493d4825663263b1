"""Markdown tables of the node graph for ``docs/node_graph.md`` and the README.

    python -m mreseat.nodes.docs > /tmp/tables.md

Prints the topic contract (:func:`mreseat_msgs_py.topics.markdown_table`) and one parameter
table per node, built from the parameter dataclasses (name, type, default, range,
description), so the documentation cannot drift from the code (tests/test_msgs_contract.py
checks that docs/node_graph.md contains these tables).
"""

from __future__ import annotations

import dataclasses
from typing import Any, get_type_hints

from mreseat.runtime.parameters import ros_hint
from mreseat_msgs_py.topics import markdown_table

__all__ = ["NODE_PARAMETERS", "all_tables", "parameter_table"]


def _classes() -> dict[str, Any]:
    from mreseat.nodes.coil_driver_node import CoilDriverNodeParameters
    from mreseat.nodes.controller_node import ControllerNodeParameters
    from mreseat.nodes.excitation_node import ExcitationParameters
    from mreseat.nodes.foxglove_bridge_node import FoxgloveBridgeParameters
    from mreseat.nodes.plant_node import PlantNodeParameters
    from mreseat.nodes.recorder_node import RecorderParameters

    return {
        "excitation": ExcitationParameters,
        "plant": PlantNodeParameters,
        "controller": ControllerNodeParameters,
        "coil_driver": CoilDriverNodeParameters,
        "recorder": RecorderParameters,
        "foxglove_bridge": FoxgloveBridgeParameters,
    }


NODE_PARAMETERS = ("excitation", "plant", "controller", "coil_driver", "recorder",
                   "foxglove_bridge")
"""Executables of package ``mreseat``, in the order of the docs."""


def _num(value: float) -> str:
    return str(int(value)) if float(value).is_integer() and abs(value) < 1e12 else f"{value:g}"


def parameter_table(cls: Any) -> str:
    """Markdown table of a node parameter dataclass."""
    hints = get_type_hints(cls)
    lines = ["| parameter | type | default | range | description |", "|---|---|---|---|---|"]
    for field in dataclasses.fields(cls):
        hint = ros_hint(hints[field.name])  # a mode (Literal of strings) is a string
        kind = {float: "double", int: "integer", bool: "bool", str: "string",
                tuple[int, ...]: "integer array", tuple[float, ...]: "double array"}.get(
            hint, "string array")
        low, high = field.metadata.get("low"), field.metadata.get("high")
        span = f"{_num(low)} .. {_num(high)}" if low is not None and high is not None else "-"
        default = field.default
        shown = "[]" if default == () else ('""' if default == "" else f"{default}")
        lines.append(f"| `{field.name}` | {kind} | `{shown}` | {span} | "
                     f"{field.metadata.get('description', '')} |")
    return "\n".join(lines) + "\n"


def all_tables() -> str:
    """The topic table and every node's parameter table, as Markdown."""
    parts = ["### Topics\n", markdown_table()]
    classes = _classes()
    for name in NODE_PARAMETERS:
        parts += [f"\n### Parameters of `{name}`\n\n", parameter_table(classes[name])]
    from mreseat.runtime.scheduling import SchedulingParameters

    parts += ["\n### Scheduling parameters of every node\n\n",
              parameter_table(SchedulingParameters)]
    from mreseat.runtime.managed_node import LifecycleParameters

    parts += ["\n### Lifecycle parameters of `plant`, `controller` and `coil_driver`\n\n",
              parameter_table(LifecycleParameters)]
    return "".join(parts)


if __name__ == "__main__":  # pragma: no cover - docs helper
    print(all_tables(), end="")
