"""Every number of ``mreseat demo --json`` equals the tree before the layered redesign (issue 10).

``tests/data/demo_json_before_issue10.json`` is the output of ``mreseat demo --json`` at commit
70cd98f (the last commit before the redesign), bit-identical in two runs there. A refactor
must not change a number: each ``ours`` agrees to 1e-12 relative. The graph-vs-offline
deviations are round-off (about 1e-13 m/s^2) and are held to 1e-12 m/s^2 absolute instead
(the issue's own bound for them is 1e-9).
"""

from __future__ import annotations

import json
import math
import subprocess
import sys
from pathlib import Path

import pytest
from _ros_harness import ROOT, ros_env

REFERENCE = Path(__file__).resolve().parent / "data" / "demo_json_before_issue10.json"


def _key(row: dict[str, object]) -> tuple[object, ...]:
    return (row["table"], row["case"], row["quantity"])


@pytest.mark.ros
@pytest.mark.slow
def test_demo_json_equals_the_tree_before_the_redesign(tmp_path: Path) -> None:
    """The whole demo, graph stage included: also the test of that stage (its three lock-step
    runs recorded, each equal to the offline simulation to 1e-12 m/s^2 below)."""
    pytest.importorskip("rclpy")
    env = ros_env()  # this worker's own domain range: never one a test beside it uses
    out = subprocess.run([sys.executable, "-m", "mreseat", "demo", "--json", "--no-figures",
                          "--bags", str(tmp_path), "--domain-id", env["ROS_DOMAIN_ID"]],
                         env=env, cwd=ROOT, capture_output=True, text=True, timeout=300,
                         check=True).stdout
    rows = json.loads(out)
    bags = sorted(p.name.split("_")[1] for p in tmp_path.iterdir()
                  if (p / "metadata.yaml").is_file())
    assert bags == ["passive", "psofnn", "skyhook"]  # each graph run recorded, in --bags
    graph_rows = [r for r in rows if r["quantity"] == "graph_vs_offline_head_max_abs_m_s2"]
    assert len(graph_rows) == 3, graph_rows  # passive, skyhook, PSO-FNN
    assert all(r["ours"] < 1e-9 for r in graph_rows), graph_rows
    reference = json.loads(REFERENCE.read_text())
    assert [_key(r) for r in rows] == [_key(r) for r in reference]
    differences = []
    for row, ref in zip(rows, reference, strict=True):
        assert (row["unit"], row["thesis"]) == (ref["unit"], ref["thesis"]), _key(row)
        ours, expected = row["ours"], ref["ours"]
        if isinstance(expected, float) and isinstance(ours, float):
            round_off = str(row["quantity"]).startswith("graph_vs_offline")
            if not math.isclose(ours, expected, rel_tol=0.0 if round_off else 1e-12,
                                abs_tol=1e-12 if round_off else 0.0):
                differences.append(f"{_key(row)}: {ours!r} != {expected!r}")
        elif ours != expected:
            differences.append(f"{_key(row)}: {ours!r} != {expected!r}")
    assert not differences, "\n".join(differences)
