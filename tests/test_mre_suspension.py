"""The parallel-series MRE seat (Eqs 4-24..4-35): Tables 4.4/4.5, f_n, Figure 4.14, best current."""

from __future__ import annotations

import warnings

import numpy as np
import pytest
import scipy.signal
from scipy.optimize import brentq

from mreseat_core.errors import ParameterError
from mreseat_plant.models.human import HEAD
from mreseat_plant.mre.isolator import default_isolator
from mreseat_plant.mre.suspension import (
    DESIGN_FREQ_HZ,
    BestCurrentMap,
    best_current_map,
    design_springs,
    equivalent_stiffness_n_per_m,
    evaluate_springs,
    floor_to_head_transmissibility,
    mre_seat_at_current,
    natural_frequency_hz,
    suspended_mass_kg,
)


def test_table_4_5_k_eq_with_thesis_springs() -> None:
    """Table 4.5: k_eq1 = 8935, k_eq2 = 17503 N/m within 1 % (issue 3), reading A/l = 0.15 m,
    Table 4.1, G' at 10 Hz. Ours: 8998 (+0.71 %) and 17672 (+0.97 %)."""
    d = evaluate_springs(1006.0, 50000.0)
    assert d.freq_hz == DESIGN_FREQ_HZ == 10.0
    assert d.k_eq_0a_n_per_m == pytest.approx(8935.0, rel=0.01)
    assert d.k_eq_max_n_per_m == pytest.approx(17503.0, rel=0.01)


def test_k_eq_is_not_quasi_static() -> None:
    """With G' at the 0.2 Hz lowest test frequency (quasi-static) k_eq misses Table 4.5 by ~20 %:
    the thesis evaluated the moduli in the 4-10 Hz band (documented reading)."""
    d = evaluate_springs(1006.0, 50000.0, freq_hz=0.2)
    assert d.k_eq_0a_n_per_m < 0.85 * 8935.0
    assert d.k_eq_max_n_per_m < 0.85 * 17503.0


def test_equivalent_stiffness_closed_form() -> None:
    assert equivalent_stiffness_n_per_m(1000.0, 50000.0, 10000.0) == pytest.approx(
        1000.0 + 50000.0 * 10000.0 / 60000.0, rel=1e-12)


def test_table_4_4_spring_design() -> None:
    """Table 4.4: k_s1 = 1006, k_s2 = 50000 N/m within 1 %. Ours: 1000 (lower bound, -0.6 %) and
    50000 (upper bound): the frequency shift grows with k_s2 and falls with k_s1, and the
    dynamic 7.5 mm limit is not active."""
    d = design_springs(seed=0, maxiter=15, progress=False)
    assert d.parallel_stiffness_n_per_m == pytest.approx(1006.0, rel=0.01)
    assert d.series_stiffness_n_per_m == pytest.approx(50000.0, rel=0.01)
    assert d.peak_dynamic_mre_deflection_m < default_isolator().max_deflection_m


def test_deflection_limit_is_dynamic() -> None:
    """Read as a static limit, 7.5 mm would be violated ninefold by the thesis's own springs:
    the weight of seat + occupant (75.67 kg) shears the pads by ~69 mm at 0 A. A static
    limit drives the optimum to a stiff parallel / soft series pair with a far smaller
    frequency shift, unlike Table 4.4. Hence the limit is read as a dynamic one."""
    thesis = evaluate_springs(1006.0, 50000.0)
    assert thesis.static_mre_deflection_0a_m == pytest.approx(0.0693, rel=0.01)
    static = design_springs(seed=0, maxiter=15, progress=False, deflection_limit="static")
    assert static.static_mre_deflection_0a_m <= 7.5e-3 * (1 + 1e-6)
    assert static.parallel_stiffness_n_per_m > 10 * 1006.0
    shift_static = static.f_n_max_hz - static.f_n_0a_hz
    assert shift_static < 0.5 * (thesis.f_n_max_hz - thesis.f_n_0a_hz)
    with pytest.raises(ParameterError, match="deflection_limit='both'"):
        design_springs(progress=False, deflection_limit="both")


def test_natural_frequency_eq_4_31() -> None:
    """Eq. 4-31 with m_total = 15 + 60.67 kg; thesis 1.76/2.27 Hz do not follow from it (they
    imply 73.1 and 86.0 kg): ours 1.736/2.432 Hz (known deviation, docs/mre_isolator.md)."""
    assert suspended_mass_kg() == pytest.approx(75.67, rel=1e-12)
    d = evaluate_springs(1006.0, 50000.0)
    assert d.f_n_0a_hz == pytest.approx(np.sqrt(d.k_eq_0a_n_per_m / 75.67) / (2 * np.pi),
                                        rel=1e-12)
    assert natural_frequency_hz(8935.0, 75.67) == pytest.approx(1.7295, rel=1e-3)
    assert d.f_n_0a_hz == pytest.approx(1.76, rel=0.02)
    assert d.f_n_max_hz == pytest.approx(2.432, rel=1e-3)


def test_six_dof_natural_frequency_below_rigid_occupant() -> None:
    """The compliant occupant lowers the fundamental below the rigid-mass Eq. 4-31 value
    (Rayleigh: adding compliance cannot raise the lowest eigenvalue)."""
    d = evaluate_springs(1006.0, 50000.0)
    assert d.f_n_6dof_0a_hz < d.f_n_0a_hz
    assert d.f_n_6dof_max_hz < d.f_n_max_hz
    assert d.f_n_6dof_0a_hz == pytest.approx(1.635, rel=2e-3)
    assert d.f_n_6dof_max_hz == pytest.approx(2.173, rel=2e-3)


def test_transmissibility_against_scipy_signal() -> None:
    """At the design frequency the frequency-dependent k* equals the constant-k model, whose
    state space scipy.signal evaluates independently."""
    model = mre_seat_at_current(1.0)
    ss = model.state_space()
    head = model.index(HEAD)
    # y = head acceleration, input = base acceleration via u = [x0, x0'] = [1, j w] X0.
    w = 2 * np.pi * DESIGN_FREQ_HZ
    c_row, d_row = ss.c[head:head + 1], ss.d[head:head + 1]
    sys_x = scipy.signal.StateSpace(ss.a, ss.b[:, 0:1], c_row, d_row[:, 0:1])
    sys_v = scipy.signal.StateSpace(ss.a, ss.b[:, 1:2], c_row, d_row[:, 1:2])
    with warnings.catch_warnings():  # scipy warns on the tiny numerator coefficients
        warnings.simplefilter("ignore", scipy.signal.BadCoefficients)
        _, hx = scipy.signal.freqresp(sys_x, [w])
        _, hv = scipy.signal.freqresp(sys_v, [w])
    accel_per_x0 = hx[0] + 1j * w * hv[0]
    expected = accel_per_x0 / (-(w**2))           # X_head / X0
    got = floor_to_head_transmissibility(1.0, [DESIGN_FREQ_HZ])[0]
    assert got == pytest.approx(expected, rel=1e-9)


def test_figure_4_14_trends() -> None:
    """Below ~1.5 Hz more current lowers |T| (stiffer, resonance moves up); in 4-10 Hz 0 A is
    best (Figure 4.14 and section 4.4.2: "significantly reduced ... under zero current")."""
    low = [abs(floor_to_head_transmissibility(i, [1.2])[0]) for i in (0.0, 1.0, 2.0)]
    assert low[0] > low[1] > low[2]
    band = np.linspace(4.0, 10.0, 13)
    t0 = np.abs(floor_to_head_transmissibility(0.0, band))
    t2 = np.abs(floor_to_head_transmissibility(2.0, band))
    assert np.all(t0 < t2)


def test_best_current_map() -> None:
    """The map switches from 2 A to 0 A where |T(0 A)| = |T(2 A)| (root by brentq)."""
    bmap = best_current_map(freq_hz=np.geomspace(0.5, 40.0, 200),
                            currents_a=np.linspace(0.0, 2.0, 41))
    assert bmap.current_a(0.8) == 2.0
    assert bmap.current_a(6.0) == 0.0
    cross = brentq(lambda f: abs(floor_to_head_transmissibility(0.0, [f])[0])
                   - abs(floor_to_head_transmissibility(2.0, [f])[0]), 1.6, 2.2)
    switched = bmap.freq_hz[np.flatnonzero(bmap.best_current_a < 1.0)[0]]
    assert switched == pytest.approx(cross, rel=0.05)
    # Brute force at one grid point.
    k = 50
    values = [abs(floor_to_head_transmissibility(i, [bmap.freq_hz[k]])[0])
              for i in np.linspace(0.0, 2.0, 41)]
    best = np.linspace(0.0, 2.0, 41)[int(np.argmin(values))]
    assert bmap.best_current_a[k] == pytest.approx(best)
    assert bmap.min_transmissibility[k] == pytest.approx(min(values), rel=1e-12)
    assert bmap.current_a(np.array([0.8, 6.0])).shape == (2,)


def test_best_current_map_errors() -> None:
    with pytest.raises(ParameterError, match="strictly ascending"):
        BestCurrentMap(np.array([2.0, 1.0]), np.array([0.0, 0.0]), np.array([1.0, 1.0]))
    bmap = best_current_map(freq_hz=np.geomspace(1, 10, 5), currents_a=[0.0, 2.0])
    with pytest.raises(ParameterError, match=r"freq_hz=0\.0 is out of range"):
        bmap.current_a(0.0)
