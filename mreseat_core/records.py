"""Positional constructors for the frozen, slotted dataclasses built once per step.

A frozen dataclass's ``__init__`` sets every field through ``object.__setattr__``; writing
the slots through their descriptors makes the same object with less work.
:func:`positional_constructor` generates that constructor, with the fields in declaration
order, positional only and without defaults, for records such as
:class:`mreseat_core.interfaces.Measurement` and
:class:`mreseat_plant.simulation.stepper.StepOutputs` that the 1 kHz loops build every
step. It is generated once per class. Classes whose ``__init__`` it cannot reproduce
exactly get the class itself back: not a dataclass, no ``__slots__`` of its own fields,
a ``__post_init__``, a ``__new__`` or (for a class that is not frozen) a ``__setattr__``
of its own, or an ``__init__`` whose parameters are not exactly the fields in order
(``init=False`` fields, keyword-only fields, ``InitVar`` pseudo-fields, a hand-written
``__init__``).
"""

from __future__ import annotations

import dataclasses
import inspect
import threading
from collections.abc import Callable
from typing import TypeVar, cast

__all__ = ["positional_constructor"]

T = TypeVar("T")

_made: dict[type, Callable[..., object]] = {}
_made_lock = threading.Lock()


def positional_constructor(cls: type[T]) -> Callable[..., T]:
    """``make(*values)``: the object ``cls(*values)`` (all fields, in order).

    ``make(*values) == cls(*values)``, field by field, for every class it accepts
    (``tests/test_records.py`` compares them with the dataclass's own ``__init__``);
    otherwise ``cls`` itself is returned. The same function is returned for every call
    with the same class.
    """
    with _made_lock:
        made = _made.get(cls)
        if made is None:
            made = _made[cls] = _generate(cls)
    return cast("Callable[..., T]", made)


def _reproducible_names(cls: type) -> list[str] | None:
    """The field names ``make`` takes, or None if ``cls.__init__`` does more than set them."""
    if not dataclasses.is_dataclass(cls) or "__slots__" not in cls.__dict__:
        return None
    if hasattr(cls, "__post_init__") or cls.__new__ is not object.__new__:
        return None
    params = getattr(cls, "__dataclass_params__", None)
    if not getattr(params, "init", False):
        return None
    # A frozen class's __init__ sets fields with object.__setattr__, any other's with its own.
    if not getattr(params, "frozen", False) and cls.__setattr__ is not object.__setattr__:
        return None
    names = [f.name for f in dataclasses.fields(cls)]
    if tuple(names) != tuple(cls.__dict__["__slots__"]):
        return None
    params = list(inspect.signature(cls.__init__).parameters.values())[1:]
    if ([p.name for p in params] != names
            or any(p.kind is not inspect.Parameter.POSITIONAL_OR_KEYWORD for p in params)):
        return None
    return names


def _generate(cls: type[T]) -> Callable[..., T]:
    names = _reproducible_names(cls)
    if names is None:
        return cls
    args = "".join(f"v{i}, " for i in range(len(names)))
    lines = [f"def make({args}/):" if names else "def make():", "    obj = new(cls)"]
    lines += [f"    set{i}(obj, v{i})" for i in range(len(names))]
    lines.append("    return obj")
    namespace: dict[str, object] = {"new": object.__new__, "cls": cls}
    namespace.update({f"set{i}": getattr(cls, name).__set__ for i, name in enumerate(names)})
    exec(compile("\n".join(lines) + "\n", f"<positional_constructor {cls.__name__}>", "exec"),
         namespace)
    make = cast("Callable[..., T]", namespace["make"])
    make.__doc__ = f"{cls.__name__}(*values), built through its slot descriptors."
    # An __init__ written in the class body wins over init=True: it must store each value as
    # given (one distinct probe object per field), as make does.
    probes = [object() for _ in names]
    try:
        by_init = cls(*probes)
    except Exception:  # an __init__ that checks its values is not reproduced
        return cls
    by_make = make(*probes)
    if any(getattr(obj, name) is not probe for obj in (by_init, by_make)
           for name, probe in zip(names, probes, strict=True)):
        return cls
    return make
