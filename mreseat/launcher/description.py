"""Parse the subset of the ROS 2 YAML launch format the mreseat graphs use (no ROS needed).

Supported entities (``launch:`` list), with the attribute names of ``ros2 launch``'s YAML
frontend so the same files work on a real Jazzy install:

- ``arg``: ``name``, ``default``, ``description`` (override with ``name:=value``);
- ``let``: ``name``, ``value``;
- ``node``: ``pkg``, ``exec``, ``name``, ``namespace``, ``param`` (list of ``{name, value}`` or
  ``{from: file.yaml}``), ``remap`` (list of ``{from, to}``), ``ros_args``, ``args``,
  ``output``, ``on_exit: shutdown``;
- ``executable``: ``cmd``, ``name``, ``output``, ``on_exit`` (any other process);
- ``include``: ``file``, ``arg`` (list of ``{name, value}``);
- ``group``: ``scoped``, children in ``launch``-style list, and ``push-ros-namespace``
  (``namespace``) entities inside it;
- every entity takes ``if`` / ``unless``.

Substitutions: ``$(var name)``, ``$(env NAME [default])``, ``$(find-pkg-share pkg)``,
``$(dirname)``. Parameter values produced by a substitution are type-inferred with YAML, as
``launch_ros`` does (``"1000"`` becomes an integer).
"""

from __future__ import annotations

import difflib
import os
import re
import shlex
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml

from mreseat_core.errors import ConfigError

__all__ = [
    "ExecutableAction",
    "LaunchDescription",
    "NodeAction",
    "Remap",
    "find_package_share",
    "parse_launch_file",
    "resolve_launch_file",
]

_SUBST = re.compile(r"\$\(([a-z-]+)((?:\s+[^)]*)?)\)")
PACKAGE_NAME = "mreseat"


def find_package_share(package: str) -> Path:
    """Share directory of ``package``: the ament index if ROS knows it, else the source tree.

    In this repository the ``mreseat`` package's share content (``launch/``, ``config/``)
    lives in ``ros_ws/src/mreseat``.
    """
    try:
        from ament_index_python.packages import get_package_share_directory

        return Path(get_package_share_directory(package))
    except Exception:
        pass
    if package == PACKAGE_NAME:
        return Path(__file__).resolve().parents[2] / "ros_ws" / "src" / PACKAGE_NAME
    msg = f"package {package!r} is not found (no ament index entry); expected {PACKAGE_NAME!r}"
    raise ConfigError(msg)


@dataclass(frozen=True, slots=True)
class Remap:
    """One topic/service remapping ``from_name:=to_name``."""

    from_name: str
    to_name: str


@dataclass(frozen=True, slots=True)
class NodeAction:
    """A ``node`` entity after substitution."""

    package: str
    executable: str
    name: str
    namespace: str
    parameters: tuple[Path | dict[str, Any], ...]
    """In order: parameter files and inline ``{name: value}`` blocks."""
    remaps: tuple[Remap, ...]
    ros_args: tuple[str, ...]
    args: tuple[str, ...]
    on_exit_shutdown: bool
    output: str = "screen"

    def ros_arguments(self, params_files: list[Path]) -> list[str]:
        """``--ros-args`` list for this node, given the files holding its parameters."""
        out = ["--ros-args", "-r", f"__node:={self.name}"]
        if self.namespace:
            out += ["-r", f"__ns:={self.namespace}"]
        for remap in self.remaps:
            out += ["-r", f"{remap.from_name}:={remap.to_name}"]
        for path in params_files:
            out += ["--params-file", str(path)]
        out += list(self.ros_args)
        return out


@dataclass(frozen=True, slots=True)
class ExecutableAction:
    """An ``executable`` entity: any command, run as its own process."""

    cmd: tuple[str, ...]
    name: str
    on_exit_shutdown: bool
    output: str = "screen"


@dataclass(frozen=True, slots=True)
class LaunchDescription:
    """What a launch file starts, in order."""

    actions: tuple[NodeAction | ExecutableAction, ...]
    arguments: Mapping[str, str] = field(default_factory=dict)


class _Context:
    def __init__(self, path: Path, overrides: Mapping[str, str],
                 includes: tuple[Path, ...] = ()) -> None:
        self.path = path
        self.variables: dict[str, str] = {}
        self.overrides = dict(overrides)
        self.namespace = ""
        self.includes = (*includes, path.resolve())
        """The chain of launch files that included this one, this one last."""

    def substitute(self, text: str) -> str:
        def replace(match: re.Match[str]) -> str:
            kind, rest = match.group(1), match.group(2).split()
            if kind == "var":
                if not rest or rest[0] not in self.variables:
                    msg = (
                        f"{self.path}: $(var {' '.join(rest)}) is undefined; "
                        f"defined: {sorted(self.variables)}"
                    )
                    raise ConfigError(msg)
                return self.variables[rest[0]]
            if kind == "env":
                if not rest:
                    msg = f"{self.path}: $(env) needs a variable name"
                    raise ConfigError(msg)
                default = " ".join(rest[1:]) if len(rest) > 1 else None
                value = os.environ.get(rest[0], default)
                if value is None:
                    msg = f"{self.path}: environment variable {rest[0]!r} is not set"
                    raise ConfigError(msg)
                return value
            if kind == "find-pkg-share":
                return str(find_package_share(rest[0] if rest else ""))
            if kind == "dirname":
                return str(self.path.parent)
            msg = f"{self.path}: substitution $({kind}) is not supported"
            raise ConfigError(msg)

        return _SUBST.sub(replace, text)

    def value(self, raw: Any) -> Any:
        """Substitute in strings (recursively in lists); YAML-infer a substituted string."""
        if isinstance(raw, str):
            if "$(" not in raw:
                return raw
            text = self.substitute(raw)
            try:
                return yaml.safe_load(text) if text.strip() else text
            except yaml.YAMLError:
                return text
        if isinstance(raw, list):
            return [self.value(v) for v in raw]
        return raw

    def text(self, raw: Any, what: str) -> str:
        if raw is None:
            return ""
        if not isinstance(raw, str | int | float | bool):
            msg = f"{self.path}: {what}={raw!r} is invalid; expected a string"
            raise ConfigError(msg)
        return self.substitute(str(raw))


def _truthy(value: str, where: str) -> bool:
    lowered = value.strip().lower()
    if lowered in ("true", "1", "yes"):
        return True
    if lowered in ("false", "0", "no", ""):
        return False
    msg = f"{where}: condition {value!r} is invalid; expected true or false"
    raise ConfigError(msg)


def _entities(raw: Any, ctx: _Context, out: list[NodeAction | ExecutableAction]) -> None:
    if not isinstance(raw, list):
        msg = f"{ctx.path}: expected a list of entities, got {type(raw).__name__}"
        raise ConfigError(msg)
    for entry in raw:
        if not isinstance(entry, dict) or len(entry) != 1:
            msg = f"{ctx.path}: entity {entry!r} is invalid; expected a one-key mapping"
            raise ConfigError(msg)
        ((kind, body),) = entry.items()
        if kind == "group":
            _group(body, ctx, out)
            continue
        body = body or {}
        if not isinstance(body, dict):
            msg = f"{ctx.path}: {kind} body {body!r} is invalid; expected a mapping"
            raise ConfigError(msg)
        if "if" in body and not _truthy(ctx.text(body["if"], "if"), str(ctx.path)):
            continue
        if "unless" in body and _truthy(ctx.text(body["unless"], "unless"), str(ctx.path)):
            continue
        if kind == "arg":
            name = ctx.text(body.get("name"), "arg name")
            if name in ctx.overrides:
                ctx.variables[name] = ctx.overrides[name]
            elif "default" in body:
                ctx.variables[name] = ctx.text(body["default"], f"arg {name} default")
            else:
                msg = f"{ctx.path}: launch argument {name!r} has no default and was not given"
                raise ConfigError(msg)
        elif kind == "let":
            ctx.variables[ctx.text(body.get("name"), "let name")] = ctx.text(
                body.get("value"), "let value"
            )
        elif kind == "node":
            out.append(_node(body, ctx))
        elif kind == "executable":
            cmd = ctx.text(body.get("cmd"), "executable cmd")
            if not cmd:
                msg = f"{ctx.path}: executable needs a cmd"
                raise ConfigError(msg)
            out.append(
                ExecutableAction(
                    cmd=tuple(shlex.split(cmd)),
                    name=ctx.text(body.get("name"), "executable name") or shlex.split(cmd)[0],
                    on_exit_shutdown=ctx.text(body.get("on_exit"), "on_exit") == "shutdown",
                    output=ctx.text(body.get("output"), "output") or "screen",
                )
            )
        elif kind == "include":
            _include(body, ctx, out)
        elif kind in ("push-ros-namespace", "push_ros_namespace"):
            ns = ctx.text(body.get("namespace"), "push-ros-namespace namespace").strip("/")
            ctx.namespace = f"{ctx.namespace}/{ns}" if ns else ctx.namespace
        else:
            msg = (
                f"{ctx.path}: entity {kind!r} is not supported; expected arg, let, node, "
                "executable, group or push-ros-namespace"
            )
            raise ConfigError(msg)


def _include(body: dict[str, Any], ctx: _Context,
             out: list[NodeAction | ExecutableAction]) -> None:
    """An ``include`` of another YAML launch file with ``arg: [{name, value}]`` overrides."""
    path = Path(ctx.text(body.get("file"), "include file"))
    if not path.is_absolute():
        path = ctx.path.parent / path
    overrides = {
        ctx.text(a.get("name"), "include arg name"): ctx.text(a.get("value"), "include arg value")
        for a in (body.get("arg", []) or [])
    }
    if path.resolve() in ctx.includes:  # it would recurse until Python's stack ran out
        chain = " -> ".join(str(p) for p in (*ctx.includes, path.resolve()))
        msg = f"launch file {path} includes itself: {chain}"
        raise ConfigError(msg)
    document = _load(path)
    child = _Context(path.resolve(), overrides, ctx.includes)
    child.namespace = ctx.namespace
    _entities(document["launch"], child, out)


def _group(body: Any, ctx: _Context, out: list[NodeAction | ExecutableAction]) -> None:
    """A ``group``: a list of children, or ``{scoped, if, unless, launch: [children]}``."""
    scoped = True
    children = body
    if isinstance(body, dict):
        if "if" in body and not _truthy(ctx.text(body["if"], "if"), str(ctx.path)):
            return
        if "unless" in body and _truthy(ctx.text(body["unless"], "unless"), str(ctx.path)):
            return
        scoped = str(body.get("scoped", True)).lower() not in ("false", "0")
        children = body.get("launch", [])
    saved_ns, saved_vars = ctx.namespace, dict(ctx.variables)
    _entities(children, ctx, out)
    if scoped:
        ctx.namespace, ctx.variables = saved_ns, saved_vars


def _node(body: dict[str, Any], ctx: _Context) -> NodeAction:
    package = ctx.text(body.get("pkg"), "node pkg")
    executable = ctx.text(body.get("exec"), "node exec")
    if not package or not executable:
        msg = f"{ctx.path}: node {body!r} needs pkg and exec"
        raise ConfigError(msg)
    name = ctx.text(body.get("name"), "node name") or executable
    ns = ctx.text(body.get("namespace"), "node namespace").strip("/")
    if ns and body.get("namespace", "").startswith("/"):
        namespace = f"/{ns}"
    else:
        namespace = "/".join(p for p in (ctx.namespace.strip("/"), ns) if p)
        namespace = f"/{namespace}" if namespace else ""
    parameters: list[Path | dict[str, Any]] = []
    for entry in body.get("param", []) or []:
        if not isinstance(entry, dict):
            msg = f"{ctx.path}: param entry {entry!r} of node {name!r} must be a mapping"
            raise ConfigError(msg)
        if "from" in entry:
            path = Path(ctx.text(entry["from"], "param from"))
            if not path.is_absolute():
                path = ctx.path.parent / path
            if not path.is_file():
                msg = f"{ctx.path}: parameter file {str(path)!r} of node {name!r} does not exist"
                raise ConfigError(msg)
            parameters.append(path)
        elif "name" in entry and "value" in entry:
            pname = ctx.text(entry["name"], "param name")
            value = ctx.value(entry["value"])
            if parameters and isinstance(parameters[-1], dict):
                parameters[-1][pname] = value
            else:
                parameters.append({pname: value})
        else:
            msg = f"{ctx.path}: param entry {entry!r} of node {name!r} needs name+value or from"
            raise ConfigError(msg)
    remaps = tuple(
        Remap(ctx.text(r.get("from"), "remap from"), ctx.text(r.get("to"), "remap to"))
        for r in (body.get("remap", []) or [])
    )
    return NodeAction(
        package=package,
        executable=executable,
        name=name,
        namespace=namespace,
        parameters=tuple(parameters),
        remaps=remaps,
        ros_args=tuple(shlex.split(ctx.text(body.get("ros_args"), "ros_args"))),
        args=tuple(shlex.split(ctx.text(body.get("args"), "args"))),
        on_exit_shutdown=ctx.text(body.get("on_exit"), "on_exit") == "shutdown",
        output=ctx.text(body.get("output"), "output") or "screen",
    )


def _load(path: Path) -> dict[str, Any]:
    try:
        document = yaml.safe_load(path.read_text())
    except OSError as err:
        msg = f"cannot read launch file {str(path)!r}: {err}"
        raise ConfigError(msg) from err
    except yaml.YAMLError as err:
        msg = f"launch file {str(path)!r} is not valid YAML: {err}"
        raise ConfigError(msg) from err
    if not isinstance(document, dict) or "launch" not in document:
        msg = f"launch file {str(path)!r} has no top-level 'launch:' list"
        raise ConfigError(msg)
    return document


def parse_launch_file(
    path: str | Path, arguments: Mapping[str, str] | None = None
) -> LaunchDescription:
    """Parse a ``*.launch.yaml`` file with launch-argument overrides ``{name: value}``.

    Raises
    ------
    ConfigError
        Unreadable or malformed file, unsupported entity or substitution, unknown argument.
    """
    launch_path = Path(path).resolve()
    document = _load(launch_path)
    ctx = _Context(launch_path, arguments or {})
    actions: list[NodeAction | ExecutableAction] = []
    _entities(document["launch"], ctx, actions)
    declared = set(ctx.variables)
    unknown = sorted(set(arguments or {}) - declared)
    if unknown:
        close = {name: difflib.get_close_matches(name, declared, n=1) for name in unknown}
        guesses = [f"{match[0]!r} for {name!r}" for name, match in close.items() if match]
        hints = f"; did you mean {', '.join(guesses)}?" if guesses else ""
        msg = (
            f"launch arguments {unknown} are not declared in {str(path)!r}; "
            f"it has {sorted(declared)}{hints} (mreseat launch {path.name} --show-args "
            "prints them with their values)"
        )
        raise ConfigError(msg)
    return LaunchDescription(tuple(actions), dict(ctx.variables))


def resolve_launch_file(name: str) -> Path:
    """A launch file path as given, or from the ``mreseat`` package's ``launch/`` directory."""
    path = Path(name)
    if path.is_file():
        return path
    shared = find_package_share(PACKAGE_NAME) / "launch" / name
    if shared.is_file():
        return shared
    msg = f"launch file {name!r} not found (also looked in {shared.parent})"
    raise ConfigError(msg)
