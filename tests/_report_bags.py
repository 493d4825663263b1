"""A graph-like bag written with rosbags (not by mreseat) from an offline run, for the report tests.

The bag holds what the recorder writes for a run: ``suspension/state`` (joints floor, seat,
connector, head; the measured current as the connector's effort), ``coil/current_cmd``,
``coil/current`` and ``/diagnostics``, here with a plant that reports WARN and a hole of
``gap`` states, so the report's findings box has something to flag.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from rosbags.rosbag2 import StoragePlugin, Writer
from rosbags.typesys import Stores, get_typestore

from mreseat_control.passive import PassiveController
from mreseat_plant.excitation.profiles import make_excitation
from mreseat_plant.simulation.config import SimulationConfig
from mreseat_plant.simulation.results import SimulationResult
from mreseat_plant.simulation.run import simulate

TS = get_typestore(Stores.ROS2_JAZZY)
T = TS.types


def offline_run(current_a: float, duration_s: float = 2.0, excitation: str = "bell412-noise",
                ) -> SimulationResult:
    """A passive run at a constant current (the constant-current engine: milliseconds)."""
    ex = make_excitation(excitation, duration_s, 1000.0, 0)
    return simulate(ex, PassiveController(current_a), SimulationConfig())


def _stamp(ns: int):  # type: ignore[no-untyped-def]
    return T["builtin_interfaces/msg/Time"](sec=ns // 1_000_000_000, nanosec=ns % 1_000_000_000)


def _diag(ns: int, name: str, level: int, message: str, values: dict[str, str]):  # type: ignore[no-untyped-def]
    status = T["diagnostic_msgs/msg/DiagnosticStatus"](
        level=level, name=name, message=message, hardware_id="mreseat",
        values=[T["diagnostic_msgs/msg/KeyValue"](key=k, value=v) for k, v in values.items()])
    header = T["std_msgs/msg/Header"](stamp=_stamp(ns), frame_id="")
    return T["diagnostic_msgs/msg/DiagnosticArray"](header=header, status=[status])


def write_graph_bag(path: Path, result: SimulationResult, *, gap: tuple[int, int] = (0, 0),
                    warn: bool = True) -> Path:
    """Write ``result`` as a recorded graph run; states ``gap[0]..gap[1]-1`` are left out."""
    joints = ["floor", "seat", "connector", "head"]
    idx = [result.dof_names.index(j) for j in ("seat", "connector", "head")]
    start_ns = 1_000_000_000
    with Writer(path, version=8, storage_plugin=StoragePlugin.MCAP) as writer:
        state = writer.add_connection("/suspension/state", "trajectory_msgs/msg/JointTrajectory",
                                      typestore=TS)
        cmd = writer.add_connection("/coil/current_cmd", "std_msgs/msg/Float64", typestore=TS)
        cur = writer.add_connection("/coil/current", "std_msgs/msg/Float64", typestore=TS)
        diag = writer.add_connection("/diagnostics", "diagnostic_msgs/msg/DiagnosticArray",
                                     typestore=TS)
        for k in range(result.n_samples):
            ns = start_ns + k * 1_000_000
            if gap[0] <= k < gap[1]:
                continue
            pos = [result.floor_displacement_m[k], *result.displacement_m[k, idx]]
            vel = [result.floor_velocity_m_per_s[k], *result.velocity_m_per_s[k, idx]]
            acc = [result.floor_accel_m_per_s2[k], *result.accel_m_per_s2[k, idx]]
            point = T["trajectory_msgs/msg/JointTrajectoryPoint"](
                positions=np.array(pos), velocities=np.array(vel), accelerations=np.array(acc),
                effort=np.array([0.0, 0.0, result.coil_current_a[k], 0.0]),
                time_from_start=T["builtin_interfaces/msg/Duration"](sec=0, nanosec=0))
            msg = T["trajectory_msgs/msg/JointTrajectory"](
                header=T["std_msgs/msg/Header"](stamp=_stamp(ns), frame_id="floor"),
                joint_names=joints, points=[point])
            writer.write(state, ns, TS.serialize_cdr(msg, "trajectory_msgs/msg/JointTrajectory"))
            for conn, value in ((cmd, result.command_current_a[k]),
                                (cur, result.coil_current_a[k])):
                writer.write(conn, ns + 1, TS.serialize_cdr(T["std_msgs/msg/Float64"](
                    data=float(value)), "std_msgs/msg/Float64"))
            if k % 500 == 0 or k == result.n_samples - 1:
                late = "3" if warn and k > result.n_samples // 2 else "0"
                level = 1 if warn and k > result.n_samples // 2 else 0
                values = {"latency_p50_s": "0.00012", "latency_p99_s": "0.00055",
                          "latency_max_s": "0.0021", "deadline_misses": "0",
                          "late_replies": late, "bad_messages": "0", "time_mode": "lockstep"}
                message = "3 late replies" if level else ""
                writer.write(diag, ns + 2, TS.serialize_cdr(
                    _diag(ns, "/plant", level, message, values),
                    "diagnostic_msgs/msg/DiagnosticArray"))
                writer.write(diag, ns + 3, TS.serialize_cdr(
                    _diag(ns, "/controller", 0, "", {"controller": "passive",
                                                     "bad_messages": "0"}),
                    "diagnostic_msgs/msg/DiagnosticArray"))
    return path
