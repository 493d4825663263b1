"""Which implementation ran is visible: the nodes' paths in the launcher's run summary.

The ROS-free report mechanism (:mod:`mreseat.runtime.path_report`) first, then the
scenario graph launched briefly in one process and in one process per node: its
``--json`` summary names the wire serialization and the recorder's write path.
"""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from mreseat.runtime.path_report import (
    PATH_REPORT_DIR_ENV,
    merge_paths,
    read_path_reports,
    write_path_report,
)

FAST = {"recorder": "mcap-append", "wire": "struct"}


def test_path_reports_round_trip(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.delenv(PATH_REPORT_DIR_ENV, raising=False)
    assert write_path_report("/plant", {"wire": "struct"}) is None  # nobody asked
    monkeypatch.setenv(PATH_REPORT_DIR_ENV, str(tmp_path / "reports"))
    assert write_path_report("/plant", {}) is None  # nothing to say
    written = write_path_report("/recorder", {"recorder": "rosbags-writer"})
    assert written is not None
    assert json.loads(written.read_text()) == {"node": "/recorder",
                                               "paths": {"recorder": "rosbags-writer"}}
    (tmp_path / "reports" / "garbage.json").write_text("{not json")
    (tmp_path / "reports" / "list.json").write_text("[1, 2]")
    assert read_path_reports(tmp_path / "reports") == {
        "/recorder": {"recorder": "rosbags-writer"}}


def test_merged_paths_show_nodes_that_differ() -> None:
    assert merge_paths([{"wire": "struct"}, {"wire": "struct", "recorder": "mcap-append"}]) == (
        FAST)
    assert merge_paths([{"wire": "struct"}, {"wire": "rclpy"}]) == {"wire": "rclpy,struct"}
    assert merge_paths([]) == {}


@pytest.mark.ros
@pytest.mark.parametrize("single_process", [True, False], ids=["one-process", "per-node"])
def test_launch_summary_names_the_paths(single_process: bool, tmp_path: Path) -> None:
    pytest.importorskip("rclpy")
    from _ros_harness import launch, ros_env

    result, err = launch("scenario.launch.yaml", {
        "controller": "skyhook", "duration_s": 0.3, "bag_dir": tmp_path, "bag_name": "run",
    }, ros_env(), single_process=single_process)
    assert result["returncode"] == 0, err[-3000:]
    assert result["paths"] == FAST, err[-3000:]
