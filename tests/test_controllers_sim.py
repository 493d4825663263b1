"""Closed-loop tests of the ch. 5 controllers on the simulation core, against passive 0 A.

Physical expectations checked here (docs/controllers.md): every Table 5.1 harmonic lies above
the seat's first mode (undamped 1.64 Hz at 0 A), so stiffening the MRE raises the head response
and 0 A is near the best constant current; damping-style on-off skyhook therefore does worse
than passive 0 A; the energy-pumping stiffness-switching polarity diverges.
"""

from __future__ import annotations

import numpy as np
import pytest

from mreseat_control.best_constant import BestConstantController, find_best_constant_current
from mreseat_control.bound import TrajectoryController, offline_bound
from mreseat_control.fnn.parameters import FnnParameters
from mreseat_control.passive import PassiveController
from mreseat_control.pso import PsoOptions
from mreseat_control.psofnn.controller import PsoFnnController
from mreseat_control.psofnn.parameters import PsoFnnParameters
from mreseat_control.psofnn.training import (
    FlcBatchController,
    TrainingOptions,
    flc_fitness,
    train_psofnn,
)
from mreseat_control.registry import make_controller
from mreseat_control.scheduled import ScheduledController
from mreseat_control.skyhook import SkyhookController
from mreseat_control.stiffness_switching import StiffnessSwitchingController
from mreseat_plant.excitation.profiles import make_excitation
from mreseat_plant.simulation.batch import simulate_batch
from mreseat_plant.simulation.metrics import compute_metrics
from mreseat_plant.simulation.run import simulate


@pytest.fixture(scope="module")
def bell_noise():
    return make_excitation("bell412-noise", 4.0, 1000.0, 0)


@pytest.fixture(scope="module")
def passive_aw(bell_noise) -> float:
    return compute_metrics(simulate(bell_noise, PassiveController(0.0))).head_aw_m_s2


def aw(excitation, controller) -> float:
    return compute_metrics(simulate(excitation, controller)).head_aw_m_s2


def test_registry_builds_every_controller() -> None:
    for name in ("psofnn", "scheduled", "stiffness-switching"):
        assert make_controller(name).name == name


def test_skyhook_worse_than_passive_0a(bell_noise, passive_aw: float) -> None:
    # Eq. 5-18 sits at 2 A most of the time; the stiffer isolator transmits more above
    # resonance. Tolerance: the difference is tens of percent, far above rounding.
    assert aw(bell_noise, SkyhookController()) > 1.1 * passive_aw


def test_scheduled_equals_passive_when_map_says_0a() -> None:
    """The packaged best-current map is 0 A above about 2 Hz; under the Table 5.1 harmonics
    the scheduled controller must command 0 A throughout, i.e. reproduce passive 0 A."""
    ex = make_excitation("bell412", 2.0, 1000.0, 0)
    ctrl = ScheduledController()
    assert float(ctrl.best_current_map.current_a(5.4)) == 0.0
    run = simulate(ex, ctrl)
    ref = simulate(ex, PassiveController(0.0))
    assert np.all(run.coil_current_a == 0.0)
    np.testing.assert_allclose(run.head_accel_m_per_s2, ref.head_accel_m_per_s2, rtol=0,
                               atol=1e-9)


def test_stiffness_switching_laws(bell_noise, passive_aw: float) -> None:
    # Away-high (high stiffness while the excursion grows) at 0.5 A lowers Wk head
    # acceleration under harmonics + noise (measured about -9 % here); the opposite polarity
    # pumps energy in: the response grows exponentially (7x passive after 4 s here).
    assert aw(bell_noise, StiffnessSwitchingController()) < 0.97 * passive_aw
    assert aw(bell_noise, StiffnessSwitchingController(mode="away-low", signal="seat",
                                                       high_current_a=2.0)) > 5 * passive_aw


def test_psofnn_against_passive(bell_noise, passive_aw: float) -> None:
    run = simulate(bell_noise, PsoFnnController())
    m = compute_metrics(run)
    # The trained PSO-FNN sits near passive 0 A (its desired current is 0 A here): within
    # 10 % either way, far from the thesis's 62.59 % reduction.
    assert 0.9 * passive_aw < m.head_aw_m_s2 < 1.1 * passive_aw
    assert np.all((run.coil_current_a >= 0.0) & (run.coil_current_a <= 2.0))


def test_best_constant_and_bound_are_what_they_measure() -> None:
    ex = make_excitation("bell412-noise", 2.0, 1000.0, 0)
    best = find_best_constant_current(ex, n_grid=5, refine=False)
    assert best.value == pytest.approx(float(np.min(best.grid_value)), rel=0)
    assert best.value <= best.grid_value[0]  # 0 A is on the grid
    ctrl = BestConstantController(ex, current_a=best.current_a)
    assert aw(ex, ctrl) == pytest.approx(best.value, rel=1e-12)
    bound = offline_bound(ex, n_segments=4, max_iter=3, start_current_a=best.current_a)
    assert bound.head_aw_m_s2 <= bound.start_head_aw_m_s2
    # Replaying the bound's trajectory through the ordinary simulate() measures the same aw.
    assert aw(ex, TrajectoryController(bound.currents_a)) == pytest.approx(bound.head_aw_m_s2,
                                                                          rel=1e-9)


def test_flc_batch_equals_scalar_controllers() -> None:
    """The vectorised PSO fitness path equals one scalar FLC run per particle."""
    ex = make_excitation("bell412-noise", 0.3, 1000.0, 0)
    alphas = np.array([0.3, 3.181, 8.0])
    betas = np.array([0.01, 0.1459, 0.4])
    batch = simulate_batch(ex, FlcBatchController(alphas, betas), n_plants=3)
    for i, (a, b) in enumerate(zip(alphas, betas, strict=True)):
        params = PsoFnnParameters(fnn=FnnParameters(alpha_m_per_s2=a, beta_m_per_s=b))
        run = simulate(ex, PsoFnnController(params, learning=False), engine="step")
        np.testing.assert_allclose(batch.head_accel_m_per_s2[i], run.head_accel_m_per_s2,
                                   rtol=1e-9, atol=1e-12)
    rms = flc_fitness(np.column_stack([alphas, betas]), ex)
    np.testing.assert_allclose(rms, np.sqrt(np.mean(batch.head_accel_m_per_s2**2, axis=1)),
                               rtol=1e-12)


def test_training_reproducible_with_seed() -> None:
    opts = TrainingOptions(seed=3, record_duration_s=1.0,
                           pso=PsoOptions(n_particles=8, n_iterations=3))
    a = train_psofnn(opts)
    b = train_psofnn(opts)
    assert a == b
    c = train_psofnn(TrainingOptions(seed=4, record_duration_s=1.0,
                                     pso=PsoOptions(n_particles=8, n_iterations=3)))
    assert c.fnn != a.fnn
    # The reported fitness is what the trained parameters measure.
    ex = make_excitation("bell412-noise", 1.0, 1000.0, 3).head(100)
    measured = flc_fitness(np.array([[a.fnn.alpha_m_per_s2, a.fnn.beta_m_per_s]]), ex)[0]
    assert a.training["best_fitness_head_rms_m_s2"] == pytest.approx(measured, rel=1e-12)
    lo, hi = opts.alpha_bounds_m_per_s2
    assert lo <= a.fnn.alpha_m_per_s2 <= hi
