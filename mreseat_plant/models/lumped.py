"""Linear lumped-mass chains driven by a moving base (the floor or the seat surface).

A :class:`LumpedModel` is a set of named point masses joined by spring-damper
elements. An element joins two masses, or one mass and the moving base
``BASE``. Every model of the thesis is one of these: the 4-DOF seated human of
Wan & Schimmels (Eqs 2-1..2-4), the 5-DOF human + passive seat (Eqs 3-10..3-14)
and the 6-DOF human + seat + MRE isolator (Eqs 4-24..4-29).

Conventions
-----------
Equations of motion (thesis Eq. 2-5 and Eq. 5-10)::

    M x'' + C x' + K x = K_b x0 + C_b x0'

with ``x`` the absolute vertical displacements [m] of the masses in the order of
``dof_names`` and ``x0`` the base displacement [m]. ``K_b`` and ``C_b`` are the
columns ``B`` of thesis Eq. 2-9 (``[k1, c1]`` in the last row of the 4-DOF
model). Frequencies are in Hz at the public surface; ``omega_rad_s = 2 pi f``.

The state-space form used by the simulation core is ``z = [x, x']`` with input
``u = [x0, x0']``; see :meth:`LumpedModel.state_space`.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field, replace

import numpy as np
from numpy.typing import ArrayLike, NDArray

from mreseat_core.errors import ParameterError
from mreseat_core.validation import require_finite_array, require_non_negative, require_positive

__all__ = ["BASE", "Element", "LumpedModel", "Matrices", "StateSpace"]

BASE = "base"
"""Name of the moving base node (the cab floor, or the seat surface for the human alone)."""


@dataclass(frozen=True, slots=True)
class Element:
    """A massless linear spring and viscous damper in parallel between two nodes.

    Parameters
    ----------
    name : str
        Unique element name, e.g. ``"k1"`` or ``"mre"``.
    node_a, node_b : str
        Names of the two nodes joined; one of them may be :data:`BASE`.
    stiffness_n_per_m : float
        Spring rate [N/m], >= 0.
    damping_n_s_per_m : float
        Viscous damping coefficient [N s/m], >= 0.
    """

    name: str
    node_a: str
    node_b: str
    stiffness_n_per_m: float
    damping_n_s_per_m: float = 0.0

    def __post_init__(self) -> None:
        require_non_negative(f"{self.name}.stiffness_n_per_m", self.stiffness_n_per_m, "N/m")
        require_non_negative(f"{self.name}.damping_n_s_per_m", self.damping_n_s_per_m, "N s/m")
        if self.node_a == self.node_b:
            msg = f"element {self.name!r} joins node {self.node_a!r} to itself"
            raise ParameterError(msg)


@dataclass(frozen=True, slots=True)
class Matrices:
    """Mass, damping and stiffness matrices and the base-input columns (Eq. 2-5)."""

    mass: NDArray[np.float64]
    damping: NDArray[np.float64]
    stiffness: NDArray[np.float64]
    base_stiffness: NDArray[np.float64]
    """``K_b`` [N/m]: force on each mass per metre of base displacement."""
    base_damping: NDArray[np.float64]
    """``C_b`` [N s/m]: force on each mass per m/s of base velocity."""


@dataclass(frozen=True, slots=True)
class StateSpace:
    """Continuous state space ``z' = A z + B u``, ``y = C z + D u``.

    ``z = [x (m), x' (m/s)]`` of the masses, ``u = [x0 (m), x0' (m/s)]`` of the base,
    ``y`` = absolute accelerations [m/s^2] of the masses (same order as ``dof_names``).
    """

    a: NDArray[np.float64]
    b: NDArray[np.float64]
    c: NDArray[np.float64]
    d: NDArray[np.float64]


@dataclass(frozen=True, slots=True)
class LumpedModel:
    """A chain of named masses and spring-damper elements on a moving base.

    Parameters
    ----------
    dof_names : sequence of str
        Names of the masses, in the order of the matrices (thesis order: head first).
    mass_kg : sequence of float
        Mass of each DOF [kg], > 0.
    elements : sequence of Element
        The springs and dampers.
    """

    dof_names: tuple[str, ...]
    mass_kg: tuple[float, ...]
    elements: tuple[Element, ...] = field(default_factory=tuple)

    def __post_init__(self) -> None:
        if len(self.dof_names) != len(self.mass_kg):
            msg = (
                f"dof_names has {len(self.dof_names)} entries but mass_kg has "
                f"{len(self.mass_kg)}; expected one mass per DOF"
            )
            raise ParameterError(msg)
        if len(set(self.dof_names)) != len(self.dof_names) or BASE in self.dof_names:
            msg = f"dof_names={self.dof_names!r} must be unique and must not contain {BASE!r}"
            raise ParameterError(msg)
        for name, mass in zip(self.dof_names, self.mass_kg, strict=True):
            require_positive(f"mass_kg[{name}]", mass, "kg")
        names = [element.name for element in self.elements]
        if len(set(names)) != len(names):
            msg = f"element names {names!r} must be unique"
            raise ParameterError(msg)
        known = {*self.dof_names, BASE}
        for element in self.elements:
            for node in (element.node_a, element.node_b):
                if node not in known:
                    msg = (
                        f"element {element.name!r} refers to unknown node {node!r}; "
                        f"expected one of {sorted(known)!r}"
                    )
                    raise ParameterError(msg)

    # ----------------------------------------------------------------- building
    @property
    def n_dof(self) -> int:
        """Number of degrees of freedom."""
        return len(self.dof_names)

    @property
    def total_mass_kg(self) -> float:
        """Sum of all masses [kg]."""
        return float(sum(self.mass_kg))

    def index(self, dof_name: str) -> int:
        """Row of ``dof_name`` in the matrices."""
        try:
            return self.dof_names.index(dof_name)
        except ValueError:
            msg = f"unknown DOF {dof_name!r}; expected one of {self.dof_names!r}"
            raise ParameterError(msg) from None

    def element(self, name: str) -> Element:
        """The element called ``name``."""
        for element in self.elements:
            if element.name == name:
                return element
        msg = f"unknown element {name!r}; expected one of {[e.name for e in self.elements]!r}"
        raise ParameterError(msg)

    def with_element(
        self,
        name: str,
        *,
        stiffness_n_per_m: float | None = None,
        damping_n_s_per_m: float | None = None,
    ) -> LumpedModel:
        """A copy with element ``name``'s stiffness and/or damping replaced."""
        old = self.element(name)
        new = replace(
            old,
            stiffness_n_per_m=old.stiffness_n_per_m if stiffness_n_per_m is None
            else stiffness_n_per_m,
            damping_n_s_per_m=old.damping_n_s_per_m if damping_n_s_per_m is None
            else damping_n_s_per_m,
        )
        return replace(
            self, elements=tuple(new if e.name == name else e for e in self.elements)
        )

    def with_mass(self, dof_name: str, mass_kg: float) -> LumpedModel:
        """A copy with the mass of ``dof_name`` replaced [kg]."""
        i = self.index(dof_name)
        masses = list(self.mass_kg)
        masses[i] = mass_kg
        return replace(self, mass_kg=tuple(masses))

    def extended(
        self, dof_names: Sequence[str], mass_kg: Sequence[float], elements: Sequence[Element]
    ) -> LumpedModel:
        """A copy with more masses appended and elements added (e.g. a seat under the human)."""
        return LumpedModel(
            dof_names=(*self.dof_names, *dof_names),
            mass_kg=(*self.mass_kg, *mass_kg),
            elements=(*self.elements, *elements),
        )

    def rewired(self, element_name: str, node_a: str, node_b: str) -> LumpedModel:
        """A copy with element ``element_name`` reconnected between ``node_a`` and ``node_b``."""
        old = self.element(element_name)
        new = replace(old, node_a=node_a, node_b=node_b)
        return LumpedModel(
            dof_names=self.dof_names,
            mass_kg=self.mass_kg,
            elements=tuple(new if e.name == element_name else e for e in self.elements),
        )

    # ----------------------------------------------------------------- matrices
    def _assemble(
        self, values: Mapping[str, float],
    ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Assemble an element-value matrix and its base column."""
        n = self.n_dof
        matrix = np.zeros((n, n), dtype=float)
        base = np.zeros(n, dtype=float)
        for element in self.elements:
            value = values[element.name]
            a, b = element.node_a, element.node_b
            if a == BASE or b == BASE:
                i = self.index(b if a == BASE else a)
                matrix[i, i] += value
                base[i] += value
            else:
                i, j = self.index(a), self.index(b)
                matrix[i, i] += value
                matrix[j, j] += value
                matrix[i, j] -= value
                matrix[j, i] -= value
        return matrix, base

    def matrices(self) -> Matrices:
        """M, C, K and the base-input columns (thesis Eqs 2-6..2-9, 3-15, 5-1..5-3)."""
        stiffness, base_stiffness = self._assemble(
            {e.name: e.stiffness_n_per_m for e in self.elements}
        )
        damping, base_damping = self._assemble(
            {e.name: e.damping_n_s_per_m for e in self.elements}
        )
        return Matrices(
            mass=np.diag(np.asarray(self.mass_kg, dtype=float)),
            damping=damping,
            stiffness=stiffness,
            base_stiffness=base_stiffness,
            base_damping=base_damping,
        )

    def state_space(self) -> StateSpace:
        """Continuous state space with ``z = [x, x']``, ``u = [x0, x0']``, ``y = x''``.

        Equivalent to thesis Eqs 5-6..5-11 (there written with ``Y = [x', x]``).
        """
        mats = self.matrices()
        n = self.n_dof
        inv_m = np.diag(1.0 / np.asarray(self.mass_kg, dtype=float))
        acc_from_x = -inv_m @ mats.stiffness
        acc_from_v = -inv_m @ mats.damping
        acc_from_u = inv_m @ np.column_stack([mats.base_stiffness, mats.base_damping])
        a = np.block([[np.zeros((n, n)), np.eye(n)], [acc_from_x, acc_from_v]])
        b = np.vstack([np.zeros((n, 2)), acc_from_u])
        c = np.hstack([acc_from_x, acc_from_v])
        return StateSpace(a=a, b=b, c=c, d=acc_from_u)

    # --------------------------------------------------------------- frequency
    def frequency_response(
        self,
        freq_hz: ArrayLike,
        dynamic_stiffness: Mapping[str, ArrayLike] | None = None,
    ) -> NDArray[np.complex128]:
        """Complex transmissibility ``X_i / X0`` of every mass (thesis Eqs 2-16..2-18).

        Parameters
        ----------
        freq_hz : array_like
            Frequencies [Hz], 1-D, >= 0.
        dynamic_stiffness : mapping of str to array_like, optional
            Per-element complex dynamic stiffness ``k*(f) = k(f) + j omega c(f)`` [N/m] on the
            grid ``freq_hz``, overriding the element's constant ``k + j omega c``. Used for
            the frequency-dependent MRE (``k* = (A/l) (G' + j G'')``, thesis Eqs 4-20/4-21).

        Returns
        -------
        ndarray of complex, shape (n_freq, n_dof)
            Displacement transmissibility, equal to the acceleration transmissibility.
        """
        freqs = require_finite_array("freq_hz", freq_hz)
        if (freqs < 0).any():
            msg = f"freq_hz contains {freqs.min()!r}; expected frequencies >= 0 Hz"
            raise ParameterError(msg)
        overrides = {
            name: np.broadcast_to(np.asarray(values, dtype=complex), freqs.shape)
            for name, values in (dynamic_stiffness or {}).items()
        }
        for name in overrides:
            self.element(name)
        omega = 2.0 * np.pi * freqs
        n = self.n_dof
        mass = np.asarray(self.mass_kg, dtype=float)
        # Assemble per-frequency dynamic stiffness matrices in one batch.
        system = np.zeros((freqs.size, n, n), dtype=np.complex128)
        rhs = np.zeros((freqs.size, n), dtype=np.complex128)
        system[:, range(n), range(n)] -= omega[:, None] ** 2 * mass[None, :]
        for element in self.elements:
            if element.name in overrides:
                k_star = overrides[element.name]
            else:
                k_star = element.stiffness_n_per_m + 1j * omega * element.damping_n_s_per_m
            a, b = element.node_a, element.node_b
            if a == BASE or b == BASE:
                i = self.index(b if a == BASE else a)
                system[:, i, i] += k_star
                rhs[:, i] += k_star
            else:
                i, j = self.index(a), self.index(b)
                system[:, i, i] += k_star
                system[:, j, j] += k_star
                system[:, i, j] -= k_star
                system[:, j, i] -= k_star
        return np.asarray(np.linalg.solve(system, rhs[..., None])[..., 0], dtype=np.complex128)

    def base_force_transmissibility(
        self,
        freq_hz: ArrayLike,
        dynamic_stiffness: Mapping[str, ArrayLike] | None = None,
    ) -> NDArray[np.complex128]:
        """Force that the base exerts on the model per metre of base motion, ``F/X0`` [N/m].

        This is the numerator of the driving-point impedance and the apparent mass
        (thesis Eqs 2-20, 2-21): ``sum over base elements of k*(1 - H_attached)``.
        """
        freqs = require_finite_array("freq_hz", freq_hz)
        response = self.frequency_response(freqs, dynamic_stiffness)
        omega = 2.0 * np.pi * freqs
        overrides = dynamic_stiffness or {}
        total = np.zeros(freqs.size, dtype=complex)
        for element in self.elements:
            if BASE not in (element.node_a, element.node_b):
                continue
            node = element.node_b if element.node_a == BASE else element.node_a
            if element.name in overrides:
                k_star = np.broadcast_to(np.asarray(overrides[element.name], complex), freqs.shape)
            else:
                k_star = element.stiffness_n_per_m + 1j * omega * element.damping_n_s_per_m
            total += k_star * (1.0 - response[:, self.index(node)])
        return total

    def undamped_natural_frequencies_hz(self) -> NDArray[np.float64]:
        """Undamped natural frequencies [Hz] of the model with the base held fixed, ascending."""
        import scipy.linalg

        mats = self.matrices()
        eigenvalues = scipy.linalg.eigh(mats.stiffness, mats.mass, eigvals_only=True)
        return np.sqrt(np.clip(eigenvalues, 0.0, None)) / (2.0 * np.pi)
