"""Tests of the five-layer Mamdani FNN (thesis section 5.5.1, Eqs 5-21..5-31, Table 5.2)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from mreseat_control.fnn import (
    LABELS,
    OUTPUT_CENTRES_A,
    RULE_TABLE,
    FnnParameters,
    MamdaniFnn,
    fwhm_sigma,
    output_batch,
)
from mreseat_core.errors import ParameterError

# Thesis Table 5.2, typed in again from the thesis text (rows v_r NB..PB, columns a4 NB..PB).
TABLE_5_2 = [
    ["PB", "PB", "PM", "PM", "PM", "PS", "PS"],
    ["PB", "PM", "PM", "PS", "PS", "PS", "ZO"],
    ["PM", "PM", "PS", "PS", "ZO", "NS", "NM"],
    ["PM", "PS", "PS", "ZO", "NS", "NS", "NM"],
    ["PM", "PS", "ZO", "NS", "NS", "NM", "NM"],
    ["ZO", "NS", "NS", "NS", "NM", "NM", "NB"],
    ["NS", "NS", "NM", "NM", "NM", "NB", "NB"],
]


def test_rule_table_matches_table_5_2() -> None:
    assert LABELS == ("NB", "NM", "NS", "ZO", "PS", "PM", "PB")
    for m, row in enumerate(TABLE_5_2):
        for n, label in enumerate(row):
            assert LABELS[RULE_TABLE[m, n]] == label, (m, n)


def test_membership_width_crosses_at_half() -> None:
    """Reading: neighbouring Gaussians cross at 0.5 (docs/controllers.md)."""
    alpha = 3.0
    sigma = fwhm_sigma(alpha)
    midpoint = alpha / 6.0  # halfway between the ZO (0) and PS (alpha/3) centres
    assert math.exp(-(midpoint**2) / (2 * sigma**2)) == pytest.approx(0.5, rel=1e-12)


def test_layer_outputs_hand_computed() -> None:
    """Input at the PS centre of a4 and the ZO centre of v_r.

    With FWHM = centre spacing, a set j spacings away has membership 2^(-4 j^2), so the
    memberships are exact powers of two. Hand evaluation of Table 5.2 (min, then max per
    consequent) gives O4 = [2^-16, 2^-4, 1, 2^-4, 2^-4, 2^-16, 2^-36] for NB..PB; e.g.
    NS = 1 from rule (v_r ZO, a4 PS), NM = 2^-4 from (PS, PM), PS = 2^-4 from (NS, ZO).
    """
    alpha, beta = 3.0, 0.15
    fnn = MamdaniFnn(FnnParameters(alpha_m_per_s2=alpha, beta_m_per_s=beta))
    out = fnn.layers(alpha / 3.0, 0.0)
    p = [2.0 ** (-4 * j * j) for j in range(5)]
    np.testing.assert_allclose(out["O1"], [1.0, 0.0], rtol=0, atol=0)
    mu_a = [p[4], p[3], p[2], p[1], p[0], p[1], p[2]]
    mu_b = [p[3], p[2], p[1], p[0], p[1], p[2], p[3]]
    np.testing.assert_allclose(out["O2"], mu_a + mu_b, rtol=1e-12, atol=0)
    np.testing.assert_allclose(out["O3"], np.minimum.outer(mu_a, mu_b), rtol=1e-12, atol=0)
    o4 = np.array([2.0**-16, 2.0**-4, 1.0, 2.0**-4, 2.0**-4, 2.0**-16, 2.0**-36])
    np.testing.assert_allclose(out["O4"], o4, rtol=1e-12, atol=0)
    centres = np.array([-2.0, -4 / 3, -2 / 3, 0.0, 2 / 3, 4 / 3, 2.0])
    o5 = float(np.sum(o4 * centres) / np.sum(o4))
    assert float(out["O5"]) == pytest.approx(o5, rel=1e-12)
    # The fast scalar path gives the same O5, and the clamp maps it (negative) to 0 A.
    assert fnn.raw_output(alpha / 3.0, 0.0) == pytest.approx(o5, rel=1e-12)
    assert o5 < 0
    assert fnn.output(alpha / 3.0, 0.0) == 0.0


def test_coa_equals_brute_force_integration() -> None:
    """Eq. 5-27 (strength-weighted centroids) equals the centre-of-area of Eq. 5-26 computed
    by numerically integrating the sum of strength-scaled output Gaussians."""
    fnn = MamdaniFnn()
    sigma = fwhm_sigma(2.0)
    y = np.linspace(-12.0, 12.0, 200001)
    for a4, vr in [(0.3, -0.02), (-1.7, 0.05), (2.9, 0.12), (-0.1, -0.14)]:
        o4 = fnn.layers(a4, vr)["O4"]
        curve = np.sum(o4[:, None] * np.exp(-((y - OUTPUT_CENTRES_A[:, None]) ** 2)
                                            / (2 * sigma**2)), axis=0)
        coa = np.trapezoid(y * curve, y) / np.trapezoid(curve, y)
        assert fnn.raw_output(a4, vr) == pytest.approx(coa, abs=1e-9)


def test_fast_path_matches_layers_and_batch() -> None:
    rng = np.random.default_rng(7)
    a4 = rng.normal(0.0, 3.0, 400)
    vr = rng.normal(0.0, 0.15, 400)
    fnn = MamdaniFnn()
    fast = np.array([fnn.output(a, v) for a, v in zip(a4, vr, strict=True)])
    ref = np.clip([float(fnn.layers(a, v)["O5"]) for a, v in zip(a4, vr, strict=True)], 0, 2)
    np.testing.assert_allclose(fast, ref, rtol=0, atol=1e-12)
    np.testing.assert_allclose(output_batch(a4, vr, 3.1810, 0.1459), fast, rtol=0, atol=1e-12)
    # Broadcasting over parameter sets (the PSO path): column j uses alpha_j.
    alphas = np.array([1.0, 2.0, 5.0])
    batch = output_batch(a4[:, None], vr[:, None], alphas[None, :], 0.1)
    for j, alpha in enumerate(alphas):
        f = MamdaniFnn(FnnParameters(alpha_m_per_s2=alpha, beta_m_per_s=0.1))
        np.testing.assert_allclose(batch[:, j], [f.output(a, v) for a, v in zip(a4, vr,
                                   strict=True)], rtol=0, atol=1e-12)


def test_output_clamped_to_0_2_a() -> None:
    fnn = MamdaniFnn()
    # Rule (v_r NB, a4 NB) -> PB: O5 near +2 A; (PB, PB) -> NB: negative, clamped to 0 A.
    assert fnn.output(-3.181, -0.1459) == pytest.approx(fnn.raw_output(-3.181, -0.1459))
    assert 1.5 < fnn.output(-3.181, -0.1459) <= 2.0
    assert fnn.output(3.181, 0.1459) == 0.0
    fnn.weights = [10.0] * 7  # a weight that pushes O5 above 2 A is clamped at 2 A
    assert fnn.output(-3.181, -0.1459) == 2.0


def test_backpropagation_step_eq_5_30() -> None:
    fnn = MamdaniFnn()
    a4, vr, d, eta = -1.0, -0.05, 1.2, 0.1
    o4 = fnn.layers(a4, vr)["O4"]
    o5 = fnn.raw_output(a4, vr)
    before = np.array(fnn.weights)
    fnn.learn(d, o5, eta)
    expected = before - eta * (-(d - o5)) * o4 * OUTPUT_CENTRES_A / o4.sum()
    np.testing.assert_allclose(fnn.weights, expected, rtol=1e-12, atol=1e-15)
    # Repeated steps at a fixed input drive O5 to the desired current.
    for _ in range(500):
        fnn.learn(d, fnn.raw_output(a4, vr), eta)
    assert fnn.raw_output(a4, vr) == pytest.approx(d, abs=1e-6)
    fnn.reset_weights()
    np.testing.assert_array_equal(fnn.weights, before)


def test_bad_parameters_rejected() -> None:
    with pytest.raises(ParameterError, match=r"alpha_m_per_s2=-1\.0 is out of range"):
        FnnParameters(alpha_m_per_s2=-1.0)
    with pytest.raises(ParameterError, match="output_weights has 3 entries; expected 7"):
        FnnParameters(output_weights=(1.0, 1.0, 1.0))


def test_pruned_rules_equal_all_49_rules_on_a_grid() -> None:
    """The fast path skips dominated rules; on a grid that includes every centre and every
    midpoint (ties between nearest sets) it equals the brute-force max over all 49 rules."""
    alpha, beta = 2.0, 0.12
    fnn = MamdaniFnn(FnnParameters(alpha_m_per_s2=alpha, beta_m_per_s=beta))
    for a4 in np.linspace(-1.5 * alpha, 1.5 * alpha, 55):
        for vr in np.linspace(-1.5 * beta, 1.5 * beta, 37):
            ref = fnn.layers(a4, vr)
            assert fnn.raw_output(a4, vr) == pytest.approx(float(ref["O5"]), abs=1e-13)
            np.testing.assert_allclose(fnn._last_o4, ref["O4"], rtol=0, atol=1e-15)
