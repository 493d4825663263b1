"""Small input checks shared by the libraries; each raises ParameterError naming the value."""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike, NDArray

from mreseat_core.errors import ParameterError


def require_positive(name: str, value: float, unit: str = "") -> float:
    """Return ``value`` as float if it is finite and > 0, else raise ParameterError."""
    value_f = float(value)
    if not math.isfinite(value_f) or value_f <= 0.0:
        msg = f"{name}={value_f!r} is out of range; expected a finite value > 0 {unit}".rstrip()
        raise ParameterError(msg)
    return value_f


def require_non_negative(name: str, value: float, unit: str = "") -> float:
    """Return ``value`` as float if it is finite and >= 0, else raise ParameterError."""
    value_f = float(value)
    if not math.isfinite(value_f) or value_f < 0.0:
        msg = f"{name}={value_f!r} is out of range; expected a finite value >= 0 {unit}".rstrip()
        raise ParameterError(msg)
    return value_f


def require_seed(name: str, value: object) -> int:
    """Return ``value`` as int if it is an integer >= 0 (a random seed), else raise
    ParameterError (numpy refuses negative seeds with a bare ValueError)."""
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or int(value) < 0:
        msg = f"{name}={value!r} is invalid; expected an integer >= 0"
        raise ParameterError(msg)
    return int(value)


def require_finite_array(name: str, values: ArrayLike, *, ndim: int = 1) -> NDArray[np.float64]:
    """Return ``values`` as a float array of ``ndim`` dimensions, non-empty and all finite."""
    array = np.asarray(values, dtype=float)
    if array.ndim != ndim:
        msg = f"{name} has shape {array.shape}; expected a {ndim}-D array"
        raise ParameterError(msg)
    if array.size == 0:
        msg = f"{name} is empty; expected at least one sample"
        raise ParameterError(msg)
    bad = ~np.isfinite(array)
    if bad.any():
        index = int(np.flatnonzero(bad.ravel())[0])
        msg = (
            f"{name} contains a non-finite value ({float(array.ravel()[index])!r} at flat index "
            f"{index}); expected finite numbers"
        )
        raise ParameterError(msg)
    return array
