"""The per-step semi-active limit (mreseat_control.optimal), against independent references.

* the forward recursion against the ordinary engine (``simulate``) for the same currents,
  ideal coil and lag coil with a delay (rounding-level agreement), and the chunked scan
  against the plain loop;
* the table's chord slopes against the analytic (Fréchet) derivative of the plant;
* the adjoint gradient against central differences, through delay and lag coil;
* the limit is at least as good as the best constant current and the 50-segment bound
  (computed independently, not given as a start) on short records of three families;
* on a 10 Hz sine above the seat resonance, the limit finds no steady-state gain that the
  transmissibility family rules out (docs/controllers.md, "The semi-active limit");
* windows carry the state, the disk cache returns the same result, the registry and
  ``mreseat simulate --controller limit`` run it.
"""

from __future__ import annotations

import json

import numpy as np
import pytest
import scipy.signal

from mreseat.cli import main
from mreseat_control.best_constant import find_best_constant_current
from mreseat_control.bound import TrajectoryController, offline_bound
from mreseat_control.optimal import semi_active_limit
from mreseat_control.optimal.adjoint import adjoint
from mreseat_control.optimal.cache import cache_dir
from mreseat_control.optimal.forward import forward
from mreseat_control.optimal.objective import Objective
from mreseat_control.optimal.problem import RecordProblem, commands_from_applied
from mreseat_control.optimal.scan import (
    BlockLayout,
    ltv_scan,
    ltv_scan_loop,
    scan_blocks,
    scan_blocks_loop,
)
from mreseat_control.optimal.starts import _segment_optimum
from mreseat_control.optimal.tables import analytic_derivative
from mreseat_control.registry import make_controller
from mreseat_core.errors import ParameterError
from mreseat_iso2631 import apply_weighting, digital_sos
from mreseat_plant.excitation.profiles import harmonic, make_excitation
from mreseat_plant.mre.suspension import transmissibility_family
from mreseat_plant.simulation.coil import CoilDriverParameters
from mreseat_plant.simulation.config import SimulationConfig
from mreseat_plant.simulation.metrics import compute_metrics
from mreseat_plant.simulation.run import simulate

LAG_DELAY = SimulationConfig(control_delay_steps=3, coil=CoilDriverParameters())


@pytest.fixture(scope="module")
def record():
    return make_excitation("bell412-noise", 1.0, 1000.0, 0)


@pytest.fixture(autouse=True)
def _private_cache(tmp_path, monkeypatch):
    monkeypatch.setenv("MRESEAT_CACHE_DIR", str(tmp_path / "cache"))


def _applied(problem, commands):
    d = problem.delay_steps
    out = np.full(problem.n_steps, problem.initial_current_a)
    out[d:] = commands[:problem.n_steps - d]
    return out


@pytest.mark.parametrize("config", [SimulationConfig(), LAG_DELAY], ids=["ideal", "lag+delay"])
def test_forward_is_the_engine(record, config):
    problem = RecordProblem.build(record, config, None, 2.0)
    commands = np.round(np.random.default_rng(1).uniform(0.0, 2.0, record.n_samples), 3)
    run = simulate(record, TrajectoryController(commands), config, engine="step")
    head = run.head_accel_m_per_s2
    segment = problem.segment(0, problem.n_steps, problem.z0, problem.initial_current_a)
    applied = _applied(problem, commands)
    scale = np.max(np.abs(head))
    # the engine's own plant (nearest level) and the surrogate on grid currents
    quantised = forward(segment, applied, quantise=True)
    assert np.max(np.abs(quantised.head_m_s2 - head[1:])) < 1e-10 * scale
    np.testing.assert_allclose(quantised.states, run.states, rtol=0, atol=1e-10 * np.max(
        np.abs(run.states)))
    if config.coil is None:  # grid currents: the interpolation is exact at every level
        surrogate = forward(segment, applied)
        assert np.max(np.abs(surrogate.head_m_s2 - head[1:])) < 1e-10 * scale
    assert problem.head0_m_s2 == pytest.approx(head[0], abs=1e-12 * scale)


def test_chunked_scan_is_the_loop():
    rng = np.random.default_rng(2)
    mats = 0.3 * rng.standard_normal((997, 5, 5)) + np.eye(5) * 0.5
    x0 = rng.standard_normal(5)
    loop = ltv_scan_loop(mats, x0)
    for chunk in (None, 1, 7, 997):
        np.testing.assert_allclose(ltv_scan(mats, x0, chunk_steps=chunk), loop,
                                   rtol=1e-12, atol=1e-12 * np.max(np.abs(loop)))
    layout = BlockLayout(997, 10)  # 100 chunks, 3 padding steps
    blocks = np.empty((layout.slots, 5, 5))
    blocks[layout.valid] = mats[layout.order[layout.valid]]
    blocks[~layout.valid] = np.eye(5)
    shaped = blocks.reshape(layout.length, layout.chunks, 5, 5)
    for scan in (scan_blocks, scan_blocks_loop):
        np.testing.assert_allclose(layout.natural(scan(shaped, x0))[:998], loop, rtol=1e-12,
                                   atol=1e-12 * np.max(np.abs(loop)))


def test_table_chord_slope_is_the_frechet_derivative(record):
    problem = RecordProblem.build(record, SimulationConfig(), None, 2.0)
    table, di = problem.table, problem.table.current_resolution_a
    levels = np.array([0, 1, 400, 1000, 1998])
    mid = (levels + 0.5) * di
    analytic = analytic_derivative(problem.plant, mid, table.freq_hz)
    chord = table.d_step[levels] / di
    for a, c in zip(analytic, chord, strict=True):
        assert np.max(np.abs(a - c)) <= 1e-6 * np.max(np.abs(a))
    # and at the bounds (one-sided stencil of the law)
    ends = analytic_derivative(problem.plant, np.array([0.0, 2.0]), table.freq_hz)
    assert np.max(np.abs(ends[0] - table.d_step[0] / di)) <= 2e-3 * np.max(np.abs(ends[0]))
    with pytest.raises(ParameterError, match="currents_a"):
        analytic_derivative(problem.plant, np.array([2.5]), table.freq_hz)


@pytest.mark.parametrize("objective", ["aw", "vdv", "aw+energy"])
def test_adjoint_gradient_against_central_differences(record, objective):
    problem = RecordProblem.build(record, LAG_DELAY, None, 2.0)
    obj = Objective(objective, record.fs_hz, energy_weight=0.01)
    past = obj.start(problem.head0_m_s2)
    segment = problem.segment(0, problem.n_steps, problem.z0, problem.initial_current_a)
    coil, di = problem.coil, problem.table.current_resolution_a
    # Applied currents whose step means sit at 1 mA cell midpoints (so the perturbed means
    # stay inside their cells): invert the lag for a smooth target of means.
    t = np.arange(problem.n_steps) * 1e-3
    target = (np.floor((1.0 + 0.6 * np.sin(2 * np.pi * 1.3 * t)) / di) + 0.5) * di
    applied = np.empty(problem.n_steps)
    current = problem.initial_current_a
    for k, m in enumerate(target):
        applied[k] = (m - coil.beta * current) / (1.0 - coil.beta)
        current = coil.decay * current + (1.0 - coil.decay) * applied[k]

    def value(a):
        tape = forward(segment, a)
        return obj.value_and_grad(past, tape.head_m_s2, tape.mean_current_a)[0]

    tape = forward(segment, applied)
    np.testing.assert_allclose(tape.mean_current_a, target, atol=1e-9)
    _, gh, gm = obj.value_and_grad(past, tape.head_m_s2, tape.mean_current_a)
    grad = adjoint(segment, tape, gh, gm)
    rng = np.random.default_rng(3)
    for _ in range(3):
        d = rng.standard_normal(problem.n_steps)
        d /= np.max(np.abs(d))
        h = 0.3 * di  # moves every mean by < 0.3 mA: no level is crossed
        fd = (value(applied + h * d) - value(applied - h * d)) / (2 * h)
        assert abs(grad @ d - fd) <= 1e-6 * abs(fd)


def _limit_short(excitation, max_iter=40, **options):
    return semi_active_limit(excitation, starts=("zero",), max_iter=max_iter, cache=False,
                             **options)


@pytest.mark.parametrize("family", ["bell412-noise", "noise", "bump"])
def test_limit_beats_best_constant_and_segment_bound(family):
    ex = make_excitation(family, 1.0, 1000.0, 0)
    limit = _limit_short(ex)
    best = find_best_constant_current(ex, n_grid=11)
    bound = offline_bound(ex, n_segments=10, max_iter=10)
    # the "segments" start (the bound's problem by adjoint gradients) finds the same optimum
    segments = _segment_optimum(ex, None, 2.0, n_segments=10, max_iter=10)
    segments_aw = compute_metrics(simulate(ex, TrajectoryController(segments))).head_aw_m_s2
    assert segments_aw <= bound.head_aw_m_s2 * (1.0 + 1e-6)
    assert np.isfinite(limit.value)
    assert limit.value > 0.0
    assert limit.value < best.value
    assert limit.value < bound.head_aw_m_s2
    # the re-simulation agrees with the surrogate within the 1 mA quantisation
    assert abs(limit.quantisation_gap) < 1e-4 * limit.value
    assert limit.gradient_check_rel_error < 1e-5
    assert limit.currents_a.min() >= 0.0
    assert limit.currents_a.max() <= 2.0


def test_no_gain_the_frequency_response_rules_out():
    """10 Hz floor sine, above the seat's first mode (1.64 Hz at 0 A, 2.17 Hz at 2 A)."""
    f_hz, amp = 10.0, 1.0
    ex = harmonic([f_hz], [amp], 1.5, 1000.0, name="sine-10Hz")
    currents = np.linspace(0.0, 2.0, 21)
    family = transmissibility_family(currents, [f_hz])[:, 0]
    assert np.argmin(family) == 0  # above resonance, any stiffer isolator transmits more
    wk = abs(scipy.signal.sosfreqz(digital_sos("Wk", 1000.0), worN=[f_hz], fs=1000.0)[1][0])
    steady_aw = wk * family[0] * amp / np.sqrt(2.0)  # the best LTI seat, steady state
    limit = semi_active_limit(ex, starts=("zero", "best-constant"), max_iter=40,
                              screen_iter=10, cache=False)
    run = simulate(ex, TrajectoryController(limit.currents_a))
    aw = apply_weighting(run.head_accel_m_per_s2, 1000.0)
    tail = float(np.sqrt(np.mean(aw[-500:] ** 2)))  # the last 0.5 s (5 periods)
    passive = compute_metrics(simulate(ex, make_controller("passive"))).head_aw_m_s2
    assert np.isfinite(limit.value)
    assert limit.value >= 0.0
    assert limit.value <= passive  # it may damp the start transient (the seat mode) ...
    assert abs(limit.quantisation_gap) < 1e-4 * limit.value
    # ... but not the steady 10 Hz response below the best constant current's (the 5 %
    # allow the digital Wk's 1.4 % and rounding; the ringing transient only adds to `tail`)
    assert tail >= 0.95 * steady_aw


def test_windows_carry_the_state(record):
    whole = _limit_short(record, max_iter=25)
    windowed = _limit_short(record, max_iter=25, window_s=0.4, overlap_s=0.1)
    assert windowed.windows == 3
    assert whole.windows == 1
    assert abs(windowed.quantisation_gap) < 1e-4 * windowed.value  # committed states chain
    assert windowed.value < whole.starts[0].start_value  # better than its 0 A start
    assert windowed.value <= 1.05 * whole.value


def test_cache_registry_and_cli(record, capsys, monkeypatch):
    first = semi_active_limit(record, starts=("zero",), max_iter=5)
    again = semi_active_limit(record, starts=("zero",), max_iter=5)
    assert not first.from_cache
    assert again.from_cache
    np.testing.assert_array_equal(first.currents_a, again.currents_a)
    assert again.value == first.value
    assert again.cache_key == first.cache_key
    (cache_dir() / f"{first.cache_key}.npz").write_bytes(b"damaged")
    rebuilt = semi_active_limit(record, starts=("zero",), max_iter=5)
    assert not rebuilt.from_cache  # a damaged entry is recomputed (and rewritten)
    np.testing.assert_array_equal(rebuilt.currents_a, first.currents_a)
    assert semi_active_limit(record, starts=("zero",), max_iter=5).from_cache
    other = semi_active_limit(record, starts=("zero",), max_iter=6)
    assert not other.from_cache
    assert other.cache_key != first.cache_key
    # The registry and the CLI wiring (excitation and config handed to the controller, the
    # replay run), with the solver on a small budget (its defaults are measured in
    # bench/bench_limit.py).
    import mreseat_control.optimal.controller as module

    def cheap(excitation, config, **options):
        return semi_active_limit(excitation, config, starts=("zero",), max_iter=10,
                                 objective=options["objective"], cache=options["cache"])

    monkeypatch.setattr(module, "semi_active_limit", cheap)
    controller = make_controller("limit", excitation=record)
    assert controller.name == "limit"
    problem = RecordProblem.build(record, None, None, 2.0)
    assert np.array_equal(commands_from_applied(problem, controller.limit.applied_current_a),
                          controller.limit.currents_a)
    short = ["simulate", "--controller", "limit", "--excitation", "bump", "--duration", "1"]
    assert main([*short, "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    bump = make_excitation("bump", 1.0, 1000.0, 0)
    passive = compute_metrics(simulate(bump, make_controller("passive"))).head_aw_m_s2
    assert doc["controller"] == "limit"
    assert doc["metrics"]["head_aw_m_s2"] < passive
    with pytest.raises(ParameterError, match="mre_frequency"):
        semi_active_limit(record, SimulationConfig(mre_frequency="online"), cache=False)
    with pytest.raises(ParameterError, match="slew"):
        semi_active_limit(record, SimulationConfig(coil=CoilDriverParameters(
            time_constant_s=0.0)), cache=False)
