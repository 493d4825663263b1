"""The evaluation cases: the tuning set and the held-out set of issue 13, section 3.

Tuning set: the five excitations of ``mreseat compare-thesis --controllers`` (``bell412``,
``noise``, ``bell412-noise`` 10 s, ``bump`` 2 s, ``sweep`` 20 s) with seeds 0-9 and the
Table 2.1 occupant on the ideal coil. The controllers' defaults were chosen on these (seed 0).

Held-out set (readings in docs/controllers.md, "Evaluation"):

* ``noise`` and ``bell412-noise`` with seeds 100-109 (other random records);
* the bump of Eq. 5-52 with other durations: ``omega0`` = 5 (one 0.4 s bump, at
  1.2-1.6 s) and 20 (0.1 s, at 0.3-0.4 s) instead of 10 (0.2 s), so the shock holds other
  frequencies (5 and 20 Hz instead of 10 Hz); the record is ``8 / omega0 + 1.2`` s, so the
  seat has the 1.2 s after the bump that the 2 s record of the tuning bump gives it;
* the pure Bell-412 profile (deterministic) with the rotor speed +3 % and -3 % (every N/rev
  frequency shifted) and the amplitudes x0.5 and x2;
* ``bell412-noise`` (seeds 0-9) with occupants of 55 kg and 98 kg: the Table 2.1 masses
  scaled to that seated mass (:meth:`~mreseat_plant.models.human.HumanParameters.
  scaled_to_mass`; the thesis's "total human mass" is 60.67 kg);
* ``bell412-noise`` (seeds 0-9) and the bump with the coil lag model (``tau`` = 20 ms and
  the default 200 A/s slew of :class:`~mreseat_plant.simulation.coil.CoilDriverParameters`,
  as ``mreseat simulate --coil-tau 0.02``) instead of the ideal coil.

A deterministic case (no noise) has one seed: every seed gives the same record.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import TYPE_CHECKING

from mreseat_core.errors import ParameterError

if TYPE_CHECKING:  # the simulation stack is imported when a case is built
    from mreseat_plant.excitation.profiles import FloorExcitation
    from mreseat_plant.simulation.config import SimulationConfig

__all__ = [
    "CASE_SETS",
    "COIL_LAG_TIME_CONSTANT_S",
    "HELD_OUT_SEEDS",
    "TUNING_SEEDS",
    "EvaluationCase",
    "evaluation_cases",
    "held_out_cases",
    "tuning_cases",
]

TUNING_SEEDS = tuple(range(10))
"""Seeds of the tuning set (issue 13: 0-9)."""

HELD_OUT_SEEDS = tuple(range(100, 110))
"""Seeds of the held-out random records (issue 13: 100-109)."""

COIL_LAG_TIME_CONSTANT_S = 0.02
"""``tau`` of the held-out coil lag model [s] (issue 13: 20 ms)."""

RANDOM_EXCITATIONS = ("noise", "bell412-noise")
"""Excitations whose record depends on the seed."""

BUMP_OMEGA0 = 10.0
"""Eq. 5-52's ``w0`` of the tuning bump."""

CASE_SETS = ("tuning", "held-out", "all")
"""Values of ``mreseat compare-thesis --controllers --cases``."""


@dataclass(frozen=True, slots=True)
class EvaluationCase:
    """One evaluation case: an excitation, its seeds, the occupant and the coil.

    Parameters
    ----------
    name : str
        Label of the case (a column of the table, ``case`` in the JSON rows).
    excitation : str
        Base excitation: ``bell412``, ``noise``, ``bell412-noise``, ``bump`` or ``sweep``.
    duration_s : float
        Record length [s].
    seeds : tuple of int
        Seeds of the records (one for a deterministic excitation).
    held_out : bool
        Not part of the tuning set.
    description : str
        What differs from the tuning case.
    amplitude_scale, rotor_speed_scale : float
        Bell-412 amplitude and rotor speed factors (1 = Table 5.1).
    bump_omega0 : float
        Eq. 5-52's ``w0`` (10 = the thesis's bump, 0.2 s long).
    occupant_mass_kg : float or None
        Seated mass of the occupant [kg]; None = Table 2.1 (60.67 kg).
    coil_time_constant_s : float or None
        Coil lag ``tau`` [s]; None = the ideal coil.
    """

    name: str
    excitation: str
    duration_s: float
    seeds: tuple[int, ...]
    held_out: bool
    description: str = ""
    amplitude_scale: float = 1.0
    rotor_speed_scale: float = 1.0
    bump_omega0: float = BUMP_OMEGA0
    occupant_mass_kg: float | None = None
    coil_time_constant_s: float | None = None

    def __post_init__(self) -> None:
        from mreseat_plant.excitation.profiles import EXCITATION_NAMES

        if self.excitation not in EXCITATION_NAMES:
            msg = (f"excitation={self.excitation!r} is unknown; expected one of "
                   f"{EXCITATION_NAMES}")
            raise ParameterError(msg)
        if not self.seeds:
            msg = f"case {self.name!r} has no seeds; expected at least one"
            raise ParameterError(msg)
        if not self.random and len(self.seeds) != 1:
            msg = (f"case {self.name!r} is deterministic ({self.excitation}) and has "
                   f"{len(self.seeds)} seeds; expected one")
            raise ParameterError(msg)

    @property
    def random(self) -> bool:
        """Whether the record depends on the seed (noise in it)."""
        return self.excitation in RANDOM_EXCITATIONS

    def with_seed_count(self, n_seeds: int) -> EvaluationCase:
        """The case on its first ``n_seeds`` seeds (a deterministic case keeps its one)."""
        if int(n_seeds) != n_seeds or n_seeds < 1:
            msg = f"n_seeds={n_seeds!r} is out of range; expected an integer >= 1"
            raise ParameterError(msg)
        if not self.random:
            return self
        if n_seeds > len(self.seeds):
            msg = (f"n_seeds={n_seeds!r} is out of range for case {self.name!r}; expected "
                   f"<= {len(self.seeds)}")
            raise ParameterError(msg)
        return replace(self, seeds=self.seeds[:int(n_seeds)])

    def build_excitation(self, seed: int, fs_hz: float = 1000.0) -> FloorExcitation:
        """The floor record of this case for ``seed``."""
        from mreseat_plant.excitation.profiles import (
            FloorExcitation,
            bell412,
            bump,
            make_excitation,
            noise,
        )

        d = self.duration_s
        if self.excitation in ("bell412", "bell412-noise"):
            total = bell412(d, fs_hz, scale=self.amplitude_scale,
                            rotor_speed_scale=self.rotor_speed_scale)
            if self.excitation == "bell412-noise":
                total = total + noise(d, fs_hz, seed)
            return FloorExcitation(self.excitation, total.fs_hz, total.accel_m_per_s2,
                                   total.velocity_m_per_s, total.displacement_m, total.time_s)
        if self.excitation == "bump":
            return bump(d, fs_hz, omega0=self.bump_omega0)
        return make_excitation(self.excitation, d, fs_hz, seed)

    def config(self) -> SimulationConfig:
        """The simulation config of this case (occupant, coil)."""
        from mreseat_plant.models.human import HumanParameters
        from mreseat_plant.simulation.coil import CoilDriverParameters
        from mreseat_plant.simulation.config import SimulationConfig

        occupant = (None if self.occupant_mass_kg is None
                    else HumanParameters().scaled_to_mass(self.occupant_mass_kg))
        coil = (None if self.coil_time_constant_s is None
                else CoilDriverParameters(time_constant_s=self.coil_time_constant_s))
        return SimulationConfig(coil=coil, occupant=occupant)


def _bump_duration_s(omega0: float) -> float:
    return 8.0 / omega0 + 1.2


def tuning_cases() -> tuple[EvaluationCase, ...]:
    """The five excitations of the controller comparison, seeds 0-9, default occupant."""
    one = (TUNING_SEEDS[0],)
    return (
        EvaluationCase("bell412", "bell412", 10.0, one, False, "Table 5.1 harmonics"),
        EvaluationCase("noise", "noise", 10.0, TUNING_SEEDS, False, "0.223 m/s^2 noise"),
        EvaluationCase("bell412-noise", "bell412-noise", 10.0, TUNING_SEEDS, False,
                       "harmonics + noise"),
        EvaluationCase("bump", "bump", 2.0, one, False, "Eq. 5-52, 0.2 s"),
        EvaluationCase("sweep", "sweep", 20.0, one, False, "1-40 Hz log sweep"),
    )


def held_out_cases() -> tuple[EvaluationCase, ...]:
    """The held-out cases of issue 13 (see the module docstring)."""
    one = (TUNING_SEEDS[0],)
    lag = COIL_LAG_TIME_CONSTANT_S
    return (
        EvaluationCase("noise s100-109", "noise", 10.0, HELD_OUT_SEEDS, True,
                       "seeds 100-109"),
        EvaluationCase("bell412-noise s100-109", "bell412-noise", 10.0, HELD_OUT_SEEDS, True,
                       "seeds 100-109"),
        EvaluationCase("bump 0.4 s", "bump", _bump_duration_s(5.0), one, True,
                       "Eq. 5-52 with w0 = 5: one 0.4 s bump", bump_omega0=5.0),
        EvaluationCase("bump 0.1 s", "bump", _bump_duration_s(20.0), one, True,
                       "Eq. 5-52 with w0 = 20: one 0.1 s bump", bump_omega0=20.0),
        EvaluationCase("bell412 rotor +3 %", "bell412", 10.0, one, True,
                       "rotor speed x1.03", rotor_speed_scale=1.03),
        EvaluationCase("bell412 rotor -3 %", "bell412", 10.0, one, True,
                       "rotor speed x0.97", rotor_speed_scale=0.97),
        EvaluationCase("bell412 x0.5", "bell412", 10.0, one, True, "amplitudes x0.5",
                       amplitude_scale=0.5),
        EvaluationCase("bell412 x2", "bell412", 10.0, one, True, "amplitudes x2",
                       amplitude_scale=2.0),
        EvaluationCase("bell412-noise 55 kg", "bell412-noise", 10.0, TUNING_SEEDS, True,
                       "occupant of 55 kg", occupant_mass_kg=55.0),
        EvaluationCase("bell412-noise 98 kg", "bell412-noise", 10.0, TUNING_SEEDS, True,
                       "occupant of 98 kg", occupant_mass_kg=98.0),
        EvaluationCase("bell412-noise lag", "bell412-noise", 10.0, TUNING_SEEDS, True,
                       "coil lag 20 ms", coil_time_constant_s=lag),
        EvaluationCase("bump lag", "bump", 2.0, one, True, "coil lag 20 ms",
                       coil_time_constant_s=lag),
    )


def evaluation_cases(which: str = "all", n_seeds: int = 10) -> tuple[EvaluationCase, ...]:
    """The cases of ``which`` (``"tuning"``, ``"held-out"`` or ``"all"``) on ``n_seeds`` seeds.

    Raises
    ------
    ParameterError
        Unknown set, or ``n_seeds`` outside 1..10.
    """
    if which not in CASE_SETS:
        msg = f"cases={which!r} is unknown; expected one of {CASE_SETS}"
        raise ParameterError(msg)
    cases = (tuning_cases() if which in ("tuning", "all") else ()) + (
        held_out_cases() if which in ("held-out", "all") else ())
    return tuple(case.with_seed_count(n_seeds) for case in cases)
