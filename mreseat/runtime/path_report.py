"""Which implementation paths the nodes took, carried from their processes to the launcher.

Some per-message work has a fast path and a library fallback: the CDR packers of
:mod:`mreseat_msgs_py.wire` (``struct``) or rclpy's serialization (``rclpy``), the
recorder's direct MCAP appending (``mcap-append``) or rosbags' ``Writer.write``
(``rosbags-writer``). A node records its choice in
:attr:`mreseat.runtime.graph_node.GraphNode.paths`; the launcher's run summary shows them
merged (``"paths": {"wire": "struct", "recorder": "mcap-append"}``). In a single-process
launch the launcher reads the nodes directly; a node process started by the launcher finds
a directory in ``MRESEAT_PATH_REPORT_DIR`` and writes its paths there as one JSON file when
it ends (:func:`write_path_report`), which the launcher reads after the processes stopped
(:func:`read_path_reports`).

No rclpy import: the launcher's multi-process mode uses it.
"""

from __future__ import annotations

import json
import os
import sys
from collections.abc import Iterable, Mapping
from pathlib import Path

__all__ = ["PATH_REPORT_DIR_ENV", "merge_paths", "read_path_reports", "write_path_report"]

PATH_REPORT_DIR_ENV = "MRESEAT_PATH_REPORT_DIR"


def write_path_report(node_name: str, paths: Mapping[str, str]) -> Path | None:
    """Write ``paths`` of node ``node_name`` into ``$MRESEAT_PATH_REPORT_DIR``.

    Returns the file written, or None when the variable is unset, ``paths`` is empty or the
    file cannot be written (said on stderr: a missing report must not fail the node).
    """
    directory = os.environ.get(PATH_REPORT_DIR_ENV, "")
    if not directory or not paths:
        return None
    path = Path(directory) / f"{os.getpid()}.json"
    partial = path.with_suffix(".part")
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        partial.write_text(json.dumps({"node": node_name, "paths": dict(paths)}))
        partial.replace(path)  # the launcher never reads half a file
    except OSError as err:
        print(f"WARNING: cannot write the path report {str(path)!r}: {err}", file=sys.stderr)
        return None
    return path


def read_path_reports(directory: Path) -> dict[str, dict[str, str]]:
    """The reports in ``directory`` by node name (unreadable or malformed files skipped)."""
    reports: dict[str, dict[str, str]] = {}
    for path in sorted(directory.glob("*.json")):
        try:
            report = json.loads(path.read_text())
        except (OSError, ValueError):
            continue
        if not isinstance(report, dict) or not isinstance(report.get("paths"), dict):
            continue
        name = str(report.get("node", path.stem))
        reports[name] = {str(k): str(v) for k, v in report["paths"].items()}
    return reports


def merge_paths(reports: Iterable[Mapping[str, str]]) -> dict[str, str]:
    """One path per kind over several nodes' ``paths``; nodes that differ give
    ``"a,b"`` (the sorted distinct paths)."""
    seen: dict[str, set[str]] = {}
    for paths in reports:
        for kind, path in paths.items():
            seen.setdefault(kind, set()).add(path)
    return {kind: ",".join(sorted(found)) for kind, found in sorted(seen.items())}
