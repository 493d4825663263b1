"""What a newcomer's Python is missing for a graph, said with what to do (no ROS import at
module level).

The graph needs rclpy and the message packages: on this project's development set-up the
pinned ROS 2 Jazzy wheels from PyPI in the ``.venv`` that ``make demo`` creates (built for
Python 3.11 only), on a robot a sourced Jazzy install. Run from another Python (the
system's, a 3.12 venv, a shell that never sourced ROS) ``import rclpy`` fails deep inside a
node process with a traceback; :func:`ros_import_problem` turns that into one sentence
before anything is started (``mreseat launch`` exits 2 with it), and
:func:`missing_module_message` does the same for any missing dependency of the command line
itself (``python3 -m mreseat`` outside the ``.venv``).
"""

from __future__ import annotations

import sys

__all__ = ["MIN_PYTHON", "ROS_PYTHON", "missing_module_message", "ros_import_problem"]

MIN_PYTHON = (3, 11)
"""The oldest Python mreseat runs on (pyproject's ``requires-python``)."""

ROS_PYTHON = (3, 11)
"""The Python the pinned PyPI ROS 2 Jazzy wheels (``ros-rclpy==7.1.6``) are built for."""

_SET_UP = ("run `make demo` (or `make bootstrap`) in the repository: it creates .venv with "
           "python3.11 and installs the pinned packages; then use .venv/bin/mreseat (or "
           "`source .venv/bin/activate`)")


def _python(version: tuple[int, int], executable: str) -> str:
    return f"Python {version[0]}.{version[1]} at {executable}"


def missing_module_message(module: str, version: tuple[int, int] | None = None,
                           executable: str | None = None) -> str:
    """``module`` (a dependency of mreseat) is not installed in this Python."""
    here = _python(version or sys.version_info[:2], executable or sys.executable)
    return (f"the package {module!r} is not installed in this Python ({here}): mreseat runs "
            f"from its own virtual environment; {_SET_UP}")


def ros_import_problem(version: tuple[int, int] | None = None,
                       executable: str | None = None) -> str:
    """'' when ``import rclpy`` works here, else why not and what to do."""
    try:
        import rclpy  # noqa: F401
    except ImportError as err:
        version = version or sys.version_info[:2]
        here = _python(version, executable or sys.executable)
        wrong = (f"; the PyPI ROS 2 Jazzy wheels are built for Python "
                 f"{ROS_PYTHON[0]}.{ROS_PYTHON[1]} only" if version != ROS_PYTHON else "")
        return (f"the ROS 2 Python packages cannot be imported here ({here}: {err}){wrong}; "
                f"{_SET_UP}; on a ROS 2 Jazzy install, `source /opt/ros/jazzy/setup.bash` "
                "first")
    return ""
