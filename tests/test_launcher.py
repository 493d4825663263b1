"""The ROS 2 YAML launch subset of ``mreseat launch`` (parsing only: no ROS processes).

The expected values come from the ROS 2 launch frontend semantics (docs.ros.org, "Launch
file different formats", "Migrating launch files": node/param/remap/namespace attributes,
``$(var)``/``$(env)``/``$(find-pkg-share)`` substitutions, launch_ros YAML type inference).
"""

from __future__ import annotations

from pathlib import Path

import pytest
import yaml

from mreseat.launcher.description import (
    ExecutableAction,
    NodeAction,
    find_package_share,
    parse_launch_file,
)
from mreseat_core.errors import ConfigError

LAUNCH = Path(__file__).resolve().parents[1] / "ros_ws" / "src" / "mreseat" / "launch"


def _write(tmp_path: Path, document: object, name: str = "g.launch.yaml") -> Path:
    path = tmp_path / name
    path.write_text(yaml.safe_dump(document))
    return path


def test_shipped_graphs_parse_and_wire_the_contract() -> None:
    demo = parse_launch_file(LAUNCH / "demo.launch.yaml")
    names = [a.name for a in demo.actions]
    assert names == ["excitation", "plant", "controller", "coil_driver", "recorder"]
    plant = next(a for a in demo.actions if a.name == "plant")
    assert isinstance(plant, NodeAction)
    assert plant.on_exit_shutdown  # the run ends when the plant is done
    inline = plant.parameters[-1]
    assert isinstance(inline, dict)
    assert inline["rate_hz"] == 1000.0  # "1000.0" from a substitution is a double
    controller = next(a for a in demo.actions if a.name == "controller")
    assert controller.parameters[-1]["controller"] == "psofnn"
    # hardware in the loop: no simulated driver, remaps to the real driver's topics
    hil = parse_launch_file(LAUNCH / "hil.launch.yaml", {"driver_command_topic": "/d/sp"})
    assert "coil_driver" not in [a.name for a in hil.actions]
    controller = next(a for a in hil.actions if a.name == "controller")
    assert [(r.from_name, r.to_name) for r in controller.remaps] == [
        ("coil/current_cmd", "/d/sp"), ("coil/current_limit", "/coil_driver/current_limit")]
    replay = parse_launch_file(LAUNCH / "replay.launch.yaml", {"bag_path": "bags/x"})
    excitation = next(a for a in replay.actions if a.name == "excitation")
    assert excitation.parameters[-1]["source"] == "bag"
    assert excitation.parameters[-1]["bag_path"] == "bags/x"


def test_node_arguments_are_ros_args(tmp_path: Path) -> None:
    params = tmp_path / "p.yaml"
    params.write_text("/**:\n  ros__parameters: {a: 1}\n")
    path = _write(tmp_path, {"launch": [
        {"arg": {"name": "ns", "default": "rig1"}},
        {"node": {"pkg": "mreseat", "exec": "plant", "name": "plant1", "namespace": "$(var ns)",
                  "param": [{"from": str(params)}, {"name": "rate_hz", "value": 500.0},
                            {"name": "time_mode", "value": "realtime"}],
                  "remap": [{"from": "coil/current", "to": "/drv/i"}]}},
    ]})
    (node,) = parse_launch_file(path, {"ns": "rig2"}).actions
    assert isinstance(node, NodeAction)
    assert node.namespace == "/rig2"
    assert node.parameters == (params, {"rate_hz": 500.0, "time_mode": "realtime"})
    args = node.ros_arguments([params])
    assert args == ["--ros-args", "-r", "__node:=plant1", "-r", "__ns:=/rig2",
                    "-r", "coil/current:=/drv/i", "--params-file", str(params)]


def test_groups_namespaces_conditions_env_include(tmp_path: Path,
                                                  monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("MRESEAT_TEST_EXEC", "coil_driver")
    child = _write(tmp_path, {"launch": [
        {"arg": {"name": "who", "default": "x"}},
        {"node": {"pkg": "mreseat", "exec": "$(env MRESEAT_TEST_EXEC)", "name": "$(var who)"}},
    ]}, "child.launch.yaml")
    path = _write(tmp_path, {"launch": [
        {"arg": {"name": "hw", "default": "false"}},
        {"group": [
            {"push-ros-namespace": {"namespace": "rig"}},
            {"node": {"pkg": "mreseat", "exec": "plant", "name": "p"}},
            {"node": {"if": "$(var hw)", "pkg": "mreseat", "exec": "recorder", "name": "r"}},
        ]},
        {"node": {"pkg": "mreseat", "exec": "controller", "name": "c", "unless": "$(var hw)"}},
        {"include": {"file": str(child), "arg": [{"name": "who", "value": "drv"}]}},
        {"executable": {"cmd": "python3 -c 'print(1)'", "name": "helper"}},
    ]})
    actions = parse_launch_file(path).actions
    assert [(a.name, getattr(a, "namespace", None)) for a in actions] == [
        ("p", "/rig"), ("c", ""), ("drv", ""), ("helper", None)]
    assert actions[2].executable == "coil_driver"
    assert isinstance(actions[3], ExecutableAction)
    assert actions[3].cmd == ("python3", "-c", "print(1)")


def test_launch_errors_name_the_problem(tmp_path: Path) -> None:
    with pytest.raises(ConfigError, match=r"launch arguments \['nope'\] are not declared"):
        parse_launch_file(LAUNCH / "demo.launch.yaml", {"nope": "1"})
    with pytest.raises(ConfigError, match=r"launch arguments \['duraton_s', 'nope'\] are not "
                       r"declared .*'foxglove_port'\]; did you mean 'duration_s' for "
                       r"'duraton_s'\? \(mreseat launch demo\.launch\.yaml --show-args"):
        parse_launch_file(LAUNCH / "demo.launch.yaml", {"nope": "1", "duraton_s": "5"})
    with pytest.raises(ConfigError, match=r"launch argument 'bag_path' has no default"):
        parse_launch_file(LAUNCH / "replay.launch.yaml")
    bad = _write(tmp_path, {"launch": [{"timer": {"period": 1}}]})
    with pytest.raises(ConfigError, match=r"entity 'timer' is not supported"):
        parse_launch_file(bad)
    missing = _write(tmp_path, {"launch": [{"node": {"pkg": "mreseat", "exec": "plant",
                                                      "param": [{"from": "nope.yaml"}]}}]})
    with pytest.raises(ConfigError, match=r"parameter file .*nope.yaml.* does not exist"):
        parse_launch_file(missing)
    undefined = _write(tmp_path, {"launch": [{"node": {"pkg": "mreseat", "exec": "$(var x)"}}]})
    with pytest.raises(ConfigError, match=r"\$\(var x\) is undefined"):
        parse_launch_file(undefined)
    with pytest.raises(ConfigError, match=r"has no top-level 'launch:' list"):
        parse_launch_file(_write(tmp_path, {"nodes": []}))


def test_package_share_is_the_source_tree_without_ament() -> None:
    share = find_package_share("mreseat")
    assert (share / "package.xml").is_file()
    assert (share / "launch" / "scenario.launch.yaml").is_file()
    with pytest.raises(ConfigError, match=r"package 'turtlesim' is not found"):
        find_package_share("turtlesim")


def test_hil_takes_the_real_time_arguments_and_remaps_the_command_monitor() -> None:
    hil = parse_launch_file(LAUNCH / "hil.launch.yaml", {
        "driver_command_topic": "/d/sp", "driver_current_topic": "/d/i",
        "driver_current_limit_topic": "/d/lim",
        "prewarm_levels": "true", "realtime_pacing": "busy", "scheduling": "realtime",
        "rate_hz": "500.0", "time_mode": "realtime"})
    plant = next(a for a in hil.actions if a.name == "plant")
    assert isinstance(plant, NodeAction)
    inline = plant.parameters[-1]
    assert isinstance(inline, dict)
    assert inline["prewarm_levels"] is True
    assert inline["realtime_pacing"] == "busy"
    assert inline["rate_hz"] == 500.0
    assert inline["time_mode"] == "realtime"
    assert LAUNCH.parent / "config" / "scheduling_realtime.yaml" in plant.parameters
    # the plant's command monitor (real time) reads the driver's setpoint topic
    assert {(r.from_name, r.to_name) for r in plant.remaps} == {
        ("coil/current", "/d/i"), ("coil/current_cmd", "/d/sp"),
        ("coil/current_limit", "/d/lim")}
    recorder = next(a for a in hil.actions if a.name == "recorder")
    assert {(r.from_name, r.to_name) for r in recorder.remaps} == {
        ("coil/current", "/d/i"), ("coil/current_cmd", "/d/sp"),
        ("coil/current_limit", "/d/lim")}
    # the controller clamps to the driver's declared limit: it follows the remap too
    controller = next(a for a in hil.actions if a.name == "controller")
    assert ("coil/current_limit", "/d/lim") in {(r.from_name, r.to_name)
                                                for r in controller.remaps}
    # with the simulated driver the plant's remaps are the identity
    demo = parse_launch_file(LAUNCH / "scenario.launch.yaml")
    plant = next(a for a in demo.actions if a.name == "plant")
    assert all(r.from_name == r.to_name for r in plant.remaps)


def test_the_stop_order_is_actuation_first_recorder_last() -> None:
    from mreseat.launcher.run import STOP_STAGES, _stage_of

    scenario = parse_launch_file(LAUNCH / "scenario.launch.yaml")
    stages: dict[int, list[str]] = {}
    for action in scenario.actions:
        stages.setdefault(_stage_of(action), []).append(action.name)
    assert stages == {0: ["controller", "coil_driver"], 1: ["excitation", "plant"],
                      2: ["recorder"]}
    assert STOP_STAGES[0] == ("controller", "coil_driver")  # the controller, then the driver
    helper = ExecutableAction(cmd=("true",), name="helper", on_exit_shutdown=False)
    assert _stage_of(helper) == 1


def test_a_launch_file_that_includes_itself_is_a_clear_error(tmp_path: Path) -> None:
    """Issue 12: it recursed until Python's stack ran out (a RecursionError traceback)."""
    a = _write(tmp_path, {"launch": [{"include": {"file": "b.launch.yaml"}}]}, "a.launch.yaml")
    _write(tmp_path, {"launch": [{"include": {"file": "a.launch.yaml"}}]}, "b.launch.yaml")
    with pytest.raises(ConfigError, match=r"a.launch.yaml includes itself: .*a.launch.yaml -> "
                                          r".*b.launch.yaml -> .*a.launch.yaml"):
        parse_launch_file(a)
    self_ = _write(tmp_path, {"launch": [{"include": {"file": "self.launch.yaml"}}]},
                   "self.launch.yaml")
    with pytest.raises(ConfigError, match=r"self\.launch\.yaml includes itself"):
        parse_launch_file(self_)
    # the same file included twice side by side is not a cycle
    _write(tmp_path, {"launch": [{"arg": {"name": "x", "default": "1"}}]}, "leaf.launch.yaml")
    twice = _write(tmp_path, {"launch": [{"include": {"file": "leaf.launch.yaml"}},
                                         {"include": {"file": "leaf.launch.yaml"}}]})
    assert parse_launch_file(twice).actions == ()
