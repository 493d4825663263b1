"""The seated occupant from the seat and head accelerations (mreseat_control.occupant_estimate).

References: the plant's own head acceleration (a simulation of the whole seat, another
engine than the estimator's body filters): the true occupant's filter must reproduce it;
the law told the occupant (what estimating should reach); the law without the estimate
(bit for bit where the occupant is Table 2.1's).
"""

from __future__ import annotations

import numpy as np
import pytest

from mreseat_control.clipped_optimal import ClippedOptimalController
from mreseat_control.occupant_estimate import OccupantEstimator, occupant_grid
from mreseat_control.registry import make_controller
from mreseat_core.errors import ParameterError
from mreseat_plant.excitation.profiles import make_excitation
from mreseat_plant.models.human import HumanParameters
from mreseat_plant.simulation import simulate
from mreseat_plant.simulation.config import SimulationConfig
from mreseat_plant.simulation.metrics import compute_metrics

DT = 1e-3


def _accels(occupant_kg: float | None, name: str = "bell412-noise", seed: int = 0,
            duration_s: float = 4.0) -> tuple[np.ndarray, np.ndarray]:
    person = None if occupant_kg is None else HumanParameters().scaled_to_mass(occupant_kg)
    run = simulate(make_excitation(name, duration_s, 1000.0, seed),
                   make_controller("passive", current_a=0.0),
                   SimulationConfig(occupant=person), progress=False)
    names = list(run.dof_names)
    return run.accel_m_per_s2[:, names.index("seat")], run.accel_m_per_s2[:, names.index("head")]


def _moves(estimator: OccupantEstimator, seat: np.ndarray, head: np.ndarray
           ) -> list[tuple[int, float]]:
    return [(k, float(estimator.masses_kg[i])) for k, (s, h) in enumerate(zip(seat, head,
                                                                              strict=True))
            if (i := estimator.update(float(s), float(h))) is not None]


def test_the_grid_is_table_2_1_scaled_in_10_percent_steps() -> None:
    grid = occupant_grid()
    masses = [p.total_mass_kg for p in grid]
    assert grid[4] == HumanParameters()
    np.testing.assert_allclose(np.diff(np.log(masses)), np.log(1.1))
    assert masses[0] == pytest.approx(60.67 / 1.1**4)
    assert masses[-1] == pytest.approx(60.67 * 1.1**6)


def test_the_true_occupants_body_explains_the_plants_head_acceleration() -> None:
    seat, head = _accels(97.7)
    estimator = OccupantEstimator(DT)
    _moves(estimator, seat, head)
    at = int(np.argmin(np.abs(estimator.masses_kg - 97.7)))
    head_power = float(np.mean(head[-250:] ** 2))
    assert estimator.unexplained[at] < 1e-5 * head_power  # the plant's own body, to 1e-5
    # Table 2.1's body leaves about 0.7 % of the head's power here: 1000 x the true one's
    assert estimator.unexplained[estimator.nominal_index] > 1e-3 * head_power


@pytest.mark.parametrize("occupant_kg", [98.0, 41.4])
def test_a_heavy_or_light_occupant_is_found_within_its_first_second(occupant_kg: float) -> None:
    estimator = OccupantEstimator(DT)
    moves = _moves(estimator, *_accels(occupant_kg))
    assert len(moves) == 1, moves
    step, mass = moves[0]
    assert step < 1000
    assert mass == pytest.approx(occupant_kg, rel=0.05)


def test_table_2_1_a_quiet_floor_and_sensor_noise_never_move_it() -> None:
    rng = np.random.default_rng(2)
    for name, seed in (("bell412-noise", 0), ("noise", 3), ("bump", 0)):
        seat, head = _accels(None, name, seed, 2.0)
        estimator = OccupantEstimator(DT)
        assert _moves(estimator, seat, head) == []
        # 0.05 m/s^2 of noise on both accelerometers (5 x the observer's assumption)
        noisy = OccupantEstimator(DT)
        assert _moves(noisy, seat + rng.normal(0, 0.05, seat.size),
                      head + rng.normal(0, 0.05, head.size)) == []
    estimator = OccupantEstimator(DT)
    assert estimator.update(float("nan"), 0.0) is None
    assert not np.isnan(estimator.unexplained).any()


def test_clipped_optimal_gets_what_the_told_occupant_gives_and_changes_nothing_else() -> None:
    heavy = HumanParameters().scaled_to_mass(98.0)
    config = SimulationConfig(occupant=heavy)
    ex = make_excitation("bell412-noise", 6.0, 1000.0, 0)

    def aw(law: object) -> float:
        return compute_metrics(simulate(ex, law, config, progress=False)).head_aw_m_s2  # type: ignore[arg-type]

    estimating = ClippedOptimalController()
    blind = aw(ClippedOptimalController(estimate_occupant=False))
    found = aw(estimating)
    told = aw(ClippedOptimalController(estimate_occupant=False, config=config))
    assert estimating.occupant_estimator is not None
    assert estimating.occupant_estimator.occupant.total_mass_kg == pytest.approx(97.7, abs=0.1)
    assert blind - told > 0.01 * blind  # knowing the occupant matters here
    assert blind - found > 0.8 * (blind - told), (blind, found, told)
    estimating.reset()
    assert estimating.occupant_estimator.index == estimating.occupant_estimator.nominal_index
    default = SimulationConfig()
    for name, seed in (("bell412-noise", 4), ("noise", 3)):
        floor = make_excitation(name, 4.0, 1000.0, seed)
        on = simulate(floor, ClippedOptimalController(), default, progress=False)
        off = simulate(floor, ClippedOptimalController(estimate_occupant=False), default,
                       progress=False)
        np.testing.assert_array_equal(on.command_current_a, off.command_current_a)
    with pytest.raises(ParameterError, match="estimate_occupant='yes'"):
        ClippedOptimalController(estimate_occupant="yes")  # type: ignore[arg-type]
    with pytest.raises(ParameterError, match=r"ratio_max=1\.5 is out of range"):
        OccupantEstimator(DT, ratio_max=1.5)


def test_the_law_reports_its_estimates_for_the_nodes_diagnostics() -> None:
    """What the controller node puts in /diagnostics (``law_*``): the model it runs now."""
    heavy = SimulationConfig(occupant=HumanParameters().scaled_to_mass(98.0))
    guard = make_controller("shock-guard")
    assert guard.estimates() == {"rotor_speed_scale": 1.0, "rotor_speed_changes": 0.0,  # type: ignore[attr-defined]
                                 "occupant_mass_kg": pytest.approx(60.67),
                                 "occupant_changes": 0.0, "shocks": 0.0, "shock_steps": 0.0}
    simulate(make_excitation("bell412-noise", 2.0, 1000.0, 0), guard, heavy, progress=False)
    found = guard.estimates()  # type: ignore[attr-defined]
    assert found["occupant_mass_kg"] == pytest.approx(97.7, abs=0.1)
    assert found["occupant_changes"] == 1.0
    assert found["shocks"] == 0.0
