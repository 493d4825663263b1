"""``mreseat human``: STH, DPM and apparent mass of the 4-DOF seated human (thesis ch. 2)."""

from __future__ import annotations

import argparse
import sys

import numpy as np

from mreseat_core.strict_json import strict_json
from mreseat_plant.models.human import (
    HumanParameters,
    apparent_mass,
    driving_point_impedance,
    seat_to_head_transmissibility,
)


def register(subparsers: argparse._SubParsersAction) -> None:  # type: ignore[type-arg]
    """Add the ``human`` subcommand."""
    parser = subparsers.add_parser(
        "human",
        help="seat-to-head transmissibility, driving-point impedance and apparent mass (ch. 2)",
        description="Frequency response of the Wan & Schimmels 4-DOF seated human (Table 2.1).",
    )
    parser.add_argument("--freq", type=float, nargs="+", default=[1.0, 2.0, 4.0, 5.0, 8.0, 10.0],
                        metavar="HZ", help="frequencies [Hz] (default: %(default)s)")
    parser.add_argument("--occupant", metavar="YAML",
                        help="occupant parameters (HumanParameters fields); default Table 2.1")
    parser.add_argument("--json", action="store_true", help="print one JSON document")
    parser.set_defaults(func=command)


def command(args: argparse.Namespace) -> int:
    """Print |STH|, |DPM| and |AM| with phases at the requested frequencies."""
    params = HumanParameters.from_yaml(args.occupant) if args.occupant else HumanParameters()
    freq = np.asarray(args.freq, dtype=float)
    sth = seat_to_head_transmissibility(freq, params)
    dpm = driving_point_impedance(freq, params)
    am = apparent_mass(freq, params)
    rows = [
        {
            "frequency_hz": float(f),
            "sth_magnitude": float(abs(s)),
            "sth_phase_deg": float(np.degrees(np.angle(s))),
            "dpm_magnitude_n_s_per_m": float(abs(d)),
            "dpm_phase_deg": float(np.degrees(np.angle(d))),
            "am_magnitude_kg": float(abs(a)),
            "am_phase_deg": float(np.degrees(np.angle(a))),
        }
        for f, s, d, a in zip(freq, sth, dpm, am, strict=True)
    ]
    if args.json:
        print(strict_json(rows, indent=2))
        return 0
    out = sys.stdout
    out.write(f"{'f [Hz]':>8} {'|STH|':>8} {'STH deg':>8} {'|DPM| [Ns/m]':>13} "
              f"{'DPM deg':>8} {'|AM| [kg]':>10} {'AM deg':>8}\n")
    for row in rows:
        out.write(f"{row['frequency_hz']:8.3f} {row['sth_magnitude']:8.4f} "
                  f"{row['sth_phase_deg']:8.2f} {row['dpm_magnitude_n_s_per_m']:13.2f} "
                  f"{row['dpm_phase_deg']:8.2f} {row['am_magnitude_kg']:10.3f} "
                  f"{row['am_phase_deg']:8.2f}\n")
    return 0
