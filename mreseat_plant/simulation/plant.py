"""The current-dependent 6-DOF seat plant, discretised at a fixed step (thesis section 5.2).

The 6-DOF human + seat + MRE isolator of thesis Eqs 4-24..4-29 / 5-1..5-11 is linear for
a fixed coil current: only the MRE element (floor to connector) depends on the current
(and on the frequency at which ``G'(B, f)``, ``G''(B, f)`` are evaluated). The plant is
therefore a *family* of linear time-invariant systems indexed by a quantised
``(current, frequency)`` level::

    z' = A(k, c) z + B(k, c) u,     z = [x, x'] (12),  u = [x0, x0'] (2)

Each level is discretised once and cached. Three discretisations are offered:

``"foh"`` (default)
    Exact discretisation with a first-order (triangle) hold of the floor input ``u``
    between samples (Franklin, Powell & Workman, *Digital Control*, section 6.3.2), from
    one block matrix exponential. Exact for piecewise-linear inputs; this is what
    ``scipy.signal.lsim`` does for the same state space, so the two agree to rounding.
``"zoh"``
    Exact discretisation with the floor input held constant over the step (sample and
    hold). Exact for piecewise-constant inputs; a half-step lag for smooth ones.
``"euler"``
    The thesis's explicit (forward) Euler, Eq. 5-14: ``z[k+1] = z[k] + dt (A z[k] + B u[k])``.
    Kept for comparison only; see ``docs/simulation.md`` for its stability at 1 kHz.

The MRE element's stiffness and damping at a level come from an :class:`MreLaw` (the
:class:`~mreseat_plant.mre.isolator.MreIsolator` of the MRE package, Eqs 4-20/4-21/4-23).

References
----------
.. [1] Y. Wang, "Development of MRE-based Semi-Active Seat Suspension System for the
   Mitigation of Whole-Body Vibration", thesis, sections 4.4 and 5.2.
.. [2] G. F. Franklin, J. D. Powell, M. Workman, *Digital Control of Dynamic Systems*,
   3rd ed., section 6.3 (zero- and first-order-hold equivalents).
"""

from __future__ import annotations

import math
from collections import OrderedDict
from dataclasses import dataclass, field
from typing import Protocol, runtime_checkable

import numpy as np
import scipy.linalg
from numpy.typing import ArrayLike, NDArray

from mreseat_core.errors import ParameterError
from mreseat_core.validation import require_positive
from mreseat_plant.models.human import HEAD
from mreseat_plant.models.lumped import BASE, LumpedModel
from mreseat_plant.models.seat import CONNECTOR, MRE_ELEMENT, SEAT, mre_seat_model

__all__ = [
    "DISCRETISATIONS",
    "DiscretePlant",
    "FixedMre",
    "LevelMatrices",
    "MreLaw",
    "default_plant",
]

DISCRETISATIONS = ("foh", "zoh", "euler")
"""Names accepted by ``DiscretePlant(discretisation=...)``."""


@runtime_checkable
class MreLaw(Protocol):
    """Stiffness and damping of the MRE element at a coil current and frequency.

    :class:`~mreseat_plant.mre.isolator.MreIsolator` satisfies it (Eqs 4-20/4-21).
    """

    @property
    def max_current_a(self) -> float:
        """Largest coil current [A]."""
        ...

    @property
    def thickness_m(self) -> float:
        """Shear gap of the MRE [m]; shear strain = deflection / thickness."""
        ...

    def stiffness_n_per_m(self, current_a: ArrayLike,
                          freq_hz: ArrayLike) -> NDArray[np.float64] | float:
        """``k_MRE`` [N/m]."""
        ...

    def damping_n_s_per_m(self, current_a: ArrayLike,
                          freq_hz: ArrayLike) -> NDArray[np.float64] | float:
        """``c_MRE`` [N s/m]."""
        ...


@dataclass(frozen=True, slots=True)
class FixedMre:
    """An MRE element with constant stiffness and damping (no current or frequency effect).

    For tests and for runs "with plain numbers" (a passive linear seat).
    """

    stiffness: float
    """``k_MRE`` [N/m], >= 0."""
    damping: float
    """``c_MRE`` [N s/m], >= 0."""
    thickness_m: float = 0.025
    """Shear gap [m] (thesis Table 4.3: 25 mm)."""
    max_current_a: float = 2.0
    """Largest coil current [A]."""

    def __post_init__(self) -> None:
        if not (math.isfinite(self.stiffness) and self.stiffness >= 0.0):
            msg = f"stiffness={self.stiffness!r} is out of range; expected a finite value >= 0 N/m"
            raise ParameterError(msg)
        if not (math.isfinite(self.damping) and self.damping >= 0.0):
            msg = f"damping={self.damping!r} is out of range; expected a finite value >= 0 N s/m"
            raise ParameterError(msg)
        require_positive("thickness_m", self.thickness_m, "m")
        require_positive("max_current_a", self.max_current_a, "A")

    def stiffness_n_per_m(self, current_a: ArrayLike,
                          freq_hz: ArrayLike) -> NDArray[np.float64] | float:
        """``k_MRE`` [N/m], the same at every current and frequency."""
        return np.broadcast_to(self.stiffness, np.broadcast(current_a, freq_hz).shape)[()]

    def damping_n_s_per_m(self, current_a: ArrayLike,
                          freq_hz: ArrayLike) -> NDArray[np.float64] | float:
        """``c_MRE`` [N s/m], the same at every current and frequency."""
        return np.broadcast_to(self.damping, np.broadcast(current_a, freq_hz).shape)[()]


@dataclass(frozen=True, slots=True)
class LevelMatrices:
    """The discrete plant at one quantised ``(current, frequency)`` level.

    ``z[k+1] = phi z[k] + gamma0 u[k] + gamma1 u[k+1]``; ``step`` stacks
    ``[phi | gamma0 | gamma1]`` with two more rows giving the head and seat absolute
    accelerations at ``k+1``: ``[z[k+1], a_head[k+1], a_seat[k+1]] = step @ [z[k], u[k], u[k+1]]``.
    """

    current_a: float
    freq_hz: float
    stiffness_n_per_m: float
    damping_n_s_per_m: float
    phi: NDArray[np.float64]
    gamma0: NDArray[np.float64]
    gamma1: NDArray[np.float64]
    step: NDArray[np.float64]

    modal_cache: list[ModalForm] = field(default_factory=list, repr=False, compare=False)
    power_cache: dict[object, NDArray[np.float64]] = field(default_factory=dict, repr=False,
                                                           compare=False)
    """Memo of :meth:`powers` and of derived products (keyed by the callers)."""

    def powers(self, count: int) -> NDArray[np.float64]:
        """``[phi^1; phi^2; ...; phi^count]`` stacked, shape (count * n, n) (cached)."""
        cached = self.power_cache.get(count)
        if cached is None:
            n = self.phi.shape[0]
            out = np.empty((count, n, n))
            out[0] = self.phi
            for i in range(1, count):
                out[i] = self.phi @ out[i - 1]
            cached = out.reshape(count * n, n)
            self.power_cache[count] = cached
        return cached

    @property
    def spectral_radius(self) -> float:
        """Largest eigenvalue magnitude of ``phi``; >= 1 means the recursion is unstable."""
        return float(np.max(np.abs(self.modal().eigenvalues)))

    def modal(self) -> ModalForm:
        """Eigen-decomposition of ``phi`` (computed once)."""
        if not self.modal_cache:
            self.modal_cache.append(ModalForm.of(self.phi, np.hstack([self.gamma0, self.gamma1])))
        return self.modal_cache[0]


@dataclass(frozen=True, slots=True)
class ModalForm:
    """``phi = V diag(lam) V^-1`` arranged for real arithmetic over a long horizon.

    Complex modes are kept once per conjugate pair (positive imaginary part). The modal
    coordinates are stored in one real buffer: ``(Re q, Im q)`` column pairs of the complex
    modes, then the real modes; ``z = buffer @ output_matrix``.
    """

    eigenvalues: NDArray[np.complex128]
    condition: float
    lam_complex: NDArray[np.complex128]
    lam_real: NDArray[np.float64]
    inv_complex: NDArray[np.complex128]
    """Rows of ``V^-1`` of the complex modes (initial modal state ``q0 = inv z0``)."""
    inv_real: NDArray[np.float64]
    weights_complex: NDArray[np.complex128]
    """``V^-1 [gamma0 gamma1]`` rows of the complex modes, shape (n_c, 4)."""
    weights_real: NDArray[np.float64]
    output_matrix: NDArray[np.float64]
    """Shape (2 n_c + n_r, n): buffer to state."""

    @property
    def usable(self) -> bool:
        """False when ``phi`` is (nearly) defective (condition number of ``V`` > 1e9)."""
        return bool(np.isfinite(self.condition) and self.condition <= 1e9)

    @classmethod
    def of(cls, phi: NDArray[np.float64], gamma: NDArray[np.float64]) -> ModalForm:
        """Decompose ``phi``; ``gamma = [gamma0 gamma1]``, shape (n, 4)."""
        lam, vec = np.linalg.eig(phi)
        cond = float(np.linalg.cond(vec))
        inv = np.linalg.inv(vec) if np.isfinite(cond) and cond <= 1e15 else np.zeros_like(vec)
        pairs = lam.imag > 0.0
        reals = lam.imag == 0.0
        n_c = int(pairs.sum())
        out = np.empty((2 * n_c + int(reals.sum()), phi.shape[0]))
        out[0:2 * n_c:2] = 2.0 * vec[:, pairs].real.T
        out[1:2 * n_c:2] = -2.0 * vec[:, pairs].imag.T
        out[2 * n_c:] = vec[:, reals].real.T
        return cls(eigenvalues=lam, condition=cond, lam_complex=lam[pairs],
                   lam_real=lam[reals].real, inv_complex=inv[pairs], inv_real=inv[reals].real,
                   # complex whenever there is a complex pair (a no-op then; else empty)
                   weights_complex=(inv[pairs] @ gamma).astype(np.complex128, copy=False),
                   weights_real=(inv[reals] @ gamma).real,
                   output_matrix=out)


class DiscretePlant:
    """The 6-DOF seat plant with current-dependent MRE element, at a fixed step.

    Parameters
    ----------
    model : LumpedModel, optional
        A 6-DOF model with an element ``"mre"`` between the base and ``"connector"``
        and DOFs ``"head"`` and ``"seat"`` (:func:`~mreseat_plant.models.seat.mre_seat_model`);
        the element's own stiffness and damping are ignored (they come from ``mre``).
        Default: the thesis seat of the packaged isolator file.
    mre : MreLaw, optional
        Stiffness/damping of the MRE element per current and frequency. Default: the
        packaged :func:`~mreseat_plant.mre.isolator.default_isolator`.
    dt_s : float
        Step [s] (default 1e-3, the thesis's 1 kHz, section 5.4).
    discretisation : {"foh", "zoh", "euler"}
        See the module docstring.
    current_resolution_a : float
        Quantum of the coil current [A] at which levels are cached (default 1 mA).
    freq_resolution_hz : float
        Quantum of the MRE evaluation frequency [Hz] (default 0.01 Hz).
    cache_size : int
        Largest number of cached levels (least recently used are dropped).

    Notes
    -----
    The states are ``z = [x_head, x_upper_torso, x_viscera, x_lower_torso, x_seat,
    x_connector, and their velocities]`` (thesis Eq. 5-4, ``Y = [X', X]`` of Eq. 5-6
    reordered), absolute displacements [m] and velocities [m/s].
    """

    def __init__(
        self,
        model: LumpedModel | None = None,
        mre: MreLaw | None = None,
        *,
        dt_s: float = 1e-3,
        discretisation: str = "foh",
        current_resolution_a: float = 1e-3,
        freq_resolution_hz: float = 0.01,
        cache_size: int = 4096,
    ) -> None:
        if model is None or mre is None:
            from mreseat_plant.mre.isolator import default_isolator_path, load_isolator_file

            packaged = load_isolator_file(default_isolator_path())
            mre = packaged.isolator if mre is None else mre
            model = mre_seat_model(0.0, 0.0, seat=packaged.seat) if model is None else model
        self.dt_s = require_positive("dt_s", dt_s, "s")
        if discretisation not in DISCRETISATIONS:
            msg = f"discretisation={discretisation!r} is unknown; expected one of {DISCRETISATIONS}"
            raise ParameterError(msg)
        self.discretisation = discretisation
        self.current_resolution_a = require_positive(
            "current_resolution_a", current_resolution_a, "A"
        )
        self.freq_resolution_hz = require_positive("freq_resolution_hz", freq_resolution_hz, "Hz")
        if int(cache_size) < 2:
            msg = f"cache_size={cache_size!r} is out of range; expected an integer >= 2"
            raise ParameterError(msg)
        self._cache_size = int(cache_size)
        self.mre = mre
        self.max_current_a = float(mre.max_current_a)
        self.thickness_m = float(mre.thickness_m)

        element = model.element(MRE_ELEMENT)
        if BASE not in (element.node_a, element.node_b) or CONNECTOR not in (
            element.node_a, element.node_b
        ):
            msg = (f"element {MRE_ELEMENT!r} joins {element.node_a!r} and {element.node_b!r}; "
                   f"expected {BASE!r} and {CONNECTOR!r}")
            raise ParameterError(msg)
        self.model = model.with_element(MRE_ELEMENT, stiffness_n_per_m=0.0, damping_n_s_per_m=0.0)
        self.dof_names = self.model.dof_names
        self.n_dof = self.model.n_dof
        self.n_state = 2 * self.n_dof
        self.head_index = self.model.index(HEAD)
        self.seat_index = self.model.index(SEAT)
        self.connector_index = self.model.index(CONNECTOR)
        self.connector_mass_kg = float(self.model.mass_kg[self.connector_index])

        base_ss = self.model.state_space()
        self._a0 = base_ss.a
        self._b0 = base_ss.b
        # Absolute accelerations with the MRE element removed; the MRE force on the
        # connector is added per level (it acts on the connector row only).
        self.accel_from_state = base_ss.c
        self.accel_from_input = base_ss.d
        # Head and seat rows: independent of the MRE element (it touches neither).
        rows = [self.head_index, self.seat_index]
        self.measured_from_state = base_ss.c[rows]
        self.measured_from_input = base_ss.d[rows]
        self._cache: OrderedDict[tuple[int, int], LevelMatrices] = OrderedDict()
        self._tables: dict[int, tuple[NDArray[np.float64], NDArray[np.float64],
                                      NDArray[np.float64]]] = {}

    # ------------------------------------------------------------------ levels
    def level_key(self, current_a: float, freq_hz: float) -> tuple[int, int]:
        """Quantised level ``(round(I / dI), round(f / df))`` of a current [A] and freq [Hz]."""
        return (round(current_a / self.current_resolution_a),
                round(freq_hz / self.freq_resolution_hz))

    def key_values(self, key: tuple[int, int]) -> tuple[float, float]:
        """Current [A] and frequency [Hz] of a level key."""
        current = min(max(key[0] * self.current_resolution_a, 0.0), self.max_current_a)
        return current, key[1] * self.freq_resolution_hz

    def mre_coefficients(self, current_a: float, freq_hz: float) -> tuple[float, float]:
        """``(k_MRE [N/m], c_MRE [N s/m])`` at a current [A] and frequency [Hz] (Eqs 4-20/4-21)."""
        return (float(self.mre.stiffness_n_per_m(current_a, freq_hz)),
                float(self.mre.damping_n_s_per_m(current_a, freq_hz)))

    def continuous(self, stiffness_n_per_m: float,
                   damping_n_s_per_m: float) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Continuous ``(A, B)`` with the MRE element at ``k``, ``c`` (thesis Eqs 5-1..5-11)."""
        n, j = self.n_dof, self.connector_index
        a = self._a0.copy()
        b = self._b0.copy()
        m = self.connector_mass_kg
        a[n + j, j] -= stiffness_n_per_m / m
        a[n + j, n + j] -= damping_n_s_per_m / m
        b[n + j, 0] += stiffness_n_per_m / m
        b[n + j, 1] += damping_n_s_per_m / m
        return a, b

    def level(self, key: tuple[int, int]) -> LevelMatrices:
        """The (cached) discrete matrices of a level key."""
        cached = self._cache.get(key)
        if cached is not None:
            self._cache.move_to_end(key)
            return cached
        current, freq = self.key_values(key)
        if freq <= 0.0:
            msg = f"freq_hz={freq!r} is out of range; expected a frequency > 0 Hz"
            raise ParameterError(msg)
        k, c = self.mre_coefficients(current, freq)
        matrices = self._discretise(current, freq, k, c)
        self._cache[key] = matrices
        if len(self._cache) > self._cache_size:
            self._cache.popitem(last=False)
        return matrices

    def level_at(self, current_a: float, freq_hz: float) -> LevelMatrices:
        """The discrete matrices at the level nearest to ``current_a`` [A], ``freq_hz`` [Hz]."""
        return self.level(self.level_key(current_a, freq_hz))

    def _discretise(self, current: float, freq: float, k: float, c: float) -> LevelMatrices:
        return self._discretise_many(np.array([current]), freq, np.array([k]), np.array([c]))[0]

    def _discretise_many(self, currents: NDArray[np.float64], freq: float,
                         ks: NDArray[np.float64], cs: NDArray[np.float64]) -> list[LevelMatrices]:
        """Discretise several levels at one frequency (one stacked matrix exponential)."""
        n, m, h = self.n_state, 2, self.dt_s
        count = currents.size
        a = np.broadcast_to(self._a0, (count, n, n)).copy()
        b = np.broadcast_to(self._b0, (count, n, m)).copy()
        j, mass = self.connector_index, self.connector_mass_kg
        nj = self.n_dof + j
        a[:, nj, j] -= ks / mass
        a[:, nj, nj] -= cs / mass
        b[:, nj, 0] += ks / mass
        b[:, nj, 1] += cs / mass
        if self.discretisation == "euler":
            phi = np.eye(n) + h * a
            gamma0 = h * b
            gamma1 = np.zeros((count, n, m))
        else:
            # expm([[A h, B h, 0], [0, 0, I], [0, 0, 0]]) = [[phi, G1, G2], [0, I, I], [0, 0, I]]
            # with G1 = int_0^h e^{A s} ds B and G2 = (1/h) int_0^h e^{A s} (h - s) ds B.
            block = np.zeros((count, n + 2 * m, n + 2 * m))
            block[:, :n, :n] = a * h
            block[:, :n, n:n + m] = b * h
            block[:, n:n + m, n + m:] = np.eye(m)
            e = scipy.linalg.expm(block)
            phi = e[:, :n, :n]
            g1 = e[:, :n, n:n + m]
            g2 = e[:, :n, n + m:]
            if self.discretisation == "zoh":
                gamma0, gamma1 = g1, np.zeros((count, n, m))
            else:  # foh: u(t) = u[k] + (u[k+1] - u[k]) (t - t_k) / h
                gamma0, gamma1 = g1 - g2, g2
        top = np.concatenate([phi, gamma0, gamma1], axis=2)
        meas = self.measured_from_state @ top
        meas[:, :, n + m:] += self.measured_from_input
        step = np.concatenate([top, meas], axis=1)
        return [LevelMatrices(current_a=float(currents[i]), freq_hz=freq,
                              stiffness_n_per_m=float(ks[i]), damping_n_s_per_m=float(cs[i]),
                              phi=np.ascontiguousarray(phi[i]),
                              gamma0=np.ascontiguousarray(gamma0[i]),
                              gamma1=np.ascontiguousarray(gamma1[i]),
                              step=np.ascontiguousarray(step[i]))
                for i in range(count)]

    # ----------------------------------------------------------------- outputs
    def accelerations(
        self,
        states: NDArray[np.float64],
        inputs: NDArray[np.float64],
        stiffness_n_per_m: ArrayLike,
        damping_n_s_per_m: ArrayLike,
    ) -> NDArray[np.float64]:
        """Absolute accelerations [m/s^2] of every DOF, vectorised over leading axes.

        Parameters
        ----------
        states : ndarray, shape (..., 12)
            ``z = [x, x']``.
        inputs : ndarray, shape (..., 2)
            ``u = [x0, x0']``.
        stiffness_n_per_m, damping_n_s_per_m : array_like, shape (...)
            MRE element coefficients in force at each sample.
        """
        acc = states @ self.accel_from_state.T
        acc += inputs @ self.accel_from_input.T
        force = self.mre_force_n(states, inputs, stiffness_n_per_m, damping_n_s_per_m)
        acc[..., self.connector_index] += force / self.connector_mass_kg
        return acc

    def output_matrix(self, level: LevelMatrices) -> NDArray[np.float64]:
        """``[accelerations; MRE force] = M @ [z, u]`` at one level, shape (n_dof + 1, 14).

        Rows ``0..n_dof-1``: :meth:`accelerations` [m/s^2]; last row: :meth:`mre_force_n`
        [N] (Eq. 5-19), both linear in the state and input for the level's ``k``, ``c``. The
        per-step stepper evaluates it in one product (the same values as the two methods up
        to rounding, ~1e-16 relative). Cached on the level.
        """
        cached = level.power_cache.get("output_matrix")
        if cached is not None:
            return cached
        n, j, n2 = self.n_dof, self.connector_index, self.n_state
        force = np.zeros(n2 + 2)
        force[j], force[n + j] = -level.stiffness_n_per_m, -level.damping_n_s_per_m
        force[n2], force[n2 + 1] = level.stiffness_n_per_m, level.damping_n_s_per_m
        matrix = np.zeros((n + 1, n2 + 2))
        matrix[:n, :n2] = self.accel_from_state
        matrix[:n, n2:] = self.accel_from_input
        matrix[j] += force / self.connector_mass_kg
        matrix[n] = force
        level.power_cache["output_matrix"] = matrix
        return matrix

    def mre_force_n(self, states: NDArray[np.float64], inputs: NDArray[np.float64],
                    stiffness_n_per_m: ArrayLike, damping_n_s_per_m: ArrayLike
                    ) -> NDArray[np.float64]:
        """MRE force on the connector [N] (thesis Eq. 5-19), vectorised."""
        j, n = self.connector_index, self.n_dof
        return (np.asarray(stiffness_n_per_m) * (inputs[..., 0] - states[..., j])
                + np.asarray(damping_n_s_per_m) * (inputs[..., 1] - states[..., n + j]))

    def level_table(self, freq_hz: float) -> tuple[NDArray[np.float64], NDArray[np.float64],
                                                   NDArray[np.float64]]:
        """Step matrices of every current level at one frequency, for the batch path.

        Returns
        -------
        step : ndarray, shape (n_levels, 14, 16)
            ``LevelMatrices.step`` of levels ``0, dI, 2 dI, ..., max_current_a``.
        stiffness_n_per_m, damping_n_s_per_m : ndarray, shape (n_levels,)
        """
        fkey = round(freq_hz / self.freq_resolution_hz)
        table = self._tables.get(fkey)
        if table is not None:
            return table
        n_levels = round(self.max_current_a / self.current_resolution_a) + 1
        missing = [i for i in range(n_levels) if (i, fkey) not in self._cache]
        if missing:
            freq = fkey * self.freq_resolution_hz
            currents = np.array([self.key_values((i, fkey))[0] for i in missing])
            ks = np.asarray(self.mre.stiffness_n_per_m(currents, freq), dtype=float)
            cs = np.asarray(self.mre.damping_n_s_per_m(currents, freq), dtype=float)
            computed = dict(zip(missing, self._discretise_many(currents, freq, ks, cs),
                                strict=True))
        else:
            computed = {}
        levels = [computed[i] if i in computed else self.level((i, fkey))
                  for i in range(n_levels)]
        for i, lv in computed.items():
            if len(self._cache) < self._cache_size:
                self._cache[(i, fkey)] = lv
        table = (np.stack([lv.step for lv in levels]),
                 np.array([lv.stiffness_n_per_m for lv in levels]),
                 np.array([lv.damping_n_s_per_m for lv in levels]))
        self._tables[fkey] = table
        return table


def default_plant(**options: object) -> DiscretePlant:
    """The thesis seat (packaged isolator file) as a :class:`DiscretePlant`; options as there."""
    return DiscretePlant(None, None, **options)  # type: ignore[arg-type]
