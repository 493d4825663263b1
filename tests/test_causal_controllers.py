"""The causal model-based controllers: clipped-optimal (LQ + Eq. 5-19) and predictive.

Independent references: scipy's sosfilt for the Wk state space, the simulated plant's own
states for the observer, the iterated Riccati recursion for the ARE gain, the MRE law itself
for the force-to-current inverse, a synthetic harmonic signal for the floor predictor, and
a step-by-step simulation of each candidate for the predictive costs.
"""

from __future__ import annotations

import json
import time

import numpy as np
import pytest

from mreseat.cli import main
from mreseat_control.causal_model import RelativeSeatModel, SeatObserver, weighting_state_space
from mreseat_control.clipped_optimal import (
    ClippedOptimalController,
    augmented_seat,
    current_for_force,
    floor_model,
    iterate_riccati,
    lq_gain,
)
from mreseat_control.harmonic_predictor import HarmonicPredictor
from mreseat_control.predictive import PredictiveController
from mreseat_control.registry import make_controller
from mreseat_core.errors import ParameterError
from mreseat_core.interfaces import Measurement
from mreseat_iso2631.digital import apply_weighting
from mreseat_plant.excitation.profiles import BELL412_FREQS_HZ, make_excitation
from mreseat_plant.simulation import simulate
from mreseat_plant.simulation.config import SimulationConfig, default_plant_for


@pytest.fixture(scope="module")
def model() -> RelativeSeatModel:
    return RelativeSeatModel(default_plant_for(SimulationConfig(), 1e-3))


@pytest.fixture(scope="module")
def predictive() -> PredictiveController:
    return PredictiveController()


def test_wk_state_space_equals_the_evaluation_filter() -> None:
    x = np.random.default_rng(3).standard_normal(2000)
    wk = weighting_state_space("Wk", 1000.0)
    assert np.max(np.abs(wk.filter(x) - apply_weighting(x, 1000.0))) < 1e-10


def test_relative_model_and_observer_track_the_simulated_plant(model: RelativeSeatModel) -> None:
    plant = model.plant
    n = plant.n_dof
    rigid = np.zeros((2 * n, 2))
    rigid[:n, 0] = rigid[n:, 1] = 1.0
    a, b = plant.continuous(12000.0, 60.0)
    expected = np.zeros((2 * n, 2))
    expected[:n, 1] = 1.0  # forces vanish under rigid motion: A T + B = [1 x0'; 0]
    assert np.allclose(a @ rigid + b, expected, atol=1e-9)

    observer = SeatObserver(model)
    assert observer.error_spectral_radius < 1.0
    estimates: list[np.ndarray] = []

    class Recording:
        name = "recording"

        def reset(self) -> None:
            observer.reset()

        def step(self, m: Measurement, dt_s: float) -> float:
            estimates.append(observer.update(
                model.level_index(m.coil_current_a), m.floor_accel_m_per_s2, m.mre_deflection_m,
                m.relative_velocity_m_per_s, m.head_accel_m_per_s2, m.seat_accel_m_per_s2).copy())
            return 1.5 if int(m.time_s * 20) % 2 else 0.0  # switches 0 / 1.5 A every 50 ms

    result = simulate(make_excitation("bell412-noise", 1.0, 1000.0, 5), Recording(),
                      SimulationConfig(), engine="step")
    true = np.hstack([result.displacement_m - result.floor_displacement_m[:, None],
                      result.velocity_m_per_s - result.floor_velocity_m_per_s[:, None]])
    est = np.asarray(estimates)
    err = np.sqrt(np.mean((est[200:] - true[200:]) ** 2, axis=0))
    scale = np.sqrt(np.mean(true[200:] ** 2, axis=0))
    assert np.all(err < 0.01 * scale)


def test_are_gain_equals_the_iterated_riccati_recursion(model: RelativeSeatModel) -> None:
    seat = augmented_seat(model, 0)
    q = np.outer(seat.c, seat.c)
    r = 1e-4
    k_are, p_are = lq_gain(seat.a, seat.b, q, r)
    k_it, p_it, iterations = iterate_riccati(seat.a, seat.b, q, r)
    assert iterations > 10
    assert np.allclose(k_are, k_it, rtol=1e-6, atol=1e-9 * np.max(np.abs(k_are)))
    assert np.allclose(p_are, p_it, rtol=1e-6, atol=1e-9 * np.max(np.abs(p_are)))


def test_floor_model_reproduces_the_seat_driven_by_its_harmonic(
        model: RelativeSeatModel) -> None:
    seat = augmented_seat(model, 0)
    f_hz, amp, phase = 16.2, 0.3, 0.7
    a, _, _ = floor_model(seat, 10.0, (f_hz,), model.dt_s, harmonic_decay_s=10.0)
    ns = seat.n_state
    x = np.zeros(a.shape[0])
    x[:ns] = np.random.default_rng(2).standard_normal(ns) * 1e-4
    x[ns + 1], x[ns + 2] = amp * np.cos(phase), amp * np.sin(phase)
    ref = x[:ns].copy()
    rho = np.exp(-model.dt_s / 10.0)
    floor = [amp * rho**k * np.cos(2 * np.pi * f_hz * k * model.dt_s + phase) for k in range(301)]
    for k in range(300):
        x = a @ x
        ref = seat.a @ ref + seat.e0 * floor[k] + seat.e1 * floor[k + 1]
    assert np.allclose(x[:ns], ref, rtol=1e-9, atol=1e-12)
    assert x[ns + 1] == pytest.approx(floor[300], rel=1e-9)


def test_force_to_current_hits_reachable_forces_and_clips_the_rest(
        model: RelativeSeatModel) -> None:
    mre = model.plant.mre
    f = model.mre_freq_hz
    k0, c0 = float(mre.stiffness_n_per_m(0.0, f)), float(mre.damping_n_s_per_m(0.0, f))
    dk = model.stiffness_n_per_m - k0
    dc = model.damping_n_s_per_m - c0

    def force(current: float, d: float, rate: float) -> float:  # from the MRE law itself
        return -((float(mre.stiffness_n_per_m(current, f)) - k0) * d
                 + (float(mre.damping_n_s_per_m(current, f)) - c0) * rate)

    for target_a, d, rate in ((0.737, 1e-3, 0.01), (1.234, -2e-3, 0.05), (0.05, 5e-4, -0.002)):
        desired = force(target_a, d, rate)
        got = current_for_force(desired, d, rate, model.currents_a, dk, dc)
        assert got == pytest.approx(target_a, abs=2e-3)
        assert force(got, d, rate) == pytest.approx(desired, rel=1e-3)
    d, rate = 1e-3, 0.01
    top = force(2.0, d, rate)
    assert current_for_force(2.0 * top, d, rate, model.currents_a, dk, dc) == 2.0
    assert current_for_force(-top, d, rate, model.currents_a, dk, dc) == 0.0


def test_harmonic_predictor_recovers_amplitudes_and_phases() -> None:
    fs = 1000.0
    t = np.arange(3000) / fs
    amps = np.array([0.3, 0.2, 0.1, 0.25, 0.05, 0.1, 0.15, 0.3])
    phases = np.linspace(-2.5, 2.9, 8)
    omega = 2 * np.pi * np.asarray(BELL412_FREQS_HZ)
    signal = np.sin(np.outer(t, omega) + phases) @ amps
    noisy = signal + 0.02 * np.random.default_rng(0).standard_normal(t.size)
    pred = HarmonicPredictor(BELL412_FREQS_HZ, 1.0 / fs, 40, memory_s=1.0)
    for ti, ai in zip(t[:2500], noisy[:2500], strict=True):
        pred.update(float(ti), float(ai))
    got_a, got_p = pred.amplitudes_phases()
    assert np.allclose(got_a, amps, atol=0.01)
    assert np.allclose(np.angle(np.exp(1j * (got_p - phases))), 0.0, atol=0.1)
    assert np.max(np.abs(pred.predict() - signal[2500:2540])) < 0.03


def test_predictive_costs_and_choice_match_a_brute_force_simulation(
        model: RelativeSeatModel, predictive: PredictiveController) -> None:
    rng = np.random.default_rng(7)
    m = predictive.model
    wk = weighting_state_space("Wk", 1000.0)
    xi = rng.standard_normal(m.n_state) * np.r_[np.full(m.n_dof, 1e-3), np.full(m.n_dof, 2e-2)]
    w = rng.standard_normal(wk.n_state) * 1e-3
    horizon = predictive.horizon_steps
    floor = 0.3 * np.sin(2 * np.pi * 5.4 * np.arange(horizon + 1) * 1e-3 + 0.4)
    costs = predictive.costs(np.r_[xi, w], float(floor[0]), floor[1:], 0.0)
    brute = []
    for level in predictive.level_indices:
        x, ws, total = xi.copy(), w.copy(), 0.0
        a0 = np.r_[floor, np.zeros(8000)]  # then the seat decays at 0 A for 8 s
        for j in range(a0.size - 1):
            lv = level if j < predictive.hold_steps else 0
            head = float(m.head_row @ x)
            ws = wk.a @ ws + wk.b * head
            x = m.phi[lv] @ x + m.gamma0[lv] * a0[j] + m.gamma1[lv] * a0[j + 1]
            total += (float(wk.c @ ws) + wk.d * float(m.head_row @ x)) ** 2
        brute.append(total)
    assert np.allclose(costs, brute, rtol=1e-4)
    assert int(np.argmin(costs)) == int(np.argmin(brute))


@pytest.mark.parametrize("name", ["clipped-optimal", "predictive"])
def test_controllers_run_in_simulate_within_range_and_budget(name: str) -> None:
    controller = make_controller(name)
    result = simulate(make_excitation("bell412-noise", 0.5, 1000.0, 1), controller,
                      SimulationConfig())
    commands = result.command_current_a[1:]
    assert np.all((commands >= 0.0) & (commands <= 2.0))
    assert np.ptp(commands) > 0.0  # it does switch
    meas = Measurement(0.0, 0.1, 0.1, 0.1, 0.01, 0.01, 0.0, 1e-4, 0.5)
    controller.reset()
    start = time.perf_counter()
    for _ in range(300):
        controller.step(meas, 1e-3)
    per_step_s = (time.perf_counter() - start) / 300
    assert per_step_s < 2e-3  # loose bound here; the 100 us target is bench/bench_causal.py


def test_clipped_optimal_through_the_cli(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["simulate", "--excitation", "noise", "--controller", "clipped-optimal",
                 "--duration", "1", "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["controller"] == "clipped-optimal"
    assert 0.0 < doc["metrics"]["mean_current_a"] <= 2.0


def test_bad_options_are_refused() -> None:
    with pytest.raises(ParameterError, match="force_weight"):
        ClippedOptimalController(force_weight=-1.0)
    with pytest.raises(ParameterError, match="levels_a"):
        PredictiveController(levels_a=(0.0, 3.0))
