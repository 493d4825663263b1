"""Closed to strangers by default: which hosts a node of the graph discovers (ROS-free).

ROS 2 Jazzy discovers every participant on the subnet (``ROS_AUTOMATIC_DISCOVERY_RANGE``
unset means ``SUBNET``): any process in the same ``ROS_DOMAIN_ID`` on the network can then
publish ``coil/current_cmd`` and drive the coil (issue 12: 600 of 600 such commands were
obeyed). Every mreseat entry point (each node's ``main``, ``mreseat launch``, the demo)
therefore calls :func:`apply_discovery_default` before ``rclpy.init``: with no choice made
it limits discovery to this host (``LOCALHOST``). The network is opened only on request:

- ``mreseat launch ... --discovery subnet`` (or ``system_default`` / ``off``), which the
  launcher passes to every node process through the environment, or
- an explicit ``ROS_AUTOMATIC_DISCOVERY_RANGE`` in the environment (the ROS way; a user who
  exported it asked for it), or a legacy ``ROS_LOCALHOST_ONLY=1``.

Discovery is not access control: on an open network use SROS2 (``docs/node_graph.md``,
"Running on two computers").
"""

from __future__ import annotations

import os
from collections.abc import MutableMapping
from typing import Literal, get_args

from mreseat_core.errors import ParameterError

__all__ = ["DISCOVERY_ENV", "DISCOVERY_RANGES", "DiscoveryRange", "apply_discovery_default",
           "require_discovery_range"]

DiscoveryRange = Literal["localhost", "subnet", "system_default", "off"]
DISCOVERY_RANGES: tuple[DiscoveryRange, ...] = get_args(DiscoveryRange)
"""The values of ``ROS_AUTOMATIC_DISCOVERY_RANGE`` (lower case; ROS reads them upper case)."""

DISCOVERY_ENV = "ROS_AUTOMATIC_DISCOVERY_RANGE"


def require_discovery_range(value: str) -> DiscoveryRange:
    """``value`` as a :data:`DiscoveryRange` (any case), else a ParameterError naming it."""
    lowered = value.strip().lower()
    for choice in DISCOVERY_RANGES:
        if lowered == choice:
            return choice
    msg = f"discovery range {value!r} is invalid; expected one of {list(DISCOVERY_RANGES)}"
    raise ParameterError(msg)


def apply_discovery_default(environ: MutableMapping[str, str] | None = None,
                            requested: str | None = None) -> DiscoveryRange:
    """Set the discovery range in ``environ`` (default ``os.environ``) and return it.

    ``requested`` (a launch option) wins; else an explicit ``ROS_AUTOMATIC_DISCOVERY_RANGE``
    (or ``ROS_LOCALHOST_ONLY=1``) is kept; else ``LOCALHOST`` is set. A malformed value in
    the environment is an error, not silently the subnet.
    """
    env = os.environ if environ is None else environ
    if requested is not None:
        choice = require_discovery_range(requested)
        env[DISCOVERY_ENV] = choice.upper()
        env.pop("ROS_LOCALHOST_ONLY", None)
        return choice
    present = env.get(DISCOVERY_ENV, "")
    if present:
        return require_discovery_range(present)
    if env.get("ROS_LOCALHOST_ONLY", "") == "1":
        return "localhost"
    env[DISCOVERY_ENV] = "LOCALHOST"
    return "localhost"
