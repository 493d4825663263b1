"""Magnetic circuit (Eqs 4-5..4-16) and isolator design (Eqs 4-17..4-19) vs Table 4.3, Eq 4-23."""

from __future__ import annotations

import math

import numpy as np
import pytest

from mreseat_core.errors import ParameterError
from mreseat_design.isolator_design import DesignLimits, _constraints, design_isolator
from mreseat_plant.mre.magnetic_circuit import (
    TABLE_4_3_GEOMETRY,
    TABLE_4_3_TURNS_PER_COIL,
    CircuitConstants,
    IsolatorGeometry,
    analyse_circuit,
    awg_at_least,
    core_length_mm,
)
from mreseat_plant.mre.material import TABLE_4_1_STRAIN_15


def test_core_length_eq_4_16() -> None:
    """Eqs 4-10..4-14 summed equal the closed form of Eq. 4-16 (410 mm for Table 4.3)."""
    assert core_length_mm(TABLE_4_3_GEOMETRY) == pytest.approx(410.0, abs=1e-12)
    rng = np.random.default_rng(0)
    for _ in range(20):
        x = rng.uniform(1, 100, 7)
        g = IsolatorGeometry(*x)
        closed = 5 * x[0] + 2 * x[1] + 4 * x[3] + 2 * x[4] + 2 * x[6]
        assert core_length_mm(g) == pytest.approx(closed, rel=1e-12)


def test_b_per_current_eq_4_23_reading() -> None:
    """Thesis Eq. 4-23: B = 0.2705 I, from Eq. 4-9 with Table 4.3, 1838 turns per coil x 2
    coils and l_MRE = x2 per pad (docs/mre_isolator.md). Tolerance 1 % (issue 3)."""
    r = analyse_circuit(TABLE_4_3_GEOMETRY, turns_per_coil=TABLE_4_3_TURNS_PER_COIL)
    assert r.turns_total == 2 * 1838
    assert r.b_per_current_t_per_a == pytest.approx(0.2705, rel=0.01)
    # Hand evaluation of Eq. 4-9 with these numbers.
    by_hand = 4e-7 * math.pi * 3676 / ((2 * 25 / 3 + 410 / 1000) * 1e-3)
    assert r.b_per_current_t_per_a == pytest.approx(by_hand, rel=1e-12)


def test_other_readings_miss_eq_4_23() -> None:
    """The alternative readings are documented as NOT reproducing 0.2705 T/A."""
    eq47 = analyse_circuit(TABLE_4_3_GEOMETRY)           # Eq. 4-7 turns: 2 x 1753.7
    assert eq47.turns_per_coil == pytest.approx(0.8 * 20 * 45 / (math.pi * 0.723**2 / 4),
                                                rel=1e-12)
    assert eq47.b_per_current_t_per_a == pytest.approx(0.2581, rel=1e-3)   # -4.6 %
    one_coil = analyse_circuit(TABLE_4_3_GEOMETRY, CircuitConstants(n_coils=1),
                               turns_per_coil=1838)
    assert one_coil.b_per_current_t_per_a == pytest.approx(0.2705 / 2, rel=1e-3)


def test_current_density_and_awg() -> None:
    """x6 = 0.723 mm is AWG 21, the thinnest AWG wire with CD = I/A_wire <= 5 A/mm^2 at 2 A."""
    min_diameter = math.sqrt(4 * 2.0 / (5.0 * math.pi))   # 0.7136 mm
    assert awg_at_least(min_diameter) == 0.723
    r = analyse_circuit(TABLE_4_3_GEOMETRY)
    assert 2.0 * r.current_density_a_per_mm2_per_a == pytest.approx(4.8715, rel=1e-4)
    with pytest.raises(ParameterError, match=r"diameter_mm=3\.0 is out of range"):
        awg_at_least(3.0)


def test_table_4_3_point_is_feasible_in_our_constraint_model() -> None:
    cons = _constraints(np.array(TABLE_4_3_GEOMETRY.as_vector()), 20.0, DesignLimits(),
                        CircuitConstants(), TABLE_4_1_STRAIN_15, "parallel")
    assert min(cons.values()) > 0.0
    # With Eq. 4-20 as printed (pads in series, A/l = 0.06 m) k_on >= 20 kN/m fails.
    cons_series = _constraints(np.array(TABLE_4_3_GEOMETRY.as_vector()), 20.0, DesignLimits(),
                               CircuitConstants(), TABLE_4_1_STRAIN_15, "eq_4_20")
    assert cons_series["k_on"] < 0.0


def test_design_seeded_short_run() -> None:
    """A small seeded budget reaches the documented optimum: x1, x2, x3 at their Table 4.3
    lower bounds and x6 = 0.723 mm (as the thesis); x4/x5 set by the 25 kg mass limit of
    our mass model, so B/I exceeds the thesis's (known deviation, docs/mre_isolator.md)."""
    res = design_isolator(seed=1, maxiter=40, popsize=10, progress=False)
    assert res.success
    assert res.geometry.x1_mm == pytest.approx(30.0, rel=1e-3)
    assert res.geometry.x2_mm == pytest.approx(25.0, rel=1e-3)
    assert res.geometry.x3_mm == pytest.approx(100.0, rel=1e-3)
    assert res.geometry.x6_mm == 0.723
    assert res.report.mass_kg == pytest.approx(25.0, rel=1e-3)
    # The thesis point is feasible, so the optimum must be at least as good.
    thesis = analyse_circuit(TABLE_4_3_GEOMETRY)
    assert res.report.b_per_current_t_per_a >= thesis.b_per_current_t_per_a
    a = design_isolator(seed=1, maxiter=40, popsize=10, progress=False)
    assert a.geometry == res.geometry  # seeded: repeatable
