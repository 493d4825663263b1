"""The colcon package ``ros_ws/src/mreseat`` still matches the code after the layout changes.

``ros2 run mreseat <exec>`` runs the setup.py ``console_scripts``; ``mreseat launch`` runs
the same modules (``mreseat.launcher.run.EXECUTABLES``); the colcon package holds symlinks to
every top-level package, so ``colcon build --symlink-install`` installs the tested code.
"""

from __future__ import annotations

import ast
import importlib.util
import tomllib
from pathlib import Path

from test_architecture import LAYERS

ROOT = Path(__file__).resolve().parents[1]
PACKAGE_DIR = ROOT / "ros_ws" / "src" / "mreseat"


def _setup_call() -> ast.Call:
    tree = ast.parse((PACKAGE_DIR / "setup.py").read_text())
    calls = [n for n in ast.walk(tree) if isinstance(n, ast.Call)
             and getattr(n.func, "id", "") == "setup"]
    assert len(calls) == 1
    return calls[0]


def _console_scripts() -> dict[str, str]:
    keyword = next(k for k in _setup_call().keywords if k.arg == "entry_points")
    entry_points = ast.literal_eval(keyword.value)
    return dict(line.replace(" ", "").split("=", 1) for line in entry_points["console_scripts"])


def _module_defines(module: str, name: str) -> bool:
    spec = importlib.util.find_spec(module)
    assert spec is not None, module
    assert spec.origin is not None, module
    tree = ast.parse(Path(spec.origin).read_text())
    return any(isinstance(n, ast.FunctionDef) and n.name == name for n in tree.body)


def test_every_entry_point_names_a_main_function() -> None:
    scripts = _console_scripts()
    assert set(scripts) == {"plant", "coil_driver", "excitation", "recorder", "controller",
                            "foxglove_bridge"}
    for exe, target in scripts.items():
        module, _, function = target.partition(":")
        assert _module_defines(module, function), f"{exe} = {target}: no {function}() there"


def test_the_launcher_runs_the_modules_of_the_entry_points() -> None:
    from mreseat.launcher.run import EXECUTABLES

    scripts = _console_scripts()
    assert {exe: target.partition(":")[0] for exe, target in scripts.items()} == EXECUTABLES


def test_the_colcon_package_links_every_top_level_package() -> None:
    for package in LAYERS:
        link = PACKAGE_DIR / package
        assert link.is_symlink(), f"ros_ws/src/mreseat/{package} is not a symlink"
        assert link.resolve() == (ROOT / package).resolve()
    packages_kw = next(k for k in _setup_call().keywords if k.arg == "packages")
    patterns = ast.literal_eval(next(k for k in packages_kw.value.keywords
                                     if k.arg == "include").value)
    project = tomllib.loads((ROOT / "pyproject.toml").read_text())
    assert sorted(patterns) == sorted(project["tool"]["setuptools"]["packages"]["find"]["include"])
    assert project["project"]["scripts"]["mreseat"] == "mreseat.cli:main"
