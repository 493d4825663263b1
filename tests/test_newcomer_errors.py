"""The errors a newcomer meets (issue 14), each a clear message with what to do, exit 2.

A Python without mreseat's dependencies (no ``.venv``), rclpy that cannot be imported (the
wrong Python for the PyPI Jazzy wheels), a second graph on the same ``ROS_DOMAIN_ID``, a bag
path that is a folder of bags, a file inside a bag or another file, and a recorder
``bag_dir`` that is a file or a bag. The undeclared launch argument is in
tests/test_launcher.py, the graph that never connects in tests/test_plant_loop_run.py.
Everything here is ROS-free except the recorder's two refusals (an rclpy context, no graph).
"""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path
from typing import Any

import pytest
from _ros_harness import ROOT

from mreseat.bags.reader import not_a_bag
from mreseat.cli import main
from mreseat.launcher.domain_lock import DomainLock, domain_id
from mreseat.launcher.environment import missing_module_message, ros_import_problem
from mreseat_core.errors import ConfigError, ParameterError


@pytest.fixture
def lock_dir(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Path:
    """The domain locks of this test in a directory of its own (real launches elsewhere on
    the machine are not disturbed, nor do they disturb the test)."""
    directory = tmp_path / "locks"
    directory.mkdir()
    monkeypatch.setenv("MRESEAT_DOMAIN_LOCK_DIR", str(directory))
    return directory


def test_a_second_graph_in_the_same_domain_is_refused_naming_the_first(lock_dir: Path) -> None:
    with DomainLock(7, "pid 4242: mreseat launch demo.launch.yaml"):
        with pytest.raises(ConfigError) as refused:
            DomainLock(7, "pid 1: mreseat launch x").acquire()
        assert str(refused.value) == (
            "another graph runs on ROS_DOMAIN_ID=7 on this host (pid 4242: mreseat launch "
            "demo.launch.yaml): the two graphs would exchange messages and both runs would "
            "break; stop it, or run this graph in another domain, e.g. ROS_DOMAIN_ID=1 "
            "mreseat launch ...")
        # domain 1 free: taken; the suggestion then skips it
        with DomainLock(1, "another domain"), pytest.raises(
                ConfigError, match=r"e\.g\. ROS_DOMAIN_ID=2 mreseat"):
            DomainLock(7, "x").acquire()
    with DomainLock(7, "the first one has ended"):  # released with the holder
        pass


def test_the_lock_goes_with_its_process_however_it_ends(lock_dir: Path) -> None:
    """A holder killed with SIGKILL leaves no stale lock (the kernel drops a flock)."""
    holder = subprocess.Popen(
        [sys.executable, "-c", "import sys, time\n"
         "from mreseat.launcher.domain_lock import DomainLock\n"
         "lock = DomainLock(9, 'pid ?: the holder'); lock.acquire()\n"
         "print('held', flush=True); time.sleep(60)\n"],
        cwd=ROOT, stdout=subprocess.PIPE, text=True,
        env={**_env(), "MRESEAT_DOMAIN_LOCK_DIR": str(lock_dir)})
    try:
        assert holder.stdout is not None
        assert holder.stdout.readline() == "held\n"
        with pytest.raises(ConfigError, match=r"ROS_DOMAIN_ID=9 on this host \(pid \?: the"):
            DomainLock(9, "me").acquire()
    finally:
        holder.kill()
        holder.wait()
    with DomainLock(9, "me"):
        pass


def _env() -> dict[str, str]:
    import os

    return {**os.environ, "PYTHONPATH": str(ROOT)}


def test_mreseat_launch_in_a_taken_domain_exits_2_before_starting_anything(
        lock_dir: Path, monkeypatch: pytest.MonkeyPatch,
        capsys: pytest.CaptureFixture[str]) -> None:
    monkeypatch.setenv("ROS_DOMAIN_ID", "11")
    monkeypatch.setenv("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
    with DomainLock(11, "pid 99: mreseat launch scenario.launch.yaml"):
        assert main(["launch", "demo.launch.yaml", "duration_s:=0.1", "--json"]) == 2
    captured = capsys.readouterr()
    assert "another graph runs on ROS_DOMAIN_ID=11 on this host (pid 99: mreseat launch " \
           "scenario.launch.yaml)" in captured.err
    assert captured.out == ""  # nothing was run


@pytest.mark.parametrize(("text", "expected"), [("", 0), (" 42 ", 42), ("232", 232)])
def test_domain_id_reads_the_environment(text: str, expected: int) -> None:
    assert domain_id({"ROS_DOMAIN_ID": text}) == expected


@pytest.mark.parametrize("text", ["233", "-1", "lab"])
def test_a_bad_domain_id_names_the_value(text: str) -> None:
    with pytest.raises(ConfigError, match=rf"ROS_DOMAIN_ID='{text}' is invalid; expected an "
                                          r"integer in 0\.\.232"):
        domain_id({"ROS_DOMAIN_ID": text})


def test_a_python_without_the_dependencies_says_to_make_the_venv(
        monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]) -> None:
    """``python3 -m mreseat`` with a Python that lacks a dependency: exit 2 and what to do,
    no traceback (the subcommand modules' import raising what Python raises then)."""
    import mreseat.cli as cli

    def without_tqdm() -> Any:
        raise ModuleNotFoundError("No module named 'tqdm'", name="tqdm")

    monkeypatch.setattr(cli, "build_parser", without_tqdm)
    assert main(["--help"]) == 2
    err = capsys.readouterr().err
    assert err.startswith("ERROR: the package 'tqdm' is not installed in this Python "
                          f"(Python 3.11 at {sys.executable}): ")
    assert "run `make demo`" in err
    assert missing_module_message("numpy", (3, 12), "/usr/bin/python3.12") == (
        "the package 'numpy' is not installed in this Python (Python 3.12 at "
        "/usr/bin/python3.12): mreseat runs from its own virtual environment; run `make demo` "
        "(or `make bootstrap`) in the repository: it creates .venv with python3.11 and "
        "installs the pinned packages; then use .venv/bin/mreseat (or `source "
        ".venv/bin/activate`)")


def test_rclpy_missing_or_the_wrong_python_is_said_before_any_node_starts(
        monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]) -> None:
    monkeypatch.setenv("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")  # restored after
    assert ros_import_problem() == ""  # this venv: importable
    monkeypatch.setitem(sys.modules, "rclpy", None)  # import rclpy now raises ImportError
    wrong = ros_import_problem((3, 12), "/usr/bin/python3.12")
    assert wrong.startswith("the ROS 2 Python packages cannot be imported here (Python 3.12 "
                            "at /usr/bin/python3.12: ")
    assert "the PyPI ROS 2 Jazzy wheels are built for Python 3.11 only" in wrong
    assert "source /opt/ros/jazzy/setup.bash" in wrong
    right = ros_import_problem((3, 11), "/x/python3.11")
    assert "built for Python 3.11 only" not in right  # the right Python, just not installed
    assert main(["launch", "demo.launch.yaml", "--json"]) == 2
    assert "ERROR: the ROS 2 Python packages cannot be imported here" in capsys.readouterr().err


def _bag(path: Path) -> Path:
    path.mkdir(parents=True)
    (path / "metadata.yaml").write_text("rosbag2_bagfile_information: {}\n")
    (path / f"{path.name}_0.mcap").write_bytes(b"")
    return path


def test_a_bag_path_of_the_wrong_kind_says_which_path_to_pass(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    bags = tmp_path / "bags"
    run = _bag(bags / "demo_passive_1")
    _bag(bags / "demo_skyhook_2")
    assert not_a_bag(run) == ""
    assert not_a_bag(run / "demo_passive_1_0.mcap") == ""  # a bare .mcap is a bag
    assert not_a_bag(bags) == (f"{str(bags)!r} is a folder of 2 bags, not one bag; expected a "
                               f"bag directory such as {str(bags / 'demo_skyhook_2')!r}")
    assert not_a_bag(run / "metadata.yaml") == (
        f"{str(run / 'metadata.yaml')!r} is a file inside the bag {str(run)!r}; expected the "
        f"bag directory itself: {str(run)!r}")
    notes = tmp_path / "notes.txt"
    notes.write_text("x")
    assert not_a_bag(notes) == f"{str(notes)!r} is a file; expected a rosbag2 directory or a " \
                               ".mcap file"
    empty = tmp_path / "empty"
    empty.mkdir()
    assert "is a directory without metadata.yaml or .mcap; expected" in not_a_bag(empty)
    for path, words in ((bags, "is a folder of 2 bags"), (run / "metadata.yaml", "inside the"),
                        (tmp_path / "missing", "does not exist")):
        assert main(["bag", "info", str(path)]) == 2
        assert words in capsys.readouterr().err
    assert main(["bag", "evaluate", str(bags)]) == 2
    assert "is a folder of 2 bags" in capsys.readouterr().err
    assert main(["report", str(bags), "--out", str(tmp_path / "out")]) == 2
    assert capsys.readouterr().err.strip() == (
        f"ERROR: RUN {str(bags)!r} is a folder of 2 bags, not one bag; expected a bag "
        f"directory such as {str(bags / 'demo_skyhook_2')!r}, or a saved run (.npz from "
        f"`mreseat simulate --save`); RUN... takes several: {str(bags / '*')!r}")


@pytest.mark.ros
@pytest.mark.parametrize("kind", ["file", "bag"])
def test_the_recorder_refuses_a_bag_dir_that_is_a_file_or_a_bag(
        tmp_path: Path, context: Any, kind: str) -> None:
    from mreseat.nodes.recorder_node import RecorderNode

    target = tmp_path / "target"
    if kind == "file":
        target.write_text("x")
        words = rf"output_dir='{target}' is a file; expected the directory that receives"
    else:
        _bag(target)
        words = (rf"output_dir='{target}' is a bag itself; expected the folder that receives "
                 rf"bags, e.g. bag_dir:='{tmp_path}'")
    with pytest.raises(ParameterError, match=words):
        RecorderNode(context=context, use_global_arguments=False,
                     cli_args=["--ros-args", "-p", f"output_dir:={target}"])
