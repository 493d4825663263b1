"""Analog ISO 2631-1:1997 weightings against the standard's tabulated factors and closed forms."""

from __future__ import annotations

import math

import numpy as np
import pytest
import scipy.signal as sig

from mreseat_core.errors import ParameterError
from mreseat_iso2631 import (
    WEIGHTINGS,
    WeightingParameters,
    analog_ba,
    analog_zpk,
    register_magnitude_weighting,
    weighting_magnitude,
    weighting_response,
)

# Nominal one-third-octave centre frequencies of ISO 2631-1:1997 Tables 3 and 4 [Hz].
FC_HZ = [0.1, 0.125, 0.16, 0.2, 0.25, 0.315, 0.4, 0.5, 0.63, 0.8, 1.0, 1.25, 1.6, 2.0, 2.5,
         3.15, 4.0, 5.0, 6.3, 8.0, 10.0, 12.5, 16.0, 20.0, 25.0, 31.5, 40.0, 50.0, 63.0, 80.0]

# Weighting factors x 1000, ISO 2631-1:1997 Table 3 (Wk, Wd, Wf) and Table 4 (Wc, We, Wj),
# as transcribed in a public GitHub ISO 2631 analyser (found with the `search` tool: class
# ISO2631Analyzer, "Exact frequency weightings from ISO 2631-1 Tables 3 and 4"). Two cells of
# that transcription are typos and are corrected here: Wd at 10 Hz "212" -> 202 and Wj at
# 4 Hz "528" -> 628; the neighbours (253, ?, 161 and 524, ?, 793) are smooth only with the
# corrected digits, and the corrected values agree with Annex A to 0.1 %.
TABLE_X1000: dict[str, list[float]] = {
    "Wk": [31.2, 48.6, 79.0, 121, 182, 263, 352, 418, 459, 477, 482, 484, 494, 531, 631, 804,
           967, 1039, 1054, 1036, 988, 902, 768, 636, 513, 405, 314, 246, 186, 132],
    "Wd": [62.4, 97.3, 158, 243, 365, 530, 713, 853, 944, 992, 1011, 1008, 968, 890, 776,
           642, 512, 409, 323, 253, 202, 161, 125, 100, 80.0, 63.2, 49.4, 38.8, 29.5, 21.1],
    "Wc": [62.4, 97.2, 158, 243, 364, 527, 708, 843, 929, 972, 991, 1000, 1007, 1012, 1017,
           1022, 1024, 1013, 974, 891, 776, 647, 512, 409, 325, 256, 199, 156, 118, 84.4],
    "We": [62.5, 97.5, 159, 245, 368, 536, 723, 862, 939, 941, 880, 772, 632, 512, 409, 323,
           253, 202, 160, 125, 100, 80.1, 62.5, 50.0, 39.9, 31.6, 24.7, 19.4, 14.8, 10.5],
    "Wj": [31.0, 48.3, 78.5, 120, 181, 262, 351, 417, 458, 478, 484, 485, 483, 482, 489, 524,
           628, 793, 946, 1017, 1030, 1026, 1018, 1012, 1007, 1001, 991, 972, 931, 843],
}
FC_WF_HZ = [0.02, 0.025, 0.0315, 0.04, 0.05, 0.063, 0.08, 0.1, 0.125, 0.16, 0.2, 0.25, 0.315,
            0.4, 0.5, 0.63, 0.8, 1.0, 1.25, 1.6, 2.0, 2.5, 3.15, 4.0]
TABLE_WF_X1000 = [24.2, 37.7, 59.7, 97.1, 157, 267, 461, 695, 895, 1006, 992, 854, 619, 384,
                  224, 116, 53.0, 23.5, 9.98, 3.77, 1.55, 0.64, 0.25, 0.097]


def _half_last_digit(value: float) -> float:
    """Half a unit of the last printed digit of a 3-significant-figure table entry."""
    text = f"{value:.3g}"
    digits = text.split(".")[1] if "." in text else ""
    return 0.5 * 10.0 ** (-len(digits)) if digits else 0.5


@pytest.mark.parametrize("name", sorted(TABLE_X1000))
def test_tabulated_factors_within_half_percent(name: str) -> None:
    """|W(f)| at the nominal centres matches Tables 3/4 within 0.5 % (rtol=0.005)."""
    ours = 1000.0 * weighting_magnitude(name, FC_HZ)
    table = np.asarray(TABLE_X1000[name])
    np.testing.assert_allclose(ours, table, rtol=0.005)


def test_wf_tabulated_factors() -> None:
    """Wf (Table 3) within 0.5 %, or within half a unit of the printed last digit where the
    table keeps only two significant figures (0.64 at 2.5 Hz, 0.25 at 3.15 Hz)."""
    ours = 1000.0 * weighting_magnitude("Wf", FC_WF_HZ)
    for f, mine, ref in zip(FC_WF_HZ, ours, TABLE_WF_X1000, strict=True):
        tol = max(0.005 * ref, _half_last_digit(ref))
        assert abs(mine - ref) <= tol, (f, mine, ref)


def test_thesis_table_3_2_variant_differs_by_f6_only() -> None:
    """Thesis Table 3.2 prints f6 = 3.3 Hz; ISO 2631-1 Table A.2 gives 3.35 Hz. The thesis
    variant misses Table 3 by 3.3 % at 1.25 Hz (outside the 0.5 % tolerance)."""
    iso, thesis = WEIGHTINGS["Wk"], WEIGHTINGS["Wk_thesis"]
    assert iso.f6_hz == 3.35
    assert thesis.f6_hz == 3.3
    for field in ("f1_hz", "q1", "f2_hz", "q2", "f3_hz", "f4_hz", "q4", "f5_hz", "q5", "q6"):
        assert getattr(iso, field) == getattr(thesis, field)
    ratio = weighting_magnitude("Wk_thesis", [1.25])[0] / (TABLE_X1000["Wk"][11] / 1000.0)
    assert ratio == pytest.approx(1.0329, abs=0.002)


def test_wk_asymptotes() -> None:
    """Closed-form limits of Eqs 3-5..3-9: for f -> 0 every stage but the high-pass -> its DC
    gain, so |Wk| -> (f/f1)^2 (f5/f6)^2; for f -> inf, |Wk| -> (f2/f)^2 f4^2/(f3 f)."""
    p = WEIGHTINGS["Wk"]
    f_low, f_high = 1e-4, 1e6
    low = (f_low / p.f1_hz) ** 2 * (p.f5_hz / p.f6_hz) ** 2
    high = (p.f2_hz / f_high) ** 2 * p.f4_hz**2 / (p.f3_hz * f_high)
    assert weighting_magnitude("Wk", [f_low])[0] == pytest.approx(low, rel=1e-3)
    assert weighting_magnitude("Wk", [f_high])[0] == pytest.approx(high, rel=1e-3)


def test_stage_values_at_corners() -> None:
    """|H_h(j w1)| = Q1 exactly (Eq 3-5); for Wj (no transition) the high-frequency gain of
    the step is 1 and the band-limit low-pass at f2 gives |W| ~ Q2 (Eq 3-6)."""
    p = WEIGHTINGS["We"]
    # We at f1 = 0.4 Hz: the high-pass is exactly Q1; the others are evaluated from Eqs 3-6/3-7.
    s = 2j * math.pi * 0.4
    w2, w3, w4 = (2 * math.pi * p.f2_hz, 2 * math.pi * p.f3_hz, 2 * math.pi * p.f4_hz)
    low = w2**2 / (s**2 + w2 / p.q2 * s + w2**2)
    trans = (w4**2 / w3 * s + w4**2) / (s**2 + w4 / p.q4 * s + w4**2)
    assert weighting_magnitude("We", [0.4])[0] == pytest.approx(p.q1 * abs(low * trans),
                                                                rel=1e-12)
    assert weighting_magnitude("Wj", [100.0])[0] == pytest.approx(1 / math.sqrt(2), rel=0.01)


@pytest.mark.parametrize("name", list(WEIGHTINGS))
def test_ba_and_zpk_match_stage_product(name: str) -> None:
    """scipy.signal.freqs / freqs_zpk of analog_ba / analog_zpk reproduce the stage product."""
    f = np.geomspace(0.01, 400.0, 200)
    w = 2 * np.pi * f
    h = weighting_response(name, f)
    _, h_ba = sig.freqs(*analog_ba(name), worN=w)
    _, h_zpk = sig.freqs_zpk(*analog_zpk(name), worN=w)
    np.testing.assert_allclose(h_ba, h, rtol=1e-8)
    np.testing.assert_allclose(h_zpk, h, rtol=1e-8)


def test_unknown_weighting_and_bad_frequency() -> None:
    with pytest.raises(ParameterError, match=r"weighting='Wz' is unknown; expected one of Wk"):
        weighting_magnitude("Wz", [1.0])
    with pytest.raises(ParameterError, match=r"freq_hz contains -1.0; expected finite"):
        weighting_magnitude("Wk", [1.0, -1.0])
    with pytest.raises(ParameterError, match=r"freq_hz contains nan"):
        weighting_response("Wk", [math.nan])


def test_register_cannot_shadow_annex_a() -> None:
    with pytest.raises(ParameterError, match=r"'Wk' is an ISO 2631-1 Annex A weighting"):
        register_magnitude_weighting("Wk", lambda f: f)


def test_registered_magnitude_weighting_dispatch() -> None:
    """A registered magnitude-only weighting is reached through weighting_magnitude."""
    register_magnitude_weighting("_test_half", lambda f: 0.5 * np.ones_like(f))
    np.testing.assert_array_equal(weighting_magnitude("_test_half", [1.0, 2.0]), [0.5, 0.5])


def test_parameters_validation() -> None:
    good = WEIGHTINGS["Wd"]
    with pytest.raises(ParameterError, match=r"Wd: f2_hz=-1.0 is out of range"):
        WeightingParameters(**{**_fields(good), "f2_hz": -1.0})
    with pytest.raises(ParameterError, match=r"Wd: q4=0.0 is out of range"):
        WeightingParameters(**{**_fields(good), "q4": 0.0})
    with pytest.raises(ParameterError, match=r"upward step needs both finite or both inf"):
        WeightingParameters(**{**_fields(good), "f5_hz": 2.0})


def _fields(p: WeightingParameters) -> dict[str, object]:
    return {name: getattr(p, name) for name in p.__slots__}  # type: ignore[attr-defined]
