"""Seated human (ch. 2) and passive seat design (ch. 3): closed forms, scipy.signal, Table 3.5."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
import scipy.signal

from mreseat.cli import main
from mreseat_core.errors import ParameterError
from mreseat_design.passive_objective import seat_objective
from mreseat_design.passive_optimiser import (
    PassiveSeatDesign,
    damping_ratio,
    natural_frequency_hz,
    optimise_passive_seat,
)
from mreseat_design.passive_table_3_5 import (
    STIFFNESS_LOWER_BOUNDS_N_PER_M,
    TABLE_3_5,
    WEIGHTING_CASES,
    optimise_table_3_5,
    table_3_5_rows,
)
from mreseat_iso2631.bands import third_octave_bands
from mreseat_iso2631.weighting import weighting_magnitude
from mreseat_plant.models.human import (
    HEAD,
    HumanParameters,
    apparent_mass,
    driving_point_impedance,
    human_model,
    seat_to_head_transmissibility,
)
from mreseat_plant.models.lumped import LumpedModel
from mreseat_plant.models.seat import SEAT, passive_seat_model

# ----------------------------------------------------------------------- seated human, ch. 2


@pytest.mark.parametrize("model", [human_model(), passive_seat_model(30.0, 2500.0, 326.18)],
                         ids=["4-DOF", "5-DOF"])
def test_matrices_are_symmetric(model: LumpedModel) -> None:
    mats = model.matrices()
    for matrix in (mats.mass, mats.damping, mats.stiffness):
        np.testing.assert_array_equal(matrix, matrix.T)


def test_human_static_limits() -> None:
    """f -> 0: STH -> 1 and apparent mass -> total mass 60.67 kg (thesis 2.2)."""
    freq = np.array([1e-4])
    assert abs(seat_to_head_transmissibility(freq)[0]) == pytest.approx(1.0, abs=1e-6)
    assert abs(apparent_mass(freq)[0]) == pytest.approx(60.67, rel=1e-5)
    assert HumanParameters().total_mass_kg == pytest.approx(60.67, abs=1e-12)


@pytest.mark.parametrize(
    ("response", "thesis_peak_hz"),
    [(seat_to_head_transmissibility, 4.0), (driving_point_impedance, 7.2), (apparent_mass, 3.7)],
    ids=["STH", "DPM", "AM"],
)
def test_human_peak_frequencies(response, thesis_peak_hz: float) -> None:  # type: ignore[no-untyped-def]
    """Peaks "at roughly 4.0, 7.2 and 3.7 Hz" (thesis 1.x, Table 1.1 text on Wan & Schimmels)."""
    freq = np.linspace(0.5, 20.0, 7801)
    peak_hz = freq[np.argmax(np.abs(response(freq)))]
    assert peak_hz == pytest.approx(thesis_peak_hz, abs=0.1)


def test_human_frequency_response_matches_time_simulation() -> None:
    """Steady-state lsim of the 4-DOF state space at 4 Hz equals the frequency response.

    x0 = A sin(w t) gives head acceleration Im(-w^2 A H e^{jwt}); a least-squares fit of
    sin/cos over the last 2 s of a 20 s run recovers -w^2 A H (transients have decayed).
    """
    model = human_model()
    ss = model.state_space()
    freq_hz, amplitude_m = 4.0, 1e-3
    w = 2 * np.pi * freq_hz
    t = np.arange(0.0, 20.0, 1.0 / 2000.0)
    u = np.column_stack([amplitude_m * np.sin(w * t), amplitude_m * w * np.cos(w * t)])
    _, y, _ = scipy.signal.lsim((ss.a, ss.b, ss.c, ss.d), u, t)
    tail = t > 18.0
    basis = np.column_stack([np.sin(w * t[tail]), np.cos(w * t[tail])])
    coef, *_ = np.linalg.lstsq(basis, y[tail, model.index(HEAD)], rcond=None)
    simulated = (coef[0] + 1j * coef[1]) / (-(w**2) * amplitude_m)
    expected = model.frequency_response([freq_hz])[0, model.index(HEAD)]
    assert abs(simulated) == pytest.approx(abs(expected), rel=2e-3)
    assert np.angle(simulated) == pytest.approx(np.angle(expected), abs=2e-3)


# --------------------------------------------------------------------- 5-DOF seat, ch. 3


def test_rigid_seat_equals_human_sth() -> None:
    """k_s -> inf: floor-to-head transmissibility (Eq. 3-23) equals the human STH (Eq. 2-19)."""
    freq = np.geomspace(0.5, 40.0, 25)
    rigid = passive_seat_model(30.0, 1e12, 0.0)
    head = rigid.frequency_response(freq)[:, rigid.index(HEAD)]
    np.testing.assert_allclose(head, seat_to_head_transmissibility(freq), rtol=1e-5)


def test_rigid_occupant_gives_one_dof_closed_form() -> None:
    """A human with near-rigid joints rides as one mass: x_s/x0 = (k + jwc)/(k - w^2 M + jwc).

    M = m_s + 60.67 kg = 90.67 kg (the seat + occupant mass of thesis 3.3.2).
    """
    stiff = HumanParameters(k1_n_per_m=1e11, k2_n_per_m=1e11, k2p_n_per_m=1e11,
                            k3_n_per_m=1e11, k4_n_per_m=1e11)
    k, c = 2500.0, 326.18
    freq = np.geomspace(0.1, 20.0, 30)
    w = 2 * np.pi * freq
    model = passive_seat_model(30.0, k, c, human=stiff)
    got = model.frequency_response(freq)[:, model.index(SEAT)]
    expected = (k + 1j * w * c) / (k - w**2 * 90.67 + 1j * w * c)
    np.testing.assert_allclose(got, expected, rtol=1e-4)


def test_seat_transmissibility_static_limit() -> None:
    model = passive_seat_model(30.0, 2500.0, 326.18)
    response = model.frequency_response([0.0])[0]
    np.testing.assert_allclose(response, 1.0, rtol=1e-12)


# ------------------------------------------------------------------------- bands, objective


def test_nominal_bands_and_widths_eqs_3_26_to_3_28() -> None:
    bands = seat_objective("Wk").bands
    assert bands.convention == "nominal_base2"
    assert len(bands) == 31
    assert bands.centre_hz[[0, 5, 10, 15, 25, 30]].tolist() == [0.1, 0.315, 1.0, 3.15, 31.5, 100.0]
    np.testing.assert_allclose(bands.width_hz, bands.centre_hz * (2 ** (1 / 6) - 2 ** (-1 / 6)),
                               rtol=1e-12)
    # Eqs 3-27/3-28 use base-2 half-band factors 2^(1/6); with base-10 centres 10^(n/10) the
    # neighbouring edges then differ by 10^0.1 / 2^(1/3) - 1 = -0.08 % (closed form).
    exact = third_octave_bands(0.1, 100.0, convention="exact_base2")
    np.testing.assert_allclose(exact.lower_hz[1:] / exact.upper_hz[:-1],
                               10**0.1 / 2 ** (1 / 3), rtol=1e-12)


def test_objective_of_rigid_seat_is_weighted_white_noise_rms() -> None:
    """H_s = 1 (rigid seat): F = sqrt(S sum BW_i w_i^2), the weighted rms of the floor input."""
    objective = seat_objective("Wk", low_hz=0.1, high_hz=100.0)
    w = weighting_magnitude("Wk", objective.bands.centre_hz)
    expected = np.sqrt(0.2 * np.sum(objective.bands.width_hz * w**2))
    assert objective.value(30.0, 1e12, 0.0) == pytest.approx(expected, rel=1e-6)


def test_weighting_input_forms_agree() -> None:
    by_name = seat_objective("Wk")
    by_callable = seat_objective(lambda f: weighting_magnitude("Wk", f))
    by_array = seat_objective(by_name.weighting_factors.copy())
    values = [o.value(30.0, 5000.0, 433.13) for o in (by_name, by_callable, by_array)]
    assert values[1] == pytest.approx(values[0], rel=1e-14)
    assert values[2] == pytest.approx(values[0], rel=1e-14)


def test_bad_objective_inputs_name_the_value() -> None:
    with pytest.raises(ParameterError, match="weighting has 3 factors for 31 bands"):
        seat_objective([1.0, 1.0, 1.0])
    with pytest.raises(ParameterError, match="response_dof='pelvis'"):
        seat_objective("Wk", response_dof="pelvis")
    with pytest.raises(ParameterError, match=r"input_psd_m2_s4_per_hz=-0\.2 is out of range"):
        seat_objective("Wk", input_psd_m2_s4_per_hz=-0.2)
    objective = seat_objective("Wk")
    with pytest.raises(ParameterError,
                       match=r"stiffness_lower_bound_n_per_m=-1\.0 is out of range"):
        optimise_passive_seat(objective, -1.0)
    with pytest.raises(ParameterError, match="n_starts=0 is out of range"):
        optimise_passive_seat(objective, 2500.0, n_starts=0)
    with pytest.raises(ParameterError, match="are empty; expected lower < upper"):
        optimise_passive_seat(objective, 600000.0)


# ------------------------------------------------------------------------------ Table 3.5


def test_thesis_zeta_and_fn_columns_use_the_seat_mass_alone() -> None:
    """Table 3.5's zeta_s and f_n follow from its own c_s, k_s with m_s = 30 kg (not 90.67 kg).

    Known deviation: the thesis prints f_n = 2.90 Hz for 1997 case 3 but 2.91 Hz for the same
    k_s = 10 kN/m in 1985 case 3; sqrt(10000/30)/(2 pi) = 2.9058 Hz, hence atol 0.006 Hz.
    """
    for ref in TABLE_3_5:
        zeta = damping_ratio(ref.damping_n_s_per_m, ref.stiffness_n_per_m, 30.0)
        assert zeta == pytest.approx(ref.damping_ratio, abs=0.005 + 1e-9), ref
        assert natural_frequency_hz(ref.stiffness_n_per_m, 30.0) == pytest.approx(
            ref.natural_frequency_hz, abs=0.006), ref
    total = damping_ratio(326.18, 2500.0, 90.67)
    assert abs(total - 0.60) > 0.2  # the seat + occupant reading would not give 0.60


@pytest.fixture(scope="module")
def designs() -> dict[tuple[str, int], PassiveSeatDesign]:
    """All eight Table 3.5 cases with 3 starts each (every start reaches the optimum)."""
    return optimise_table_3_5(n_starts=3, seed=0)


@pytest.mark.parametrize("ref", TABLE_3_5, ids=lambda r: f"{r.label}-case{r.case}")
def test_table_3_5_stiffness_and_damping(
    designs: dict[tuple[str, int], PassiveSeatDesign], ref
) -> None:  # type: ignore[no-untyped-def]
    """Thesis Table 3.5: k_s at its lower bound; c_s within 1 % (1997) / 2 % (1985)."""
    design = designs[(ref.label, ref.case)]
    tolerance = 0.01 if ref.label == "1997" else 0.02
    assert design.stiffness_n_per_m == pytest.approx(ref.stiffness_lower_bound_n_per_m, rel=1e-9)
    assert design.damping_n_s_per_m == pytest.approx(ref.damping_n_s_per_m, rel=tolerance)
    assert design.damping_ratio == pytest.approx(ref.damping_ratio, abs=0.005 + 0.01)
    assert design.natural_frequency_hz == pytest.approx(ref.natural_frequency_hz, abs=0.006)
    assert design.n_starts_at_best == design.n_starts


def test_table_3_5_objective_factor(designs: dict[tuple[str, int], PassiveSeatDesign]) -> None:
    """Objective values: a constant factor for 1997, not for 1985 (docs/passive_design.md).

    With the readings that reproduce the damping, the thesis's 1997 objective is 7.85x ours
    in all four cases (7.847-7.856 is the range left by the thesis's 2-decimal rounding).
    The 1985 ratio is not constant (about 6.1 to 7.4): the thesis's 1985 objective values do
    not follow from the curve its text describes with any single factor. Known deviation,
    asserted so a change of reading shows up here.
    """
    ratio = {key: ref.objective_m_s2 / designs[key].objective_m_s2
             for ref in TABLE_3_5 for key in [(ref.label, ref.case)]}
    r1997 = np.array([ratio[("1997", n)] for n in range(1, 5)])
    r1985 = np.array([ratio[("1985", n)] for n in range(1, 5)])
    np.testing.assert_allclose(r1997, 7.85, rtol=0.003)
    assert r1985.max() / r1985.min() > 1.15
    assert np.all(np.diff(r1985) > 0)


def test_optimum_is_global_on_a_grid(designs: dict[tuple[str, int], PassiveSeatDesign]) -> None:
    """No point of a 30 x 30 log grid over Eqs 3-30/3-31 beats the optimiser (1997, case 4)."""
    objective = WEIGHTING_CASES[1].objective()
    best = designs[("1997", 4)]
    grid = [objective.value(30.0, k, c) for k in np.geomspace(20000.0, 500000.0, 30)
            for c in np.geomspace(10.0, 10000.0, 30)]
    assert min(grid) >= best.objective_m_s2 * (1 - 1e-9)


def test_optimiser_is_seeded_and_start_independent() -> None:
    objective = WEIGHTING_CASES[1].objective()
    a = optimise_passive_seat(objective, 5000.0, n_starts=2, rng=np.random.default_rng(1))
    b = optimise_passive_seat(objective, 5000.0, n_starts=2, rng=np.random.default_rng(1))
    c = optimise_passive_seat(objective, 5000.0, n_starts=2, rng=np.random.default_rng(99))
    assert a == b
    assert c.damping_n_s_per_m == pytest.approx(a.damping_n_s_per_m, rel=1e-5)


@pytest.mark.parametrize(
    ("label", "reading", "worst_case_error"),
    [("head instead of seat mass", {"response_dof": HEAD}, 0.10),
     ("exact instead of nominal band centres", {"band_convention": "exact_base2"}, 0.0101)],
)
def test_rejected_readings_miss_table_3_5(
    label: str, reading: dict[str, object], worst_case_error: float
) -> None:
    """Why the chosen readings: the alternatives miss the 1997 damping by more than 1 %.

    Weighting the head (x_4) misses case 4 by ~16 %; exact base-10 band centres put case 4
    at -1.06 %, nominal centres (ISO 2631-1 Table 3) at -0.02 %.
    """
    objective = seat_objective("Wk", low_hz=0.1, high_hz=100.0, **reading)
    errors = []
    for k_lower, ref in zip(STIFFNESS_LOWER_BOUNDS_N_PER_M,
                            [r for r in TABLE_3_5 if r.label == "1997"], strict=True):
        design = optimise_passive_seat(objective, k_lower, n_starts=1)
        errors.append(abs(design.damping_n_s_per_m / ref.damping_n_s_per_m - 1))
    assert max(errors) > worst_case_error, label


@pytest.mark.parametrize("half", WEIGHTING_CASES, ids=lambda h: h.label)
def test_figure_3_8_and_3_9_statements(half) -> None:  # type: ignore[no-untyped-def]
    """The thesis's reading of Figs 3.8/3.9 (case 4, m_s = 10/30/50 kg) holds for our model.

    3.8: the optimal damping rises slightly with m_s; above the optimum F falls with m_s;
    below it 30 kg gives the smallest F. 3.9 (c_s at the thesis optimum): F rises with k_s
    from its 20 kN/m lower bound; F falls with m_s below ~50 kN/m and rises with it above.
    """
    objective = half.objective()
    masses = (10.0, 30.0, 50.0)
    damping = np.geomspace(100.0, 5000.0, 200)
    best_c = [damping[np.argmin([objective.value(m, 20000.0, c) for c in damping])]
              for m in masses]
    assert best_c[0] < best_c[1] < best_c[2]
    high_c = [objective.value(m, 20000.0, 8000.0) for m in masses]
    assert high_c[0] > high_c[1] > high_c[2]
    low_c = [objective.value(m, 20000.0, 20.0) for m in masses]
    assert low_c[1] < min(low_c[0], low_c[2])
    ref = next(r for r in TABLE_3_5 if r.label == half.label and r.case == 4)
    stiffness = np.geomspace(20000.0, 500000.0, 15)
    for mass in masses:
        values = [objective.value(mass, k, ref.damping_n_s_per_m) for k in stiffness]
        assert np.all(np.diff(values) > 0)
    soft = [objective.value(m, 30000.0, ref.damping_n_s_per_m) for m in masses]
    stiff = [objective.value(m, 200000.0, ref.damping_n_s_per_m) for m in masses]
    assert soft[0] > soft[1] > soft[2]
    assert stiff[0] < stiff[1] < stiff[2]


def test_rows_have_stable_quantities(designs: dict[tuple[str, int], PassiveSeatDesign]) -> None:
    rows = table_3_5_rows(designs)
    assert len(rows) == 8 * 6
    assert {r.quantity for r in rows} == {
        "damping_n_s_per_m", "damping_ratio", "stiffness_n_per_m", "natural_frequency_hz",
        "objective_m_s2", "objective_ratio_thesis_to_ours"}
    cases = {f"{year} case {n}" for year in ("1985", "1997") for n in range(1, 5)}
    assert {r.case for r in rows} == cases
    assert all(r.table == "3.5" for r in rows)


# ------------------------------------------------------------------------------------ CLI


def test_cli_design_passive_json(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["design", "passive", "--json", "--no-figures", "--starts", "1"]) == 0
    rows = json.loads(capsys.readouterr().out)
    damping = {r["case"]: r for r in rows if r["quantity"] == "damping_n_s_per_m"}
    assert damping["1997 case 1"]["thesis"] == 326.18
    assert abs(damping["1997 case 1"]["rel_diff"]) < 0.01


def test_cli_design_passive_bad_starts(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["design", "passive", "--no-figures", "--starts", "0"]) == 2
    assert "n_starts=0 is out of range" in capsys.readouterr().err


@pytest.mark.slow
def test_figures_are_written(designs: dict[tuple[str, int], PassiveSeatDesign],
                             tmp_path: Path) -> None:
    from mreseat_design.passive_figures import write_chapter_2_3_figures

    paths = write_chapter_2_3_figures(tmp_path, designs)
    assert len(paths) == 7
    for path in paths:
        assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
        assert path.stat().st_size > 10_000
