"""Fast positional constructors for the frozen, slotted dataclasses built once per step.

A frozen dataclass's ``__init__`` sets every field through ``object.__setattr__`` (about
0.3 us per field here); writing the slots through their descriptors makes the same object
in about half the time. :func:`positional_constructor` generates that constructor, with the
fields in declaration order and no defaults, for records such as
:class:`mreseat_core.interfaces.Measurement` and
:class:`mreseat_plant.simulation.stepper.StepOutputs` that the 1 kHz loops build every step.
Classes it cannot reproduce exactly (a ``__post_init__``, no ``__slots__``, fields that are
not all ``init`` fields) get the class itself back.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from typing import Any, TypeVar

__all__ = ["positional_constructor"]

T = TypeVar("T")


def positional_constructor(cls: type[T]) -> Callable[..., T]:
    """``make(*values)``: the object ``cls(*values)`` (all fields, in order), built faster.

    ``make(*values) == cls(*values)`` for a slotted dataclass without ``__post_init__``
    (``tests/test_simulation_stepper.py``); otherwise ``cls`` itself is returned.
    """
    slots = getattr(cls, "__slots__", None)
    if (not dataclasses.is_dataclass(cls) or slots is None
            or hasattr(cls, "__post_init__")):
        return cls
    names = [f.name for f in dataclasses.fields(cls)]
    if (any(not f.init for f in dataclasses.fields(cls))
            or tuple(names) != tuple(slots)):
        return cls
    args = ", ".join(f"v{i}" for i in range(len(names)))
    lines = [f"def make({args}):", "    obj = new(cls)"]
    lines += [f"    set{i}(obj, v{i})" for i in range(len(names))]
    lines.append("    return obj")
    namespace: dict[str, Any] = {"new": object.__new__, "cls": cls}
    namespace.update({f"set{i}": getattr(cls, name).__set__ for i, name in enumerate(names)})
    exec(compile("\n".join(lines) + "\n", f"<positional_constructor {cls.__name__}>", "exec"),
         namespace)
    make: Callable[..., T] = namespace["make"]
    make.__doc__ = f"{cls.__name__}(*values), built through its slot descriptors."
    return make
