"""One case's inputs built: its floor excitation, seat plant, simulation config and controller.

The same builders serve ``mreseat sweep`` and ``mreseat simulate`` (so a study row is
reproduced by one ``simulate`` command). With every parameter at its default they give exactly
what ``simulate`` always ran: ``make_excitation``'s profiles, the cached default plant.

Readings (docs/studies.md):

``rotor_speed_scale``
    Every Bell-412 harmonic of Table 5.1 at ``scale x`` its frequency (the N/rev harmonics
    follow the rotor speed), amplitudes unchanged.
``amplitude_scale``
    The harmonics' amplitudes (the bump's height, the sweep's amplitude) times the scale.
``occupant_mass_kg``
    The 4-DOF occupant (Table 2.1, or ``occupant_file``) scaled to this total model mass: the
    four masses times ``mass / own mass``, stiffness and damping those of the occupant
    (:meth:`~mreseat_plant.models.human.HumanParameters.scaled_to_mass`, the project's one
    reading, issue 13's held-out occupants). It is the seated mass the model represents
    (60.67 kg for Table 2.1), not a body mass. **A causal law is not told it**: it gets the
    case's seat with the nominal occupant (:func:`law_plant`), as the evaluation's held-out
    occupants are run; the offline controllers, which tune on the case's own run, get the
    case's plant.
``parallel_stiffness_n_per_m``, ``series_stiffness_n_per_m``, ``seat_mass_kg``
    Replace the isolator file's ``springs`` values.
"""

from __future__ import annotations

import os
from collections.abc import Mapping
from dataclasses import dataclass, replace
from functools import lru_cache

import numpy as np

from mreseat_control.registry import controller_options, make_controller
from mreseat_core.errors import ParameterError
from mreseat_core.interfaces import Controller
from mreseat_iso2631.sources import read_csv_signal
from mreseat_plant.excitation.profiles import (
    BELL412_AMPLITUDES_G,
    BELL412_FREQS_HZ,
    BUMP_HEIGHT_M,
    STANDARD_GRAVITY_M_PER_S2,
    FloorExcitation,
    bump,
    from_acceleration,
    harmonic,
    make_excitation,
    noise,
    sweep,
)
from mreseat_plant.models.human import HumanParameters
from mreseat_plant.models.seat import MreSeatParameters, mre_seat_model
from mreseat_plant.mre.isolator import IsolatorFile, default_isolator_path, load_isolator_file
from mreseat_plant.simulation.config import SimulationConfig, default_plant_for
from mreseat_plant.simulation.plant import DiscretePlant

__all__ = ["RunInputs", "build_controller", "build_excitation", "build_inputs", "build_plant",
           "law_plant",
           "occupant_parameters"]

SWEEP_AMPLITUDE_M_S2 = 0.05 * STANDARD_GRAVITY_M_PER_S2
"""The default sweep amplitude of :func:`mreseat_plant.excitation.profiles.sweep`."""


@dataclass(frozen=True)
class RunInputs:
    """What one run needs."""

    excitation: FloorExcitation
    plant: DiscretePlant
    config: SimulationConfig
    controller: Controller


def _float(values: Mapping[str, object], name: str, default: float) -> float:
    value = values.get(name)
    return default if value is None else float(value)  # type: ignore[arg-type]


def build_excitation(values: Mapping[str, object]) -> FloorExcitation:
    """The floor excitation of a case (see the module docstring)."""
    name = str(values.get("excitation", "bell412-noise"))
    duration = _float(values, "duration_s", 10.0)
    fs = _float(values, "fs_hz", 1000.0)
    seed = int(values.get("seed", 0) or 0)  # type: ignore[call-overload]
    speed = _float(values, "rotor_speed_scale", 1.0)
    amp = _float(values, "amplitude_scale", 1.0)
    rms = _float(values, "noise_rms_m_s2", 0.223)
    if name == "csv":
        path = values.get("floor_csv")
        if not isinstance(path, str):
            msg = "excitation 'csv' needs floor_csv, a CSV floor record"
            raise ParameterError(msg)
        signal = read_csv_signal(path)
        if abs(signal.fs_hz - fs) > 1e-6 * fs:
            msg = (f"floor_csv {path!r} is sampled at {signal.fs_hz:g} Hz; expected fs_hz="
                   f"{fs:g} Hz")
            raise ParameterError(msg)
        n = min(signal.accel_m_per_s2.size, round(duration * fs))
        return from_acceleration(amp * signal.accel_m_per_s2[:n], fs, name="csv")
    if speed == 1.0 and amp == 1.0 and rms == 0.223:
        return make_excitation(name, duration, fs, seed)
    freqs = np.asarray(BELL412_FREQS_HZ) * speed
    amps = np.asarray(BELL412_AMPLITUDES_G) * STANDARD_GRAVITY_M_PER_S2 * amp
    if name == "bell412":
        return harmonic(freqs, amps, duration, fs, name="bell412")
    if name == "noise":
        return noise(duration, fs, seed, rms_m_per_s2=rms)
    if name == "bell412-noise":
        total = harmonic(freqs, amps, duration, fs, name="bell412") + noise(
            duration, fs, seed, rms_m_per_s2=rms)
        return FloorExcitation("bell412-noise", total.fs_hz, total.accel_m_per_s2,
                               total.velocity_m_per_s, total.displacement_m, total.time_s)
    if name == "bump":
        return bump(duration, fs, height_m=BUMP_HEIGHT_M * amp)
    if name == "sweep":
        return sweep(duration, fs, amplitude_m_per_s2=SWEEP_AMPLITUDE_M_S2 * amp)
    return make_excitation(name, duration, fs, seed)  # raises the unknown-name error


def occupant_parameters(values: Mapping[str, object]) -> HumanParameters:
    """The occupant of a case: its file (or Table 2.1), scaled to ``occupant_mass_kg``."""
    path = values.get("occupant_file")
    human = HumanParameters.from_yaml(path) if isinstance(path, str) else HumanParameters()
    mass = values.get("occupant_mass_kg")
    if mass is None:
        return human
    # the one reading of the project (HumanParameters.scaled_to_mass, issue 13's held-out
    # occupants): the masses scaled, stiffness and damping those of the occupant file
    return human.scaled_to_mass(float(mass))  # type: ignore[arg-type]


@lru_cache(maxsize=32)
def _isolator_file(path: str, mtime_ns: int, size: int) -> IsolatorFile:
    return load_isolator_file(path)


def _load_isolator(path: str) -> IsolatorFile:
    """The isolator file, parsed once per process while it is unchanged (a YAML parse costs
    about as much as a 2 s run's simulation)."""
    try:
        stat = os.stat(path)
    except OSError:
        return load_isolator_file(path)  # raises the ConfigError naming the file
    return _isolator_file(path, stat.st_mtime_ns, stat.st_size)


@lru_cache(maxsize=32)
def _plant(human: HumanParameters, seat: MreSeatParameters, isolator_path: str, dt_s: float,
           discretisation: str, current_resolution_a: float,
           freq_resolution_hz: float) -> DiscretePlant:
    isolator = _load_isolator(isolator_path).isolator
    return DiscretePlant(mre_seat_model(0.0, 0.0, seat=seat, human=human), isolator,
                         dt_s=dt_s, discretisation=discretisation,
                         current_resolution_a=current_resolution_a,
                         freq_resolution_hz=freq_resolution_hz)


def build_plant(values: Mapping[str, object], config: SimulationConfig) -> DiscretePlant:
    """The seat plant of a case (the cached default plant when nothing differs from it)."""
    fs = _float(values, "fs_hz", 1000.0)
    dt = 1.0 / fs
    changes = {key: values.get(key) for key in (
        "occupant_file", "occupant_mass_kg", "isolator_file", "parallel_stiffness_n_per_m",
        "series_stiffness_n_per_m", "seat_mass_kg")}
    if all(v is None for v in changes.values()):
        return default_plant_for(config, dt)
    isolator_path = values.get("isolator_file")
    path = isolator_path if isinstance(isolator_path, str) else str(default_isolator_path())
    seat = _load_isolator(path).seat
    springs = {"parallel_stiffness_n_per_m": values.get("parallel_stiffness_n_per_m"),
               "series_stiffness_n_per_m": values.get("series_stiffness_n_per_m"),
               "seat_mass_kg": values.get("seat_mass_kg")}
    seat = replace(seat, **{k: float(v) for k, v in springs.items()  # type: ignore[arg-type]
                            if v is not None})
    return _plant(occupant_parameters(values), seat, path, dt, config.discretisation,
                  config.current_resolution_a, config.freq_resolution_hz)


def law_plant(values: Mapping[str, object], config: SimulationConfig) -> DiscretePlant | None:
    """The plant a causal law of the case is given: the case's seat and isolator with the
    nominal occupant (``occupant_file`` or Table 2.1, not scaled to ``occupant_mass_kg``);
    None when that is the default plant (the law builds it itself, and may then estimate
    the occupant: ``clipped-optimal``'s ``estimate_occupant``)."""
    nominal = {**values, "occupant_mass_kg": None}
    plant = build_plant(nominal, config)
    return None if plant is default_plant_for(config, plant.dt_s) else plant


def build_controller(name: str, options: Mapping[str, object], excitation: FloorExcitation,
                     config: SimulationConfig, plant: DiscretePlant, *,
                     values: Mapping[str, object]) -> Controller:
    """Controller ``name`` with ``options`` for the case ``values``; one that tunes itself
    gets the case's own run.

    The offline controllers (best constant, the offline bound) accept ``excitation``,
    ``config`` and ``plant``: each case tunes them on its own floor record and seat. A causal
    law (one that takes no ``excitation``) is not told the case's occupant: it gets
    :func:`law_plant` (nothing when that is the default plant: its own default model).
    """
    accepted = controller_options(name)
    opts = dict(options)
    offline = "excitation" in accepted
    if offline:
        opts["excitation"] = excitation
    if "config" in accepted:
        opts["config"] = config
    if "plant" in accepted:
        given = plant if offline else law_plant(values, config)
        if given is not None:
            opts["plant"] = given
    return make_controller(name, **opts)


def build_inputs(values: Mapping[str, object],
                 options: Mapping[str, object] | None = None) -> RunInputs:
    """Everything one case runs on."""
    config = SimulationConfig(discretisation=str(values.get("discretisation", "foh")))
    excitation = build_excitation(values)
    plant = build_plant(values, config)
    controller = build_controller(str(values.get("controller", "passive")), options or {},
                                  excitation, config, plant, values=values)
    return RunInputs(excitation, plant, config, controller)
