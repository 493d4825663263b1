"""The receding-horizon optimum with a limited floor preview (mreseat_control.optimal.preview).

References: the floor's own samples (the forecast is the true record over the preview and a
trapezoid integral of the forecast acceleration beyond it, continuous at the splice); the
one-window solve of the limit with the same L-BFGS-B budget (with full preview the
receding loop re-optimises a window whose objective is the record's, warm-started from that
plan, so it can only improve on it and must land next to it).
"""

from __future__ import annotations

import numpy as np
import pytest

from mreseat_control.optimal.limit import semi_active_limit
from mreseat_control.optimal.preview import forecast_inputs, receding_horizon
from mreseat_core.errors import ParameterError
from mreseat_plant.excitation.profiles import make_excitation


def test_forecast_inputs_are_the_true_floor_over_the_preview_and_coast_beyond() -> None:
    ex = make_excitation("noise", 1.0, 1000.0, 3)
    u = ex.inputs()
    true = np.hstack([u[:-1], u[1:]])
    full = forecast_inputs(ex, 100, 400, 300, np.zeros(0))
    np.testing.assert_array_equal(full, true[100:400])
    part = forecast_inputs(ex, 100, 400, 20, np.zeros(280))
    np.testing.assert_array_equal(part[:20], true[100:120])  # samples 100..120 known
    x, v = part[:, 2], part[:, 3]  # u[k+1] of steps 100..399: samples 101..400
    dt = ex.dt_s
    # sample 121: half a trapezoid step of the last known acceleration, then constant
    assert v[20] == pytest.approx(ex.velocity_m_per_s[120] + 0.5 * dt * ex.accel_m_per_s2[120])
    np.testing.assert_allclose(v[21:], v[20], rtol=0, atol=1e-15)
    np.testing.assert_allclose(np.diff(x[21:]), v[20] * dt, rtol=1e-9, atol=1e-15)
    assert not np.allclose(x[60:], true[160:400, 2])  # the true floor does not coast


def test_full_preview_reproduces_the_one_window_limit_and_no_preview_loses() -> None:
    ex = make_excitation("noise", 1.0, 1000.0, 0)
    one = semi_active_limit(ex, starts=("zero",), max_iter=40, cache=False)
    full = receding_horizon(ex, preview_s=1.0, replan_s=0.25, horizon_s=1.0, max_iter=40)
    assert full.plans == 4
    assert full.surrogate_aw_m_s2 <= one.surrogate_value * (1.0 + 1e-12)
    assert full.head_aw_m_s2 == pytest.approx(one.head_aw_m_s2, rel=1e-3)
    blind = receding_horizon(ex, preview_s=0.0, replan_s=0.25, horizon_s=1.0, max_iter=40)
    assert blind.head_aw_m_s2 > 1.02 * full.head_aw_m_s2


@pytest.mark.parametrize(("kwargs", "name"), [
    ({"preview_s": -0.01}, "preview_s=-0.01"),
    ({"preview_s": 0.0, "replan_s": 2.0}, "replan_s=2.0"),
    ({"preview_s": 0.0, "forecast": "oracle"}, "forecast='oracle'"),
    ({"preview_s": 0.0, "max_iter": 0}, "max_iter=0"),
])
def test_bad_options_name_the_value(kwargs: dict[str, object], name: str) -> None:
    ex = make_excitation("noise", 1.0, 1000.0, 0)
    with pytest.raises(ParameterError, match=name):
        receding_horizon(ex, **kwargs)  # type: ignore[arg-type]
