"""The import rule of docs/architecture.md, enforced on every module (AST, all imports).

Packages sit in layers; a module may import its own package and packages of a lower layer,
never one of the same or a higher layer. Imports inside functions count as much as
top-level ones (they only hide an edge from the interpreter, not from a maintainer), and no
two modules may import each other, directly or through others. Below the ROS layer no module
imports rclpy or a message package.
"""

from __future__ import annotations

import ast
import json
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]

LAYERS: dict[str, int] = {
    "mreseat_core": 0,
    "mreseat_iso2631": 1,
    "mreseat_msgs_py": 1,
    "mreseat_plant": 2,
    "mreseat_control": 3,
    "mreseat_design": 3,
    "mreseat_study": 4,
    "mreseat": 5,
}
"""Layer of each package (docs/architecture.md, "The import rule")."""

ROS_MODULES = ("rclpy", "rosidl_runtime_py", "builtin_interfaces", "std_msgs", "geometry_msgs",
               "sensor_msgs", "trajectory_msgs", "diagnostic_msgs", "lifecycle_msgs",
               "rcl_interfaces", "rosgraph_msgs", "std_srvs")
ROS_FREE_PACKAGES = ("mreseat_core", "mreseat_iso2631", "mreseat_plant", "mreseat_design",
                     "mreseat_control", "mreseat_study")
"""The libraries: never rclpy or a message package. ``mreseat_msgs_py`` is the ROS boundary's
contract (it converts to and from the standard message types), so only its topic table is
required to be ROS-free; ``mreseat`` is the ROS application, except for the plant node's
logic (``mreseat.plant_loop``), kept ROS-free so that it is tested without ROS."""
ROS_FREE_MODULES = ("mreseat_msgs_py.topics", "mreseat.plant_loop", "mreseat.recording",
                    "mreseat.runtime.timer_slack", "mreseat.runtime.path_report",
                    "mreseat.runtime.parent_watch", "mreseat.runtime.discovery",
                    "mreseat.runtime.lifecycle_states", "mreseat.launcher.lifecycle_plan",
                    "mreseat.launcher.progress", "mreseat.launcher.domain_lock",
                    "mreseat.launcher.processes",
                    "mreseat.actuation", "mreseat.report", "mreseat.live",
                    "mreseat.runtime.input_guard")
"""Modules (a package: with its submodules) outside ``ROS_FREE_PACKAGES`` that are ROS-free."""


def _ros_free(module: str) -> bool:
    return _package(module) in ROS_FREE_PACKAGES or any(
        module == m or module.startswith(f"{m}.") for m in ROS_FREE_MODULES)


def _module_name(path: Path) -> str:
    parts = list(path.relative_to(ROOT).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


def _modules() -> dict[str, Path]:
    found: dict[str, Path] = {}
    for package in LAYERS:
        for path in sorted((ROOT / package).rglob("*.py")):
            found[_module_name(path)] = path
    return found


MODULES = _modules()


def _imports(name: str, path: Path) -> set[str]:
    """Every module ``name`` imports, resolved to the longest known module name."""
    tree = ast.parse(path.read_text(), filename=str(path))
    is_package = path.name == "__init__.py"
    targets: set[str] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            targets.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = name.split(".")
                base = base[: len(base) - node.level + (1 if is_package else 0)]
                module = ".".join([*base, node.module] if node.module else base)
            else:
                module = node.module or ""
            targets.add(module)
            targets.update(f"{module}.{alias.name}" for alias in node.names)
        elif (isinstance(node, ast.Call) and getattr(node.func, "attr", "") == "import_module"
              and node.args and isinstance(node.args[0], ast.Constant)
              and isinstance(node.args[0].value, str)):
            targets.add(node.args[0].value)  # importlib.import_module("rclpy") counts too
    resolved: set[str] = set()
    for target in targets:
        parts = target.split(".")
        while parts and ".".join(parts) not in MODULES:
            parts.pop()
        if parts:
            resolved.add(".".join(parts))
        else:
            resolved.add(target)
    resolved.discard(name)
    return resolved


GRAPH = {name: _imports(name, path) for name, path in MODULES.items()}


def _package(module: str) -> str:
    return module.split(".")[0]


def test_the_walk_sees_every_package_and_function_level_imports() -> None:
    assert {_package(m) for m in MODULES} == set(LAYERS)
    # the walk must see imports inside functions (mreseat.cli.demo imports lazily)
    lazy = [m for m, path in MODULES.items()
            if any(isinstance(n, ast.FunctionDef) and any(
                isinstance(s, ast.ImportFrom) for s in ast.walk(n))
                for n in ast.walk(ast.parse(path.read_text())))]
    assert lazy, "no function-level import found: the walk would miss them"


def test_packages_import_only_downward() -> None:
    upward = []
    for module, targets in GRAPH.items():
        own = LAYERS[_package(module)]
        for target in targets:
            package = _package(target)
            if package in LAYERS and package != _package(module) and LAYERS[package] >= own:
                upward.append(f"{module} -> {target} (layer {own} -> {LAYERS[package]})")
    assert not upward, "imports that do not go downward:\n" + "\n".join(sorted(upward))


def _cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """Strongly connected components of more than one node (Tarjan's algorithm)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    cycles: list[list[str]] = []

    def visit(node: str) -> None:
        index[node] = low[node] = len(index)
        stack.append(node)
        on_stack.add(node)
        for succ in sorted(graph.get(node, ())):
            if succ not in index:
                visit(succ)
                low[node] = min(low[node], low[succ])
            elif succ in on_stack:
                low[node] = min(low[node], index[succ])
        if low[node] == index[node]:
            component = []
            while True:
                member = stack.pop()
                on_stack.discard(member)
                component.append(member)
                if member == node:
                    break
            if len(component) > 1:
                cycles.append(sorted(component))

    for node in sorted(graph):
        if node not in index:
            visit(node)
    return cycles


def test_no_import_cycles() -> None:
    internal = {m: {t for t in ts if t in MODULES} for m, ts in GRAPH.items()}
    cycles = _cycles(internal)
    assert not cycles, "import cycles:\n" + "\n".join(" <-> ".join(c) for c in cycles)


def test_the_cycle_finder_finds_a_cycle() -> None:
    assert _cycles({"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}) == [["a", "b", "c"]]


@pytest.mark.parametrize("module", sorted(m for m in MODULES if _ros_free(m)))
def test_no_ros_in_the_libraries(module: str) -> None:
    ros = sorted(t for t in GRAPH[module] if t.split(".")[0] in ROS_MODULES)
    assert not ros, f"{module} imports {ros}; only mreseat and mreseat_msgs_py may import ROS"


def _subpackage(module: str) -> str:
    """``mreseat.cli.demo`` -> ``mreseat.cli``; a top-level module is its own unit."""
    parts = module.split(".")
    if len(parts) >= 3 or (len(parts) == 2 and (ROOT / parts[0] / parts[1]).is_dir()):
        return ".".join(parts[:2])
    return module


def test_no_cycles_between_subpackages() -> None:
    """``mreseat.cli`` and ``mreseat.launcher`` (say) may not import each other."""
    edges: dict[str, set[str]] = {}
    for module, targets in GRAPH.items():
        source = _subpackage(module)
        for target in targets:
            if target in MODULES and _subpackage(target) != source:
                edges.setdefault(source, set()).add(_subpackage(target))
    cycles = _cycles(edges)
    assert not cycles, "subpackages in a cycle:\n" + "\n".join(" <-> ".join(c) for c in cycles)


def test_a_planted_upward_import_is_caught(tmp_path: Path) -> None:
    """The walk is not vacuous: an upward edge written inside a function is found."""
    source = "def f():\n    from mreseat.cli import main\n    return main\n"
    path = tmp_path / "probe.py"
    path.write_text(source)
    assert "mreseat.cli" in _imports("mreseat_core.probe", path)
    path.write_text("import importlib\nimportlib.import_module('rclpy')\n")
    assert "rclpy" in _imports("mreseat_core.probe", path)


def _imported_after(statement: str) -> set[str]:
    """The modules loaded by ``statement`` in a fresh interpreter."""
    code = f"import sys, json\n{statement}\nprint(json.dumps(sorted(sys.modules)))"
    out = subprocess.run([sys.executable, "-c", code], check=True, capture_output=True,
                         text=True, cwd=ROOT).stdout
    return set(json.loads(out))


def test_every_library_module_imports_without_ros() -> None:
    """The walk's module names are real modules, and importing all of them loads no ROS."""
    names = sorted(m for m in MODULES if _ros_free(m)
                   and not m.endswith("__main__") and "figures" not in m)
    loaded = _imported_after("\n".join(f"import {name}" for name in names))
    assert set(names) <= loaded
    assert not {m for m in loaded if m.split(".")[0] in ROS_MODULES}


def test_a_controller_does_not_load_the_simulation_stack() -> None:
    loaded = _imported_after("import mreseat_control.skyhook")
    assert "mreseat_control.skyhook" in loaded
    stack = sorted(m for m in loaded if m.startswith("mreseat_plant.simulation"))
    assert not stack, f"importing mreseat_control.skyhook loads {stack}"
    assert "scipy" not in loaded


MAX_MODULE_LINES = 600
"""One concept per file: a module that grows past this has more than one (issue 10)."""


def test_no_module_is_longer_than_one_concept() -> None:
    long = sorted(f"{m}: {n} lines" for m, path in MODULES.items()
                  if (n := len(path.read_text().splitlines())) > MAX_MODULE_LINES)
    assert not long, f"modules over {MAX_MODULE_LINES} lines:\n" + "\n".join(long)
