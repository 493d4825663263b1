"""Switches of a simulation run: discretisation, delay, coil, MRE frequency, initial state."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from functools import lru_cache

from mreseat_core.errors import ParameterError
from mreseat_core.validation import require_non_negative, require_positive
from mreseat_plant.models.human import HEAD, LOWER_TORSO, UPPER_TORSO, VISCERA, HumanParameters
from mreseat_plant.simulation.coil import CoilDriverParameters
from mreseat_plant.simulation.plant import DISCRETISATIONS, DiscretePlant

__all__ = [
    "DEFAULT_MRE_FREQ_HZ",
    "INITIAL_STATES",
    "MRE_FREQUENCY_MODES",
    "SimulationConfig",
    "default_plant_for",
    "plant_for",
]

MRE_FREQUENCY_MODES = ("fixed", "online")
"""How the frequency of ``G'(B, f)``, ``G''(B, f)`` is chosen in the time domain."""

INITIAL_STATES = ("floor", "rest")
"""``"floor"``: every mass moves with the floor at t = 0 (rigid-body start, no jolt);
``"rest"``: all states zero (the thesis's implicit start)."""

DEFAULT_MRE_FREQ_HZ = 10.0
"""Fixed MRE evaluation frequency [Hz]; the project's design frequency
(:data:`mreseat_plant.mre.suspension.DESIGN_FREQ_HZ`, top of the 4-10 Hz band)."""


@dataclass(frozen=True, slots=True)
class SimulationConfig:
    """Options of :func:`~mreseat_plant.simulation.run.simulate` and the stepper.

    Parameters
    ----------
    discretisation : {"foh", "zoh", "euler"}
        Plant discretisation (default ``"foh"``; ``"euler"`` is thesis Eq. 5-14).
    control_delay_steps : int
        Extra whole-step delay of the current command (0 = none; 1 = the one-sample
        delay of a controller whose output is only used at the next sample).
    coil : CoilDriverParameters or None
        Coil driver lag/slew/limit; ``None`` = the thesis's ideal coil (command clamped
        to ``0..max_current_a`` and applied at once).
    mre_frequency : {"fixed", "online"}
        ``"fixed"``: evaluate ``G'``, ``G''`` at ``mre_freq_hz``. ``"online"``: at the
        dominant frequency of the MRE deflection estimated online (Rice's formula,
        ``f = sqrt(<d'^2> / <d^2>) / (2 pi)``, exponential averages of time constant
        ``mre_freq_time_constant_s``), clamped to ``mre_freq_bounds_hz``.
    mre_freq_hz : float
        Fixed frequency [Hz], and the online estimator's start value (default 10 Hz).
    mre_freq_bounds_hz : (float, float)
        Clamp of the online estimate [Hz] (default 0.5-50 Hz).
    mre_freq_time_constant_s : float
        Averaging time constant of the online estimate [s] (default 0.5 s).
    initial_state : {"floor", "rest"}
        See :data:`INITIAL_STATES` (default ``"floor"``).
    initial_current_a : float
        Coil current at t = 0 [A] (default 0 A).
    current_resolution_a : float
        Current quantum of the cached discrete levels [A] (default 1 mA).
    freq_resolution_hz : float
        Frequency quantum of the cached discrete levels [Hz] (default 0.1 Hz).
    occupant : HumanParameters or None
        The seated occupant of the default plant; ``None`` = thesis Table 2.1. Every run
        that builds its plant from the config (``simulate``, ``simulate_batch``, the
        stepper, offline references tuned with the config) then carries this occupant.
    """

    discretisation: str = "foh"
    control_delay_steps: int = 0
    coil: CoilDriverParameters | None = None
    mre_frequency: str = "fixed"
    mre_freq_hz: float = DEFAULT_MRE_FREQ_HZ
    mre_freq_bounds_hz: tuple[float, float] = field(default=(0.5, 50.0))
    mre_freq_time_constant_s: float = 0.5
    initial_state: str = "floor"
    initial_current_a: float = 0.0
    current_resolution_a: float = 1e-3
    freq_resolution_hz: float = 0.1
    occupant: HumanParameters | None = None

    def __post_init__(self) -> None:
        if self.discretisation not in DISCRETISATIONS:
            msg = (f"discretisation={self.discretisation!r} is unknown; expected one of "
                   f"{DISCRETISATIONS}")
            raise ParameterError(msg)
        delay = self.control_delay_steps
        if not isinstance(delay, int) or isinstance(delay, bool) or delay < 0:
            msg = (f"control_delay_steps={delay!r} is out of range; expected an integer "
                   ">= 0 steps")
            raise ParameterError(msg)
        if self.coil is not None and not isinstance(self.coil, CoilDriverParameters):
            msg = f"coil={self.coil!r} is not CoilDriverParameters or None"
            raise ParameterError(msg)
        if self.mre_frequency not in MRE_FREQUENCY_MODES:
            msg = (f"mre_frequency={self.mre_frequency!r} is unknown; expected one of "
                   f"{MRE_FREQUENCY_MODES}")
            raise ParameterError(msg)
        require_positive("mre_freq_hz", self.mre_freq_hz, "Hz")
        lo, hi = self.mre_freq_bounds_hz
        if not (math.isfinite(lo) and math.isfinite(hi) and 0.0 < lo <= hi):
            msg = (f"mre_freq_bounds_hz={self.mre_freq_bounds_hz!r} is out of range; expected "
                   "0 < low <= high Hz")
            raise ParameterError(msg)
        require_positive("mre_freq_time_constant_s", self.mre_freq_time_constant_s, "s")
        if self.initial_state not in INITIAL_STATES:
            msg = (f"initial_state={self.initial_state!r} is unknown; expected one of "
                   f"{INITIAL_STATES}")
            raise ParameterError(msg)
        require_non_negative("initial_current_a", self.initial_current_a, "A")
        require_positive("current_resolution_a", self.current_resolution_a, "A")
        require_positive("freq_resolution_hz", self.freq_resolution_hz, "Hz")
        if self.occupant is not None and not isinstance(self.occupant, HumanParameters):
            msg = f"occupant={self.occupant!r} is not HumanParameters or None"
            raise ParameterError(msg)

    @property
    def ideal_coil(self) -> bool:
        """True when the coil follows the command at once (``coil is None``)."""
        return self.coil is None


@lru_cache(maxsize=8)
def _default_plant(dt_s: float, discretisation: str, current_resolution_a: float,
                   freq_resolution_hz: float, occupant: HumanParameters | None,
                   ) -> DiscretePlant:
    model = mre = None
    if occupant is not None:
        from mreseat_plant.models.seat import mre_seat_model
        from mreseat_plant.mre.isolator import default_isolator_path, load_isolator_file

        packaged = load_isolator_file(default_isolator_path())
        mre = packaged.isolator
        model = mre_seat_model(0.0, 0.0, seat=packaged.seat, human=occupant)
    return DiscretePlant(model, mre, dt_s=dt_s, discretisation=discretisation,
                         current_resolution_a=current_resolution_a,
                         freq_resolution_hz=freq_resolution_hz)


def default_plant_for(config: SimulationConfig, dt_s: float) -> DiscretePlant:
    """The thesis seat (packaged isolator) discretised as ``config`` asks, at ``dt_s`` [s].

    Plants are cached (their level matrices are the expensive part), keyed by the step,
    the discretisation options and the occupant.
    """
    return _default_plant(float(dt_s), config.discretisation, config.current_resolution_a,
                          config.freq_resolution_hz, config.occupant)


def _carries(plant: DiscretePlant, occupant: HumanParameters) -> bool:
    """Whether the occupant masses of ``plant`` are those of ``occupant``."""
    masses = {HEAD: occupant.m4_kg, UPPER_TORSO: occupant.m3_kg, VISCERA: occupant.m2_kg,
              LOWER_TORSO: occupant.m1_kg}
    return all(float(plant.model.mass_kg[plant.model.index(dof)]) == mass
               for dof, mass in masses.items())


def plant_for(plant: DiscretePlant | None, config: SimulationConfig, dt_s: float) -> DiscretePlant:
    """``plant``, or the default plant of ``config`` at ``dt_s`` [s] when it is None.

    Raises
    ------
    ParameterError
        ``plant`` was discretised differently from ``config.discretisation``, or a plant
        other than the config's own default is given with ``config.occupant``.
    """
    if plant is None:
        return default_plant_for(config, dt_s)
    if config.occupant is not None and not _carries(plant, config.occupant):
        msg = ("config.occupant is set and the given plant carries another occupant; give the "
               "occupant in one place (the config's occupant builds the plant, or build the "
               "plant with it)")
        raise ParameterError(msg)
    if plant.discretisation != config.discretisation:
        msg = (f"plant discretisation {plant.discretisation!r} differs from config "
               f"discretisation {config.discretisation!r}")
        raise ParameterError(msg)
    return plant
