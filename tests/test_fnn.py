"""Tests of the five-layer Mamdani FNN (thesis section 5.5.1, Eqs 5-21..5-31, Table 5.2).

References: Table 5.2 typed in again from the thesis, memberships that are exact powers of two
(hand-computed layers), a numerical centre-of-area integration (Eq. 5-26), and the
layer-by-layer reference (:mod:`mreseat_control.fnn.reference`) that the fast kernel and the
numpy batch path are checked against.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from mreseat_control.fnn.batch import batch_command
from mreseat_control.fnn.kernel import kernel_source
from mreseat_control.fnn.learning import backpropagate, strength_sum
from mreseat_control.fnn.network import MamdaniFnn
from mreseat_control.fnn.parameters import (
    LABELS,
    N_SETS,
    OUTPUT_CENTRES_A,
    FnnParameters,
    MembershipSets,
    fwhm_sigma,
)
from mreseat_control.fnn.reference import evaluate_layers, nearest_centre
from mreseat_control.fnn.rules import RULE_TABLE, RULES_BY_CONSEQUENT, candidate_rules
from mreseat_control.limits import COIL_MAX_CURRENT_A, limit_current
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

OTHER_PARAMS = FnnParameters(1.3, 0.02, (1.0, 0.9, 1.1, 1.0, 1.2, 0.8, 1.05))


def test_rule_table_matches_table_5_2() -> None:
    assert LABELS == ("NB", "NM", "NS", "ZO", "PS", "PM", "PB")
    for m, row in enumerate(TABLE_5_2):
        for n, label in enumerate(row):
            assert LABELS[RULE_TABLE[m, n]] == label, (m, n)
    # grouped by consequent: every rule once, every consequent concluded by some rule
    assert sorted(p for group in RULES_BY_CONSEQUENT for p in group) == [
        (n, m) for n in range(N_SETS) for m in range(N_SETS)]
    assert all(RULES_BY_CONSEQUENT)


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
    assert out.inputs == (1.0, 0.0)
    mu_a = [p[4], p[3], p[2], p[1], p[0], p[1], p[2]]
    mu_b = [p[3], p[2], p[1], p[0], p[1], p[2], p[3]]
    np.testing.assert_allclose(out.memberships_a, mu_a, rtol=1e-12, atol=0)
    np.testing.assert_allclose(out.memberships_b, mu_b, rtol=1e-12, atol=0)
    np.testing.assert_allclose(out.rule_strengths, np.minimum.outer(mu_a, mu_b), rtol=1e-12,
                               atol=0)
    o4 = np.array([2.0**-16, 2.0**-4, 1.0, 2.0**-4, 2.0**-4, 2.0**-16, 2.0**-36])
    np.testing.assert_allclose(out.consequent_strengths, o4, rtol=1e-12, atol=0)
    centres = np.array([-2.0, -4 / 3, -2 / 3, 0.0, 2 / 3, 4 / 3, 2.0])
    o5 = float(np.sum(o4 * centres) / np.sum(o4))
    assert out.output_a == pytest.approx(o5, rel=1e-12)
    # The fast kernel gives the same O5, and the clamp maps it (negative) to 0 A.
    assert fnn.fast_raw()(alpha / 3.0, 0.0) == out.output_a
    assert o5 < 0
    assert fnn.output(alpha / 3.0, 0.0) == 0.0


def test_coa_equals_brute_force_integration() -> None:
    """Eq. 5-27 (strength-weighted centroids) equals the centre-of-area of Eq. 5-26 computed
    by numerically integrating the sum of strength-scaled output Gaussians."""
    fnn = MamdaniFnn()
    sigma = fwhm_sigma(2.0)
    y = np.linspace(-12.0, 12.0, 200001)
    for a4, vr in [(0.3, -0.02), (-1.7, 0.05), (2.9, 0.12), (-0.1, -0.14)]:
        o4 = np.asarray(fnn.layers(a4, vr).consequent_strengths)
        curve = np.sum(o4[:, None] * np.exp(-((y - OUTPUT_CENTRES_A[:, None]) ** 2)
                                            / (2 * sigma**2)), axis=0)
        coa = np.trapezoid(y * curve, y) / np.trapezoid(curve, y)
        assert fnn.raw_output(a4, vr) == pytest.approx(coa, abs=1e-9)


def _cell_inputs(sets: MembershipSets, rng: np.random.Generator, per_cell: int
                 ) -> list[tuple[float, float]]:
    """Random inputs in every cell (n*, m*) of nearest sets, edges and far outside included."""
    spacing_a = 1.0 / sets.inv_spacing_a
    spacing_b = 1.0 / sets.inv_spacing_b
    points = []
    for n in range(N_SETS):
        for m in range(N_SETS):
            lo_a = -0.499 if n > 0 else -3.0
            hi_a = 0.499 if n < N_SETS - 1 else 3.0
            lo_b = -0.499 if m > 0 else -3.0
            hi_b = 0.499 if m < N_SETS - 1 else 3.0
            for _ in range(per_cell):
                points.append((sets.centres_a[n] + rng.uniform(lo_a, hi_a) * spacing_a,
                               sets.centres_b[m] + rng.uniform(lo_b, hi_b) * spacing_b))
    return points


@pytest.mark.parametrize("params", [FnnParameters(), OTHER_PARAMS])
def test_every_pair_kernel_equals_the_reference_to_the_last_bit(params: FnnParameters) -> None:
    """Each of the 49 generated pair kernels (one per cell of nearest sets) gives the
    reference's O5 and O4, and, with a desired current, the reference's learning step: the
    same bits, not just close."""
    rng = np.random.default_rng(1)
    ref = MamdaniFnn(params)
    fast = MamdaniFnn(params)
    kernel = fast.fast_raw_learn(0.1)
    for i, (a4, vr) in enumerate(_cell_inputs(ref.sets, rng, 40)):
        o5 = ref.raw_output(a4, vr)
        if i % 3:
            desired = float(rng.uniform(0.0, 2.0))
            ref.learn(desired, o5, 0.1)
            assert kernel(a4, vr, desired) == o5
        else:
            assert kernel(a4, vr) == o5
            assert fast.strengths == ref.strengths
        assert fast.weights == ref.weights
    assert ref.weights != list(params.output_weights)  # learning really moved them


def test_kernel_at_ties_and_far_inputs() -> None:
    """Inputs on centres, on midpoints (the nearest set is ambiguous there, see
    ``rules.candidate_rules``: the kernel may differ from the reference in the last bits)
    and far outside the universes (memberships underflow: the nearest sets' rule fires)."""
    alpha, beta = 2.0, 0.12
    fnn = MamdaniFnn(FnnParameters(alpha_m_per_s2=alpha, beta_m_per_s=beta))
    kernel = fnn.fast_raw()
    for a4 in np.linspace(-1.5 * alpha, 1.5 * alpha, 55).tolist():
        for vr in np.linspace(-1.5 * beta, 1.5 * beta, 37).tolist():
            ref = fnn.layers(a4, vr)
            # a few ulps at the midpoints (measured: 2 ulps of an O4 of 0.5)
            assert kernel(a4, vr) == pytest.approx(ref.output_a, rel=1e-14, abs=1e-15)
            np.testing.assert_allclose(fnn.strengths, ref.consequent_strengths, rtol=1e-14,
                                       atol=0)
    for a4, vr, n, m in [(1e6, 0.0, 6, 3), (-1e6, 0.11, 0, 6), (math.inf, -40.0, 6, 0),
                         (-0.7, -math.inf, 2, 0), (3e3, 5e2, 6, 6)]:
        k = int(RULE_TABLE[m, n])
        layers = fnn.layers(a4, vr)
        assert layers.consequent_strengths == tuple(float(i == k) for i in range(N_SETS))
        assert layers.output_a == fnn.weights[k] * OUTPUT_CENTRES_A[k]
        assert kernel(a4, vr) == layers.output_a
        assert fnn.strengths == layers.consequent_strengths
    with pytest.raises(ParameterError, match=r"a4=nan m/s\^2, v_r=0\.0 m/s; expected numbers"):
        kernel(math.nan, 0.0)


def test_nearest_sets_of_the_kernel_and_the_reference_agree() -> None:
    """The reference's nearest centre (by distance) and the pruned rules' premise: off the
    midpoints, the undominated rules hold every consequent's maximum."""
    sets = MembershipSets.from_parameters(OTHER_PARAMS)
    rng = np.random.default_rng(2)
    for a4, vr in _cell_inputs(sets, rng, 10):
        n = nearest_centre(a4, sets.centres_a)
        m = nearest_centre(vr, sets.centres_b)
        layers = evaluate_layers(sets, [1.0] * N_SETS, a4, vr)
        for k, group in enumerate(candidate_rules(n, m)):
            best = max(layers.rule_strengths[a][b] for a, b in group)
            assert best == layers.consequent_strengths[k]
    assert nearest_centre(math.inf, sets.centres_a) == N_SETS - 1
    assert nearest_centre(-math.inf, sets.centres_a) == 0


def test_batch_path_matches_the_reference() -> None:
    rng = np.random.default_rng(7)
    a4 = rng.normal(0.0, 3.0, 400)
    vr = rng.normal(0.0, 0.15, 400)
    a4[:3] = [1e5, -1e5, 40.0]  # underflowing memberships
    vr[2] = 9.0
    fnn = MamdaniFnn()
    ref = np.array([limit_current(fnn.layers(a, v).output_a)
                    for a, v in zip(a4, vr, strict=True)])
    np.testing.assert_allclose(batch_command(a4, vr, 3.1810, 0.1459), ref, rtol=0, atol=1e-12)
    # Broadcasting over parameter sets (the PSO path): column j uses alpha_j.
    alphas = np.array([1.0, 2.0, 5.0])
    weights = np.array([1.0, 0.9, 1.1, 1.0, 1.2, 0.8, 1.05])
    batch = batch_command(a4[:, None], vr[:, None], alphas[None, :], 0.1, weights)
    for j, alpha in enumerate(alphas):
        f = MamdaniFnn(FnnParameters(alpha_m_per_s2=alpha, beta_m_per_s=0.1,
                                     output_weights=tuple(weights)))
        np.testing.assert_allclose(batch[:, j], [f.output(a, v) for a, v in zip(a4, vr,
                                   strict=True)], rtol=0, atol=1e-12)


def test_output_clamped_to_the_coil_range() -> None:
    assert COIL_MAX_CURRENT_A == 2.0  # thesis sections 4.3, 5.4
    fnn = MamdaniFnn()
    # Rule (v_r NB, a4 NB) -> PB: O5 near +2 A; (PB, PB) -> NB: negative, clamped to 0 A.
    assert fnn.output(-3.181, -0.1459) == pytest.approx(fnn.raw_output(-3.181, -0.1459))
    assert 1.5 < fnn.output(-3.181, -0.1459) <= 2.0
    assert fnn.output(3.181, 0.1459) == 0.0
    fnn.set_weights([10.0] * 7)  # a weight that pushes O5 above 2 A is clamped at 2 A
    assert fnn.output(-3.181, -0.1459) == 2.0
    assert batch_command(-3.181, -0.1459, 3.181, 0.1459, [10.0] * 7) == 2.0
    assert math.isnan(limit_current(math.nan))
    with pytest.raises(ParameterError, match="weights has 3 entries; expected 7"):
        fnn.set_weights([1.0, 2.0, 3.0])


def test_backpropagation_step_eq_5_30() -> None:
    fnn = MamdaniFnn()
    a4, vr, d, eta = -1.0, -0.05, 1.2, 0.1
    o4 = np.asarray(fnn.layers(a4, vr).consequent_strengths)
    o5 = fnn.raw_output(a4, vr)
    before = np.array(fnn.weights)
    fnn.learn(d, o5, eta)
    expected = before - eta * (-(d - o5)) * o4 * OUTPUT_CENTRES_A / o4.sum()
    np.testing.assert_allclose(fnn.weights, expected, rtol=1e-12, atol=1e-15)
    # Repeated steps at a fixed input drive O5 to the desired current.
    for _ in range(500):
        fnn.learn(d, fnn.raw_output(a4, vr), eta)
    assert fnn.raw_output(a4, vr) == pytest.approx(d, abs=1e-6)
    weights = fnn.weights
    fnn.reset_weights()
    assert fnn.weights is weights  # restored in place: the kernels keep their list
    np.testing.assert_array_equal(fnn.weights, before)
    # the function form on plain lists, and the left-to-right sum of O^4
    w = [1.0] * N_SETS
    backpropagate(w, list(o4), d, o5, eta)
    np.testing.assert_allclose(w, expected, rtol=1e-12, atol=1e-15)
    assert strength_sum([0.1, 0.2, 0.3, 0.0, 0.0, 0.0, 0.4]) == ((0.1 + 0.2) + 0.3) + 0.4


def test_bad_parameters_rejected() -> None:
    with pytest.raises(ParameterError, match=r"alpha_m_per_s2=-1\.0 is out of range"):
        FnnParameters(alpha_m_per_s2=-1.0)
    with pytest.raises(ParameterError, match="output_weights has 3 entries; expected 7"):
        FnnParameters(output_weights=(1.0, 1.0, 1.0))


def test_kernel_source_is_one_factory_of_49_pair_kernels() -> None:
    source = kernel_source()
    compile(source, "<test>", "exec")
    assert source.startswith("def factory(")
    assert source.count("\n    def k") == N_SETS * N_SETS
