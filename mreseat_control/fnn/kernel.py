"""The fast per-step evaluation of the FNN, with its learning step: generated straight-line code.

One function per parameter set, ``kernel(a4, v_r, desired=None) -> O^5`` [A], used by every
per-step path of the PSO-FNN controller (the split command, the whole step, the offline
closed loop). It returns the reference's ``O^5`` (:func:`mreseat_control.fnn.reference.
evaluate_layers`) to the last bit (but for an input within rounding of the midpoint between
two centres, where the nearest set is ambiguous: :func:`mreseat_control.fnn.rules.
candidate_rules`), and then either

* ``desired`` is None: keeps ``O^4`` in the strengths list it was built with, so that a later
  :func:`mreseat_control.fnn.learning.backpropagate` is the reference learning step; or
* ``desired`` is a current [A]: applies that learning step to the weights at once.

How it is fast, and why it is generated
---------------------------------------
* Memberships are compared in the exponent: ``min(exp(-e_a), exp(-e_b)) = exp(-max(e_a, e_b))``
  and ``max_i exp(-e_i) = exp(-min_i e_i)`` because ``exp`` is monotonic, so layer 4 needs
  seven exponentials instead of fourteen.
* The sets nearest to the inputs (``n*``, ``m*``) are found from the position on the uniform
  centre grid, and only the rules that can hold a consequent's maximum for that pair are
  evaluated (:func:`mreseat_control.fnn.rules.candidate_rules`).
* For each of the 49 pairs ``(n*, m*)`` those rules are unrolled into one function of
  straight-line code (no loops, no list indexing). ``bench/bench_control.py`` times it beside
  a loop over the same rule tables; the loop is the slower, which is why this code is
  generated: once per process (:func:`_pair_kernel_factory`), from :func:`kernel_source`,
  and ``tests/test_fnn.py`` checks every pair against the reference.

The arithmetic is written in the reference's order (same rounding); the zero centroid's
terms are left out (exactly zero). Inputs whose memberships all underflow take the
reference's limit rule (:func:`~mreseat_control.fnn.reference.lone_consequent`).
"""

from __future__ import annotations

import math
import threading
from collections.abc import Callable
from typing import Protocol, cast

from mreseat_control.fnn.learning import backpropagate
from mreseat_control.fnn.parameters import N_SETS, OUTPUT_CENTRES, MembershipSets
from mreseat_control.fnn.reference import UNDERFLOW_STRENGTH, lone_consequent
from mreseat_control.fnn.rules import candidate_rules
from mreseat_core.errors import ParameterError

__all__ = ["FastKernel", "build_kernel", "kernel_source"]


class FastKernel(Protocol):
    """``kernel(a4 [m/s^2], v_r [m/s], desired [A] or None) -> O^5`` [A] (module docstring)."""

    def __call__(self, head_accel_m_per_s2: float, relative_velocity_m_per_s: float,
                 desired_current_a: float | None = None, /) -> float: ...


PairKernel = Callable[[float, float, float | None], float | None]
"""One unrolled pair: ``O^5``, or None when every membership underflowed."""

PairKernelFactory = Callable[..., tuple[PairKernel, ...]]


def kernel_source() -> str:
    """Python source of ``factory(cA, cB, kA, kB, C, exp, w, keep, lr)``.

    The factory returns the 49 pair kernels ``k(x1, x2, d)`` (index ``7 n* + m*``) bound to
    the centres ``cA``, ``cB``, the exponent scales ``kA``, ``kB``, the output centroids ``C``,
    the weight list ``w``, the strengths list ``keep`` and the learning rate ``lr``.
    """
    seq = range(N_SETS)
    lines = ["def factory(cA, cB, kA, kB, C, exp, w, keep, lr):",
             "    " + ", ".join(f"cA{i}" for i in seq) + " = cA",
             "    " + ", ".join(f"cB{i}" for i in seq) + " = cB",
             "    " + ", ".join(f"C{i}" for i in seq) + " = C"]
    nonzero = [k for k in seq if OUTPUT_CENTRES[k] != 0.0]
    names = []
    for n_star in seq:
        for m_star in seq:
            groups = candidate_rules(n_star, m_star)
            name = f"k{n_star}{m_star}"
            names.append(name)
            lines.append(f"    def {name}(x1, x2, d):")
            for n in sorted({n for group in groups for n, _ in group}):
                lines.append(f"        t = x1 - cA{n}")
                lines.append(f"        a{n} = t * t * kA")
            for m in sorted({m for group in groups for _, m in group}):
                lines.append(f"        t = x2 - cB{m}")
                lines.append(f"        b{m} = t * t * kB")
            for k, group in enumerate(groups):
                for i, (n, m) in enumerate(group):
                    target = f"e{k}" if i == 0 else "t"
                    lines.append(f"        {target} = a{n} if a{n} > b{m} else b{m}")
                    if i:
                        lines.append(f"        if t < e{k}: e{k} = t")
                lines.append(f"        o{k} = exp(-e{k})")
            lines.append("        den = " + " + ".join(f"o{k}" for k in seq))
            lines.append(f"        if not den > {UNDERFLOW_STRENGTH!r}: return None")
            lines.append("        out = (" + " + ".join(f"w[{k}] * o{k} * C{k}"
                                                for k in nonzero) + ") / den")
            lines.append("        if d is None:")
            lines.append("            keep[:] = " + ", ".join(f"o{k}" for k in seq))
            lines.append("            return out")
            lines.append("        s = lr * -(d - out) / den")
            lines.extend(f"        w[{k}] -= s * o{k} * C{k}" for k in nonzero)
            lines.append("        return out")
    lines.append("    return (" + ", ".join(names) + ")")
    return "\n".join(lines) + "\n"


_FACTORY: PairKernelFactory | None = None
_FACTORY_LOCK = threading.Lock()


def _pair_kernel_factory() -> PairKernelFactory:
    """The compiled :func:`kernel_source` (compiled once per process)."""
    global _FACTORY
    with _FACTORY_LOCK:
        if _FACTORY is None:
            namespace: dict[str, object] = {}
            exec(compile(kernel_source(), "<mreseat_control.fnn.kernel>", "exec"), namespace)
            _FACTORY = cast("PairKernelFactory", namespace["factory"])
        return _FACTORY


def build_kernel(sets: MembershipSets, weights: list[float], strengths: list[float],
                 learning_rate: float) -> FastKernel:
    """The fast kernel of ``sets`` (module docstring), bound to two lists it updates in place.

    Parameters
    ----------
    sets
        The membership functions.
    weights
        Layer-5 weights [-]: read at every call, moved in place by a learning call.
    strengths
        Receives ``O^4`` of every call without ``desired`` (seven floats).
    learning_rate
        ``eta`` of the learning calls [-].

    Raises
    ------
    ParameterError
        (at a call) an input is NaN.
    """
    pairs = _pair_kernel_factory()(sets.centres_a, sets.centres_b, sets.k_a, sets.k_b,
                                   OUTPUT_CENTRES, math.exp, weights, strengths,
                                   float(learning_rate))
    first_a = sets.centres_a[0]
    first_b = sets.centres_b[0]
    inv_a = sets.inv_spacing_a
    inv_b = sets.inv_spacing_b
    top = N_SETS - 1
    upper = N_SETS - 1.5
    lr = float(learning_rate)
    lone = [[1.0 if i == k else 0.0 for i in range(N_SETS)] for k in range(N_SETS)]

    def kernel(x1: float, x2: float, d: float | None = None, /) -> float:
        # the nearest sets n*, m* on the uniform grid of centres (their positions 0..6)
        try:
            pos = (x1 - first_a) * inv_a
            n_star = 0 if pos <= 0.5 else (top if pos >= upper else int(pos + 0.5))
            pos = (x2 - first_b) * inv_b
            m_star = 0 if pos <= 0.5 else (top if pos >= upper else int(pos + 0.5))
        except ValueError:
            msg = f"FNN inputs a4={x1!r} m/s^2, v_r={x2!r} m/s; expected numbers, not NaN"
            raise ParameterError(msg) from None
        o5 = pairs[N_SETS * n_star + m_star](x1, x2, d)
        if o5 is None:  # every membership underflowed: the reference's limit rule
            k = lone_consequent(sets, x1, x2)
            o5 = weights[k] * OUTPUT_CENTRES[k]
            if d is None:
                strengths[:] = lone[k]
            else:
                backpropagate(weights, lone[k], d, o5, lr)
        return o5

    return kernel
