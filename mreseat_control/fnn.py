"""Five-layer Mamdani fuzzy neural network of the PSO-FNN controller (thesis section 5.5.1).

Two inputs, head acceleration ``a4`` [m/s^2] and seat-floor relative velocity ``v_r``
[m/s]; one output, the coil current command [A]. The layers (thesis Figure 5.4):

1. input layer, ``O^1 = x`` (Eqs 5-21, 5-22);
2. fuzzification, seven Gaussian membership functions per input (Eqs 5-23, 5-24);
3. implication, ``O^3_{n,m} = min(mu_A_n, mu_B_m)`` for all 49 pairs (Eq. 5-25);
4. inference, the 49 rule strengths routed to their consequent by Table 5.2 and aggregated
   per consequent with ``max`` (Mamdani);
5. defuzzification, centre of area with the layer-5 weights (Eqs 5-26, 5-27).

The command is ``O^5`` clamped to ``[0, 2]`` A (section 5.4: "when the command current of
FNN is lower than 0 A, the output current will be set as 0 A").

Readings of unstated details (see ``docs/controllers.md``):

* Membership centres are equally spaced over ``[-alpha, alpha]`` (input 1), ``[-beta, beta]``
  (input 2) and ``[-2, 2]`` A (output), section 5.4 and Figure 5.3. The common width
  ``sigma`` is not given; we take the width at which neighbouring functions cross at 0.5
  (full width at half maximum = centre spacing), ``sigma = spacing / (2 sqrt(2 ln 2))``.
* Eq. 5-27 replaces the area of each output set by its strength ``O^4_i``: that is the
  centre-of-sums COA of Eq. 5-26 for output Gaussians of equal width scaled (not clipped) by
  their strength on an unbounded output axis, since each area is then ``O^4_i sigma sqrt(2 pi)``
  and the common factor cancels. ``tests/test_fnn.py`` checks this against a brute-force
  numerical integration.

References
----------
.. [1] Thesis ch. 5, Eqs 5-21..5-31, Table 5.2, Figures 5.3-5.4.
.. [2] G. J. Klir, B. Yuan, Fuzzy Sets and Fuzzy Logic, Prentice Hall, 1995 (COA).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike, NDArray

from mreseat_core.errors import ParameterError
from mreseat_core.validation import require_positive

__all__ = [
    "LABELS",
    "N_SETS",
    "OUTPUT_CENTRES_A",
    "RULE_TABLE",
    "FnnParameters",
    "MamdaniFnn",
    "fwhm_sigma",
    "output_batch",
]

N_SETS = 7
"""Linguistic sets per variable: NB, NM, NS, ZO, PS, PM, PB (section 5.5.1)."""

LABELS: tuple[str, ...] = ("NB", "NM", "NS", "ZO", "PS", "PM", "PB")

_TABLE_5_2_TEXT = (
    # Thesis Table 5.2: rows are v_r (NB..PB), columns a4 (NB..PB), entries the consequent.
    "PB PB PM PM PM PS PS",
    "PB PM PM PS PS PS ZO",
    "PM PM PS PS ZO NS NM",
    "PM PS PS ZO NS NS NM",
    "PM PS ZO NS NS NM NM",
    "ZO NS NS NS NM NM NB",
    "NS NS NM NM NM NB NB",
)

RULE_TABLE: NDArray[np.int64] = np.array(
    [[LABELS.index(label) for label in row.split()] for row in _TABLE_5_2_TEXT], dtype=np.int64
)
"""``RULE_TABLE[m, n]``: consequent index (0 = NB .. 6 = PB) for ``v_r`` set ``m`` and ``a4``
set ``n`` (thesis Table 5.2)."""
RULE_TABLE.setflags(write=False)

OUTPUT_RANGE_A = 2.0
"""Output universe ``[-2, 2]`` A (section 5.4)."""

OUTPUT_CENTRES_A: NDArray[np.float64] = np.linspace(-OUTPUT_RANGE_A, OUTPUT_RANGE_A, N_SETS)
"""Centroids of the seven output sets [A]."""
OUTPUT_CENTRES_A.setflags(write=False)

MAX_CURRENT_A = 2.0
"""Upper clamp of the command [A] (section 5.4)."""

_CENTRES_LIST: list[float] = [float(c) for c in OUTPUT_CENTRES_A]


def _dominates(i: int, j: int, star: int) -> bool:
    """Set ``j`` is at least as close to the input as set ``i`` on the same side of ``star``.

    With equal widths and sorted centres, and ``star`` the set nearest to the input, this
    implies ``mu_j >= mu_i``.
    """
    return (i - star) * (j - star) >= 0 and abs(j - star) <= abs(i - star)


def _pairs_by_nearest_sets() -> list[list[list[list[tuple[int, int]]]]]:
    """``table[n*][m*][k]``: the rules of consequent ``k`` that can hold its maximum strength
    when ``n*``, ``m*`` are the sets nearest to the inputs.

    A rule ``(n, m)`` is dropped when another rule of the same consequent has both sets at
    least as close on the same side (its strength ``min(mu_A, mu_B)`` cannot be lower).
    """
    table = []
    for n_star in range(N_SETS):
        per_m = []
        for m_star in range(N_SETS):
            per_k = []
            for k in range(N_SETS):
                rules = [(n, m) for m in range(N_SETS) for n in range(N_SETS)
                         if RULE_TABLE[m, n] == k]
                keep = [p for p in rules if not any(
                    q != p and _dominates(p[0], q[0], n_star) and _dominates(p[1], q[1], m_star)
                    for q in rules)]
                per_k.append(keep)
            per_m.append(per_k)
        table.append(per_m)
    return table


_PAIRS = _pairs_by_nearest_sets()


def fwhm_sigma(half_range: float) -> float:
    """Common Gaussian width for seven sets equally spaced over ``[-half_range, half_range]``.

    Neighbouring functions cross at membership 0.5: ``sigma = d / (2 sqrt(2 ln 2))`` with
    ``d = 2 half_range / 6`` the centre spacing.
    """
    spacing = 2.0 * half_range / (N_SETS - 1)
    return spacing / (2.0 * math.sqrt(2.0 * math.log(2.0)))


def _centres(half_range: float) -> NDArray[np.float64]:
    return np.linspace(-half_range, half_range, N_SETS)


@dataclass(frozen=True, slots=True)
class FnnParameters:
    """Parameters of the Mamdani FNN.

    ``alpha`` and ``beta`` are the half ranges found by the PSO (section 5.5.2; the thesis
    reports alpha = 3.1810, beta = 0.1459). ``output_weights`` are the layer-5 weights
    ``omega^5_i`` (all 1 before back-propagation).
    """

    alpha_m_per_s2: float = 3.1810
    """Half range of input 1, head acceleration [m/s^2] (thesis section 5.5.2)."""
    beta_m_per_s: float = 0.1459
    """Half range of input 2, seat-floor relative velocity [m/s] (thesis section 5.5.2)."""
    output_weights: tuple[float, ...] = field(default=(1.0,) * N_SETS)
    """Layer-5 weights ``omega^5_1..7`` [-] (Eq. 5-27)."""

    def __post_init__(self) -> None:
        require_positive("alpha_m_per_s2", self.alpha_m_per_s2, "m/s^2")
        require_positive("beta_m_per_s", self.beta_m_per_s, "m/s")
        if len(self.output_weights) != N_SETS:
            msg = (
                f"output_weights has {len(self.output_weights)} entries; expected {N_SETS} "
                "(one per output set NB..PB)"
            )
            raise ParameterError(msg)
        if not all(math.isfinite(w) for w in self.output_weights):
            msg = f"output_weights={self.output_weights!r} contains a non-finite value"
            raise ParameterError(msg)


class MamdaniFnn:
    """The five-layer Mamdani FNN of thesis Figure 5.4, with layer-5 back-propagation.

    Parameters
    ----------
    params
        Half ranges ``alpha``, ``beta`` and initial layer-5 weights.

    Notes
    -----
    :meth:`output` evaluates one input pair in plain Python floats (the fast path used at
    every control step); :meth:`output_batch` evaluates many pairs, or many parameter sets,
    with numpy (used by the vectorised PSO training). :meth:`layers` returns every layer's
    output for inspection and tests.
    """

    __slots__ = (
        "_cA",
        "_cB",
        "_groups",
        "_inv_spacing_a",
        "_inv_spacing_b",
        "_kA",
        "_kB",
        "_kernels",
        "_last_o4",
        "_last_sum",
        "params",
        "weights",
    )

    def __init__(self, params: FnnParameters | None = None) -> None:
        self.params = params or FnnParameters()
        self.weights: list[float] = [float(w) for w in self.params.output_weights]
        alpha = self.params.alpha_m_per_s2
        beta = self.params.beta_m_per_s
        self._cA = [float(c) for c in _centres(alpha)]
        self._cB = [float(c) for c in _centres(beta)]
        self._kA = 1.0 / (2.0 * fwhm_sigma(alpha) ** 2)
        self._kB = 1.0 / (2.0 * fwhm_sigma(beta) ** 2)
        # Rules grouped by consequent: for consequent k, the (a4 set n, v_r set m) pairs.
        self._groups: list[list[tuple[int, int]]] = [
            [(n, m) for m in range(N_SETS) for n in range(N_SETS) if RULE_TABLE[m, n] == k]
            for k in range(N_SETS)
        ]
        self._inv_spacing_a = (N_SETS - 1) / (2.0 * alpha)
        self._inv_spacing_b = (N_SETS - 1) / (2.0 * beta)
        self._last_o4: list[float] = [0.0] * N_SETS
        self._last_sum = 1.0
        self._kernels: tuple[Callable[..., float | None], ...] | None = None

    # -- layers ---------------------------------------------------------------------------
    def layers(self, head_accel_m_per_s2: float, relative_velocity_m_per_s: float
               ) -> dict[str, NDArray[np.float64]]:
        """Outputs of layers 1-5 for one input pair (numpy, for inspection).

        Returns
        -------
        dict
            ``"O1"`` (2,), ``"O2"`` (14,) = ``[mu_A_1..7, mu_B_1..7]``, ``"O3"`` (7, 7) with
            ``O3[n, m] = min(mu_A_n, mu_B_m)`` (Eq. 5-25), ``"O4"`` (7,) per consequent NB..PB,
            ``"O5"`` () the unclamped layer-5 output [A] (Eq. 5-27).
        """
        x1 = float(head_accel_m_per_s2)
        x2 = float(relative_velocity_m_per_s)
        mu_a = np.exp(-((x1 - np.asarray(self._cA)) ** 2) * self._kA)
        mu_b = np.exp(-((x2 - np.asarray(self._cB)) ** 2) * self._kB)
        o3 = np.minimum(mu_a[:, None], mu_b[None, :])
        o4 = np.zeros(N_SETS)
        for k in range(N_SETS):
            o4[k] = max(o3[n, m] for n, m in self._groups[k])
        o5 = float(np.sum(np.asarray(self.weights) * o4 * OUTPUT_CENTRES_A) / np.sum(o4))
        return {"O1": np.array([x1, x2]), "O2": np.concatenate([mu_a, mu_b]), "O3": o3,
                "O4": o4, "O5": np.asarray(o5)}

    def raw_output(self, head_accel_m_per_s2: float, relative_velocity_m_per_s: float) -> float:
        """Unclamped layer-5 output ``O^5`` [A] (Eq. 5-27); remembers ``O^4`` for learning.

        Notes
        -----
        Exact, but cheaper than looping over all 49 rules. With equal widths and sorted
        centres the memberships of each input are unimodal around the nearest set (``n*``,
        ``m*``): a set at least as close on the same side has at least the membership. A rule
        whose two sets are both dominated in this sense by another rule of the same
        consequent can never hold that consequent's maximum, so for each ``(n*, m*)`` only
        the undominated rules are evaluated (7 to 24, 16 on average, instead of 49).
        """
        x1 = float(head_accel_m_per_s2)  # numpy scalars would make the arithmetic 5x slower
        x2 = float(relative_velocity_m_per_s)
        exp = math.exp
        kA = self._kA
        kB = self._kB
        mu_a = [exp(-(x1 - c) * (x1 - c) * kA) for c in self._cA]
        mu_b = [exp(-(x2 - c) * (x2 - c) * kB) for c in self._cB]
        # Nearest centres n*, m* (centres -alpha + n alpha/3, -beta + m beta/3).
        pos = (x1 - self._cA[0]) * self._inv_spacing_a
        n_star = 0 if pos <= 0.5 else (N_SETS - 1 if pos >= N_SETS - 1.5 else int(pos + 0.5))
        pos = (x2 - self._cB[0]) * self._inv_spacing_b
        m_star = 0 if pos <= 0.5 else (N_SETS - 1 if pos >= N_SETS - 1.5 else int(pos + 0.5))
        o4 = self._last_o4
        num = 0.0
        den = 0.0
        weights = self.weights
        for k, group in enumerate(_PAIRS[n_star][m_star]):
            best = 0.0
            for n, m in group:
                a = mu_a[n]
                b = mu_b[m]
                if b < a:
                    a = b
                if a > best:
                    best = a
            o4[k] = best
            num += weights[k] * best * _CENTRES_LIST[k]
            den += best
        if den <= 1e-300:
            return self._far_output(x1, x2)
        self._last_sum = den
        return num / den

    def _far_output(self, x1: float, x2: float) -> float:
        """Both memberships underflowed (inputs far outside their universes): the nearest
        sets' rule alone fires, the limit of Eq. 5-27."""
        o4 = self._last_o4
        n = min(range(N_SETS), key=lambda i: abs(x1 - self._cA[i]))
        m = min(range(N_SETS), key=lambda i: abs(x2 - self._cB[i]))
        k = int(RULE_TABLE[m, n])
        for i in range(N_SETS):
            o4[i] = 1.0 if i == k else 0.0
        self._last_sum = 1.0
        return self.weights[k] * _CENTRES_LIST[k]

    def output(self, head_accel_m_per_s2: float, relative_velocity_m_per_s: float) -> float:
        """Coil current command [A]: ``O^5`` clamped to ``[0, 2]`` A (section 5.4)."""
        o5 = self.raw_output(head_accel_m_per_s2, relative_velocity_m_per_s)
        return 0.0 if o5 < 0.0 else (MAX_CURRENT_A if o5 > MAX_CURRENT_A else o5)

    def learn(self, desired_current_a: float, o5_a: float, learning_rate: float = 0.1) -> None:
        """One back-propagation step of the layer-5 weights toward ``desired_current_a``.

        Uses the ``O^4`` of the last :meth:`raw_output` call.

        Notes
        -----
        Thesis Eqs 5-28..5-31: ``E = (d - O^5)^2 / 2``, ``delta^5 = -(d - O^5)``,
        ``dE/dw_i = delta^5 O^4_i Centroid_i / sum O^4``, ``w_i <- w_i - eta dE/dw_i``
        with ``eta = 0.1``.
        """
        delta = -(desired_current_a - o5_a)
        scale = learning_rate * delta / self._last_sum
        weights = self.weights
        o4 = self._last_o4
        for k in range(N_SETS):
            weights[k] -= scale * o4[k] * _CENTRES_LIST[k]

    def reset_weights(self) -> None:
        """Restore the layer-5 weights to ``params.output_weights``."""
        self.weights = [float(w) for w in self.params.output_weights]

    def fast_kernels(self, learning_rate: float = 0.1) -> tuple[
            tuple[Callable[..., float | None], ...], list[float], float,
            tuple[float, float, float, float, int, float]]:
        """The pieces of :meth:`fast_raw_learn`, for callers that inline its dispatch.

        Returns ``(kernels, weights, learning_rate, (cA0, inv_spacing_a, cB0,
        inv_spacing_b, 6, 5.5))``: ``kernels[7 n* + m*](a4, v_r, weights, desired,
        learning_rate)`` is ``O^5`` (None: take :meth:`raw_output`), ``n*``, ``m*`` the
        nearest sets computed as in :meth:`raw_output`.
        """
        if self._kernels is None:
            self._kernels = _kernel_factory()(self._cA, self._cB, self._kA, self._kB,
                                              _CENTRES_LIST, math.exp)
        dispatch = (self._cA[0], self._inv_spacing_a, self._cB[0], self._inv_spacing_b,
                    N_SETS - 1, N_SETS - 1.5)
        return self._kernels, self.weights, float(learning_rate), dispatch

    def fast_raw_learn(self, learning_rate: float = 0.1
                       ) -> Callable[[float, float, float | None], float]:
        """A function ``f(a4, v_r, desired)``: :meth:`raw_output`, then :meth:`learn` when
        ``desired`` is not None, in one call (the offline closed loop's fast path).

        Returns the same ``O^5`` [A] and leaves the same layer-5 weights as
        ``o5 = raw_output(a4, v_r); learn(desired, o5, learning_rate)``, to the last bit
        (``tests/test_fast_closed_loop.py``). It updates the list ``self.weights`` in place,
        so it is valid until the next :meth:`reset_weights`; it does not keep ``O^4`` for a
        later :meth:`learn`.

        Notes
        -----
        Memberships are compared in the exponent: ``min(exp(-e_a), exp(-e_b)) =
        exp(-max(e_a, e_b))`` and ``max_i exp(-e_i) = exp(-min_i e_i)`` because ``exp`` is
        monotonic, so layer 4 needs seven exponentials instead of fourteen. For each pair of
        nearest sets ``(n*, m*)`` the undominated rules of :meth:`raw_output` are unrolled
        into one generated function (straight-line code, no loops or list indexing), about
        twice as fast as :meth:`raw_output`. Inputs whose memberships all underflow, and
        non-finite inputs, take :meth:`raw_output` and :meth:`learn` themselves.
        """
        kernels, weights, lr, dispatch = self.fast_kernels(learning_rate)
        cA0, inv_a, cB0, inv_b, top, upper = dispatch
        raw_output = self.raw_output
        learn = self.learn

        def raw_learn(x1: float, x2: float, desired: float | None) -> float:
            pos = (x1 - cA0) * inv_a
            n_star = 0 if pos <= 0.5 else (top if pos >= upper else int(pos + 0.5))
            pos = (x2 - cB0) * inv_b
            m_star = 0 if pos <= 0.5 else (top if pos >= upper else int(pos + 0.5))
            o5 = kernels[N_SETS * n_star + m_star](x1, x2, weights, desired, lr)
            if o5 is None:  # underflow or non-finite input: the reference path
                o5 = raw_output(x1, x2)
                if desired is not None:
                    learn(desired, o5, lr)
            return o5

        return raw_learn

    def fast_raw(self) -> Callable[[float, float], float]:
        """A function ``f(a4, v_r)``: :meth:`raw_output` through the unrolled kernels.

        The same ``O^5`` [A] and the same remembered ``O^4`` and ``sum O^4``, to the last
        bit, so a :meth:`learn` after it is the learn after :meth:`raw_output`
        (``tests/test_fast_closed_loop.py``). The split step of the PSO-FNN controller (command now,
        learning after the publish) takes this path: about the fused kernel's cost, where
        :meth:`raw_output` costs about twice as much. Valid until the next
        :meth:`reset_weights`.
        """
        kernels, weights, _, dispatch = self.fast_kernels()
        cA0, inv_a, cB0, inv_b, top, upper = dispatch
        raw_output = self.raw_output
        o4 = self._last_o4

        def raw(x1: float, x2: float) -> float:
            pos = (x1 - cA0) * inv_a
            n_star = 0 if pos <= 0.5 else (top if pos >= upper else int(pos + 0.5))
            pos = (x2 - cB0) * inv_b
            m_star = 0 if pos <= 0.5 else (top if pos >= upper else int(pos + 0.5))
            o5 = kernels[N_SETS * n_star + m_star](x1, x2, weights, None, 0.0, o4)
            if o5 is None:  # underflow or non-finite input: the reference path
                return raw_output(x1, x2)
            # the kernel's den, summed in the same order (0.0 + o0 is o0 exactly)
            self._last_sum = sum(o4)
            return o5

        return raw


def output_batch(
    head_accel_m_per_s2: ArrayLike,
    relative_velocity_m_per_s: ArrayLike,
    alpha_m_per_s2: ArrayLike,
    beta_m_per_s: ArrayLike,
    output_weights: ArrayLike | None = None,
) -> NDArray[np.float64]:
    """Clamped FNN command [A] for arrays of inputs and (broadcast) parameters.

    All arguments broadcast to one shape ``S``; ``output_weights`` has shape ``(..., 7)``
    (default all ones). Grouped-by-consequent numpy Mamdani: the 49 rule strengths are
    routed through Table 5.2 and max-aggregated per consequent with ``np.maximum.reduceat``.
    """
    x1, x2, alpha, beta = np.broadcast_arrays(
        np.asarray(head_accel_m_per_s2, float), np.asarray(relative_velocity_m_per_s, float),
        np.asarray(alpha_m_per_s2, float), np.asarray(beta_m_per_s, float))
    unit = np.linspace(-1.0, 1.0, N_SETS)
    k_unit = 1.0 / (2.0 * fwhm_sigma(1.0) ** 2)
    # Normalised distance to each centre: (x - c*alpha)/alpha.
    mu_a = np.exp(-((x1 / alpha)[..., None] - unit) ** 2 * k_unit)
    mu_b = np.exp(-((x2 / beta)[..., None] - unit) ** 2 * k_unit)
    strengths = np.minimum(mu_b[..., :, None], mu_a[..., None, :]).reshape(*x1.shape, -1)
    order, starts = _grouping()
    o4 = np.maximum.reduceat(strengths[..., order], starts, axis=-1)
    weights = np.ones(N_SETS) if output_weights is None else np.asarray(output_weights, float)
    den = o4.sum(axis=-1)
    num = (weights * o4 * OUTPUT_CENTRES_A).sum(axis=-1)
    fires = den > 1e-300
    o5 = num / np.where(fires, den, 1.0)
    if not np.all(fires):
        # Memberships underflowed: the nearest sets' rule alone fires (as MamdaniFnn).
        n = np.clip(np.rint((x1 / alpha + 1.0) * 3.0), 0, N_SETS - 1).astype(np.int64)
        m = np.clip(np.rint((x2 / beta + 1.0) * 3.0), 0, N_SETS - 1).astype(np.int64)
        k = RULE_TABLE[m, n]
        w_k = np.take_along_axis(np.broadcast_to(weights, (*k.shape, N_SETS)), k[..., None],
                                 axis=-1)[..., 0]
        o5 = np.where(fires, o5, w_k * OUTPUT_CENTRES_A[k])
    return np.clip(o5, 0.0, MAX_CURRENT_A)


def _kernel_source() -> str:
    """Python source of the unrolled layer-2..5 kernels, one per nearest-set pair.

    ``factory(cA, cB, kA, kB, C, exp)`` returns 49 functions ``k(x1, x2, w, d, lr, keep)``
    (index ``7 n* + m*``) giving ``O^5`` and, when ``d`` is not None, applying the learning
    step of :meth:`MamdaniFnn.learn` to the list ``w``; with a list ``keep`` they also store
    the seven ``O^4`` in it (for a later :meth:`MamdaniFnn.learn`); None when every membership
    underflowed (``sum O^4 <= 1e-300``) or an input is not finite. The arithmetic is
    written in the order of :meth:`MamdaniFnn.raw_output` and :meth:`MamdaniFnn.learn`
    (same rounding); the zero centroid's terms are dropped (exactly zero).
    """
    seq = range(N_SETS)
    lines = ["def factory(cA, cB, kA, kB, C, exp):",
             "    " + ", ".join(f"cA{i}" for i in seq) + " = cA",
             "    " + ", ".join(f"cB{i}" for i in seq) + " = cB",
             "    " + ", ".join(f"C{i}" for i in seq) + " = C"]
    nonzero = [k for k in seq if _CENTRES_LIST[k] != 0.0]
    names = []
    for n_star in seq:
        for m_star in seq:
            groups = _PAIRS[n_star][m_star]
            name = f"k{n_star}{m_star}"
            names.append(name)
            lines.append(f"    def {name}(x1, x2, w, d, lr, keep=None):")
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
            lines.append("        if not den > 1e-300: return None")
            lines.append("        if keep is not None:")
            lines.append("            keep[:] = " + ", ".join(f"o{k}" for k in seq))
            lines.append("        out = (" + " + ".join(f"w[{k}] * o{k} * C{k}"
                                                for k in nonzero) + ") / den")
            lines.append("        if d is not None:")
            lines.append("            s = lr * -(d - out) / den")
            lines.extend(f"            w[{k}] -= s * o{k} * C{k}" for k in nonzero)
            lines.append("        return out")
    lines.append("    return (" + ", ".join(names) + ")")
    return "\n".join(lines) + "\n"


_KERNEL_FACTORY: Callable[..., tuple[Callable[..., float | None], ...]] | None = None


def _kernel_factory() -> Callable[..., tuple[Callable[..., float | None], ...]]:
    """The compiled kernel factory of :func:`_kernel_source` (compiled once per process)."""
    global _KERNEL_FACTORY
    if _KERNEL_FACTORY is None:
        namespace: dict[str, object] = {}
        exec(compile(_kernel_source(), "<mreseat_control.fnn kernels>", "exec"), namespace)
        _KERNEL_FACTORY = namespace["factory"]  # type: ignore[assignment]
    return _KERNEL_FACTORY  # type: ignore[return-value]


_GROUPING: tuple[NDArray[np.int64], NDArray[np.int64]] | None = None


def _grouping() -> tuple[NDArray[np.int64], NDArray[np.int64]]:
    """Flat rule indices (``m * 7 + n``) sorted by consequent, and each group's start."""
    global _GROUPING
    if _GROUPING is None:
        flat = RULE_TABLE.ravel()
        order = np.argsort(flat, kind="stable")
        counts = np.bincount(flat, minlength=N_SETS)
        if np.any(counts == 0):  # pragma: no cover - Table 5.2 uses every set
            msg = "Table 5.2 leaves an output set without a rule"
            raise ParameterError(msg)
        starts = np.concatenate([[0], np.cumsum(counts)[:-1]])
        _GROUPING = (order, starts)
    return _GROUPING
