"""mreseat.runtime.discovery: LOCALHOST unless the network is asked for (issue 12)."""

from __future__ import annotations

import pytest

from mreseat.runtime.discovery import apply_discovery_default, require_discovery_range
from mreseat_core.errors import ParameterError


def test_unset_means_this_host_only() -> None:
    env: dict[str, str] = {}
    assert apply_discovery_default(env) == "localhost"
    assert env == {"ROS_AUTOMATIC_DISCOVERY_RANGE": "LOCALHOST"}  # ROS's default: SUBNET


@pytest.mark.parametrize("value", ["SUBNET", "subnet", "LOCALHOST", "OFF", "SYSTEM_DEFAULT"])
def test_an_explicit_environment_is_kept(value: str) -> None:
    env = {"ROS_AUTOMATIC_DISCOVERY_RANGE": value}
    assert apply_discovery_default(env) == value.lower()
    assert env == {"ROS_AUTOMATIC_DISCOVERY_RANGE": value}


def test_the_launch_option_wins_and_the_legacy_variable_counts() -> None:
    env = {"ROS_AUTOMATIC_DISCOVERY_RANGE": "LOCALHOST", "ROS_LOCALHOST_ONLY": "1"}
    assert apply_discovery_default(env, "subnet") == "subnet"
    assert env == {"ROS_AUTOMATIC_DISCOVERY_RANGE": "SUBNET"}
    legacy = {"ROS_LOCALHOST_ONLY": "1"}
    assert apply_discovery_default(legacy) == "localhost"
    assert legacy == {"ROS_LOCALHOST_ONLY": "1"}


def test_a_bad_value_is_an_error_not_the_subnet() -> None:
    with pytest.raises(ParameterError, match=r"discovery range 'lan' is invalid; expected one "
                                             r"of \['localhost', 'subnet'"):
        apply_discovery_default({"ROS_AUTOMATIC_DISCOVERY_RANGE": "lan"})
    with pytest.raises(ParameterError, match="'everywhere' is invalid"):
        require_discovery_range("everywhere")


def test_a_node_started_without_a_range_discovers_this_host_only(tmp_path) -> None:  # type: ignore[no-untyped-def]
    """The entry point (``run_node``) sets LOCALHOST: a node started with no discovery
    variable at all reports it (a child process prints its environment once rclpy is up)."""
    import os
    import subprocess
    import sys

    pytest.importorskip("rclpy")
    env = {k: v for k, v in os.environ.items()
           if k not in ("ROS_AUTOMATIC_DISCOVERY_RANGE", "ROS_LOCALHOST_ONLY")}
    env["ROS_DOMAIN_ID"] = "177"
    code = ("import os, sys\n"
            "from mreseat.runtime import spin\n"
            "class Probe:\n"
            "    def __init__(self):\n"
            "        print('range', os.environ.get('ROS_AUTOMATIC_DISCOVERY_RANGE'), flush=True)\n"
            "        raise SystemExit(0)\n"
            "sys.exit(spin.run_node(Probe, []))\n")
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True,
                         timeout=60, check=False)
    assert "range LOCALHOST" in out.stdout, out.stdout + out.stderr
    bad = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         env={**env, "ROS_AUTOMATIC_DISCOVERY_RANGE": "lan"}, timeout=60,
                         check=False)
    assert bad.returncode == 2, bad.stderr
    assert "discovery range 'lan' is invalid" in bad.stderr


@pytest.mark.parametrize(("option", "expected"), [((), "LOCALHOST"),
                                                   (("--discovery", "subnet"), "SUBNET")])
def test_mreseat_launch_passes_the_range_to_every_process(tmp_path, option: tuple[str, ...],  # type: ignore[no-untyped-def]
                                                          expected: str) -> None:
    import json
    import os
    import subprocess
    import sys

    launch = tmp_path / "env.launch.yaml"
    launch.write_text(
        "launch:\n- executable:\n    cmd: sh -c 'echo range=$ROS_AUTOMATIC_DISCOVERY_RANGE'\n"
        "    name: probe\n    output: screen\n")
    env = {k: v for k, v in os.environ.items()
           if k not in ("ROS_AUTOMATIC_DISCOVERY_RANGE", "ROS_LOCALHOST_ONLY")}
    out = subprocess.run([sys.executable, "-m", "mreseat", "launch", str(launch), *option,
                          "--json", "--timeout-s", "20"], env=env, capture_output=True,
                         text=True, timeout=60, check=False)
    assert f"range={expected}" in out.stdout + out.stderr, out.stdout + out.stderr
    summary = json.loads([line for line in out.stdout.splitlines() if line.startswith("{")][-1])
    assert summary["discovery"] == expected.lower()
