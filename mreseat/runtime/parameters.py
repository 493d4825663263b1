"""The parameter bridge: fields of a frozen parameter dataclass as read-only ROS parameters.

A node's parameters are one dataclass whose fields are made with :func:`param` (default,
description, optional range in the field's ``metadata``). :func:`declare_parameters`
declares one ROS parameter per field, with a descriptor carrying that description, the
ROS type of the field's annotation and the range, reads the values (launch file, command
line, or the default) and builds the typed instance; its ``__post_init__`` validation turns
a bad value into a :class:`~mreseat_core.errors.ParameterError` whose message names the
value, unit and range.

Field annotations map to ROS parameter types: ``float`` -> double, ``int`` -> integer,
``bool``, ``str`` (and a ``Literal`` of strings, a mode) -> string, ``tuple[str | float |
int, ...]`` -> the matching array.
"""

from __future__ import annotations

import dataclasses
from typing import TYPE_CHECKING, Any, Literal, TypeVar, get_args, get_origin, get_type_hints

from rcl_interfaces.msg import (
    FloatingPointRange,
    IntegerRange,
    ParameterDescriptor,
    ParameterType,
)
from rclpy.node import Node
from rclpy.parameter import Parameter

from mreseat_core.errors import ParameterError

if TYPE_CHECKING:
    from _typeshed import DataclassInstance

__all__ = ["declare_parameters", "param", "ros_hint"]

T = TypeVar("T")
D = TypeVar("D", bound="DataclassInstance")

_ROS_TYPES: dict[object, int] = {
    float: ParameterType.PARAMETER_DOUBLE,
    int: ParameterType.PARAMETER_INTEGER,
    bool: ParameterType.PARAMETER_BOOL,
    str: ParameterType.PARAMETER_STRING,
    tuple[str, ...]: ParameterType.PARAMETER_STRING_ARRAY,
    tuple[float, ...]: ParameterType.PARAMETER_DOUBLE_ARRAY,
    tuple[int, ...]: ParameterType.PARAMETER_INTEGER_ARRAY,
}
_ARRAY_TYPES: dict[object, Parameter.Type] = {
    tuple[str, ...]: Parameter.Type.STRING_ARRAY,
    tuple[float, ...]: Parameter.Type.DOUBLE_ARRAY,
    tuple[int, ...]: Parameter.Type.INTEGER_ARRAY,
}


def param(
    default: T,
    description: str,
    *,
    low: float | None = None,
    high: float | None = None,
) -> T:
    """A dataclass field that is also a ROS parameter (``description``, optional range).

    Parameters
    ----------
    default : T
        The parameter's default (immutable: a number, string, bool or tuple).
    description : str
        The ROS parameter description (shown by ``ros2 param describe`` and in the docs).
    low, high : float, optional
        Inclusive range of a numeric parameter, declared when both are given.
    """
    meta = {"description": description, "low": low, "high": high}
    return dataclasses.field(default=default, metadata=meta)


def ros_hint(hint: object) -> object:
    """The ROS-facing type of a field: a ``Literal`` of strings (a mode) is a string."""
    if get_origin(hint) is Literal and all(isinstance(a, str) for a in get_args(hint)):
        return str
    return hint


def _descriptor(name: str, field: dataclasses.Field[Any], hint: object) -> ParameterDescriptor:
    meta = field.metadata
    desc = ParameterDescriptor(
        name=name,
        type=_ROS_TYPES[hint],
        description=str(meta.get("description", "")),
        read_only=True,
        # A launch file may write 1000 for 1000.0: accept integers for doubles, coerce below.
        dynamic_typing=hint is float,
    )
    low, high = meta.get("low"), meta.get("high")
    if low is not None and high is not None:
        if hint is int:
            desc.integer_range = [IntegerRange(from_value=int(low), to_value=int(high), step=0)]
        elif hint is float:
            desc.floating_point_range = [
                FloatingPointRange(from_value=float(low), to_value=float(high), step=0.0)
            ]
    return desc


def declare_parameters(node: Node, cls: type[D], prefix: str = "") -> D:
    """Declare every field of dataclass ``cls`` as a read-only parameter; build the instance.

    Parameters
    ----------
    node : rclpy.node.Node
        The node that declares the parameters.
    cls : type
        A parameter dataclass whose fields are made with :func:`param`.
    prefix : str
        Prepended to every field name to give the parameter name.

    Raises
    ------
    ParameterError
        From the dataclass validation, or when a value is outside a declared range.

    A parameter the node has declared already (a managed node configured a second time,
    after a cleanup or a failed configure) is read, not declared again: read-only
    parameters keep the value they were given at start-up.
    """
    hints = get_type_hints(cls)
    # the values of ROS parameters: float, int, bool, str or tuples of them
    values: dict[str, Any] = {}
    for field in dataclasses.fields(cls):
        if not field.init:
            continue
        name = prefix + field.name
        hint = ros_hint(hints[field.name])
        default = field.default
        descriptor = _descriptor(name, field, hint)
        try:
            if node.has_parameter(name):  # a managed node configured again: same value
                value = node.get_parameter(name).value
                value = [] if value is None and isinstance(default, tuple) else value
            elif isinstance(default, tuple) and not default:
                array_type = _ARRAY_TYPES[hint]
                value = node.declare_parameter(name, array_type, descriptor).value
                value = [] if value is None else value
            else:
                initial = list(default) if isinstance(default, tuple) else default
                value = node.declare_parameter(name, initial, descriptor).value
        except Exception as err:  # rclpy raises InvalidParameterValueException etc.
            msg = f"parameter {name!r} of node {node.get_name()!r} is invalid: {err}"
            raise ParameterError(msg) from err
        value = _checked(f"parameter {name!r} of node {node.get_name()!r}", hint, value,
                         field.metadata.get("low"), field.metadata.get("high"))
        if isinstance(value, list):
            value = tuple(value)
        values[field.name] = value
    return cls(**values)


def _checked(what: str, hint: object, value: Any, low: float | None,
             high: float | None) -> Any:
    """``value`` of the type ``hint`` asks for, inside ``low..high``, else ParameterError.

    rclpy checks a declared range only for a value of the declared type, and a double
    parameter is dynamically typed (a launch file may write 1000 for 1000.0): an integer,
    a string or a bool would pass unchecked (issue 12: ``command_timeout_s:=0`` and
    ``max_current_a:='2'`` were accepted). Every value is checked here, whatever its type.
    """
    if hint is float:
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            msg = f"{what} is {value!r} ({type(value).__name__}); expected a number"
            raise ParameterError(msg)
        value = float(value)
    elif hint is int and (isinstance(value, bool) or not isinstance(value, int)):
        msg = f"{what} is {value!r} ({type(value).__name__}); expected an integer"
        raise ParameterError(msg)
    if hint in (float, int) and low is not None and high is not None and not (
            low <= value <= high):  # NaN fails too
        msg = f"{what} is {value!r}; expected {low:g} <= value <= {high:g}"
        raise ParameterError(msg)
    return value
