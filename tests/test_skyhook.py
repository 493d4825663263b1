"""On-off skyhook (thesis Eq. 5-18), passive controller and the controller registry."""

from __future__ import annotations

import numpy as np
import pytest

from mreseat_control.passive import PassiveController
from mreseat_control.registry import controller_names, make_controller
from mreseat_control.skyhook import SkyhookController, skyhook_on
from mreseat_core.errors import ParameterError
from mreseat_core.interfaces import Controller, Measurement
from mreseat_plant.simulation import BatchMeasurement, SwitchingController


def _m(seat_v: float, floor_v: float) -> Measurement:
    return Measurement(0.0, 0.0, 0.0, 0.0, seat_v, floor_v, seat_v - floor_v, 0.0, 0.0)


# Hand-checked against Eq. 5-18: I = 2 A if x_s'(x_s' - x_0') >= 0 else 0 A.
CASES = [
    (0.10, 0.05, 2.0),   # 0.10 * 0.05 > 0: seat moving up faster than the floor
    (0.10, 0.20, 0.0),   # 0.10 * -0.10 < 0
    (-0.10, -0.20, 0.0),  # -0.10 * 0.10 < 0
    (-0.10, 0.00, 2.0),  # -0.10 * -0.10 > 0
    (0.00, 0.30, 2.0),   # 0 >= 0: the boundary belongs to "on"
    (0.05, 0.05, 2.0),   # relative velocity 0: product 0 >= 0
]


@pytest.mark.parametrize(("seat_v", "floor_v", "expected"), CASES)
def test_skyhook_switching_rule(seat_v: float, floor_v: float, expected: float) -> None:
    ctrl = SkyhookController()
    assert ctrl.step(_m(seat_v, floor_v), 1e-3) == expected
    assert skyhook_on(seat_v, floor_v) == (expected == 2.0)


def test_skyhook_vectorised_rule_equals_scalar() -> None:
    rng = np.random.default_rng(0)
    vs, v0 = rng.standard_normal(200), rng.standard_normal(200)
    vs[:3] = 0.0
    z = np.zeros(200)
    bm = BatchMeasurement(z, z, z, z, vs, v0, vs - v0, z, z)
    ctrl = SkyhookController(on_current_a=1.5, off_current_a=0.2)
    scalar = [ctrl.step(_m(a, b), 1e-3) for a, b in zip(vs, v0, strict=True)]
    np.testing.assert_array_equal(ctrl.step_batch(bm, 1e-3), scalar)
    assert isinstance(ctrl, SwitchingController)
    assert isinstance(ctrl, Controller)


def test_passive_and_registry() -> None:
    assert {"passive", "skyhook"} <= set(controller_names())
    p = make_controller("passive", current_a=2.0)
    assert p.step(_m(1.0, -1.0), 1e-3) == 2.0
    assert p.name == "passive-2A"
    assert make_controller("skyhook").name == "skyhook"
    with pytest.raises(ParameterError, match=r"current_a=2\.5 is out of range"):
        PassiveController(2.5)
    with pytest.raises(ParameterError, match="controller='lqr' is unknown"):
        make_controller("lqr")
    with pytest.raises(ParameterError, match="does not accept options"):
        make_controller("skyhook", gain=3.0)
    with pytest.raises(ParameterError, match=r"off_current_a=3\.0"):
        SkyhookController(on_current_a=2.0, off_current_a=3.0)


def test_registry_reports_factory_options() -> None:
    from mreseat_control.registry import controller_options

    assert "current_a" in controller_options("passive")
    assert set(controller_options("skyhook")) == {"on_current_a", "off_current_a"}
    with pytest.raises(ParameterError, match="controller='nope' is unknown"):
        controller_options("nope")
