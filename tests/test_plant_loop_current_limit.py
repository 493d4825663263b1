"""The plant's view of the coil driver's declared current limit, without ROS.

:class:`~mreseat.plant_loop.current_limit.DeclaredLimit` fed by hand: the declarations of a
driver (before the start, late, none, above the model's 2 A) and measured currents, each
expected level and message written out; :func:`merge_status` against the plant loop's own
levels.
"""

from __future__ import annotations

import json
import math

import pytest

from mreseat.plant_loop.current_limit import (
    OVER_LIMIT_TOLERANCE_A,
    DeclaredLimit,
    merge_status,
)
from mreseat_core.strict_json import strict_json

TOPIC, CURRENT = "/drv/current_limit", "/drv/current"


def limit() -> DeclaredLimit:
    return DeclaredLimit(2.0, TOPIC, CURRENT)


def test_a_limit_declared_before_the_start_is_recorded_and_a_healthy_run_is_ok() -> None:
    lim = limit()
    assert lim.status() == ("ok", "")  # nothing to judge before the start
    lim.declare(1.8, 0)
    lim.run_started()
    for current_a in (0.0, 0.9, 1.8, 1.8, 0.3):  # up to the limit itself
        assert lim.measured(current_a) is False
    assert lim.status() == ("ok", "")
    summary = lim.summary()
    assert summary == {
        "driver_current_limit_a": 1.8, "current_limit_a": 1.8, "current_limit_topic": TOPIC,
        "current_limit_declarations": 1, "over_limit_currents": 0,
        "max_measured_current_a": 1.8}


def test_no_declaration_by_the_start_is_warn_naming_the_topic_and_summary_null() -> None:
    lim = limit()
    lim.run_started()
    assert lim.status() == (
        "warn", "no current limit declared on /drv/current_limit; assuming 2 A")
    summary = lim.summary()
    assert math.isnan(summary["driver_current_limit_a"])  # type: ignore[arg-type]
    assert summary["current_limit_a"] == 2.0  # the model's, assumed
    # NaN is null in the summary JSON (strict JSON, parsed by a parser refusing NaN)
    parsed = json.loads(strict_json(summary), parse_constant=pytest.fail)
    assert parsed["driver_current_limit_a"] is None
    assert parsed["max_measured_current_a"] is None  # no current measured yet


def test_a_late_declaration_stays_warn_and_names_the_step() -> None:
    lim = limit()
    lim.run_started()
    lim.measured(1.9)  # within the model's 2 A assumed until now: not counted
    lim.declare(1.5, 120)
    assert lim.summary()["driver_current_limit_a"] == 1.5
    assert lim.status() == (
        "warn", "current limit 1.5 A declared on /drv/current_limit only at step 120, "
                "after the start; 2 A assumed before")


def test_measured_currents_above_the_declared_limit_are_counted_error() -> None:
    lim = limit()
    lim.declare(1.8, 0)
    lim.run_started()
    # only the first one is to be reported at once; every one is counted
    assert [lim.measured(a) for a in (1.0, 1.85, 1.8, 1.9, 1.81)] == [
        False, True, False, False, False]
    assert lim.over_limit_currents == 3
    assert lim.status() == (
        "error", "coil_driver above its declared current limit 1.8 A: 3 measured current(s) "
                 "on /drv/current above it (max 1.9 A)")
    assert lim.summary()["max_measured_current_a"] == 1.9


def test_the_tolerance_absorbs_rounding_only() -> None:
    lim = limit()
    lim.declare(1.8, 0)
    assert lim.measured(1.8 + 0.5 * OVER_LIMIT_TOLERANCE_A) is False
    assert lim.measured(1.8 + 1e-6) is True  # a microampere over: counted


def test_without_a_declaration_currents_are_held_to_the_model_limit() -> None:
    lim = limit()
    lim.run_started()
    assert lim.measured(2.5) is True
    level, message = lim.status()
    assert level == "error"
    assert message == (
        "coil_driver above the model's (none declared on /drv/current_limit) current limit "
        "2 A: 1 measured current(s) on /drv/current above it (max 2.5 A); "
        "no current limit declared on /drv/current_limit; assuming 2 A")


def test_a_limit_above_the_model_coil_is_warn() -> None:
    lim = limit()
    lim.declare(2.5, 0)
    lim.run_started()
    assert lim.measured(2.2) is False  # within what the driver declared
    assert lim.status() == (
        "warn", "declared current limit 2.5 A on /drv/current_limit is above the model "
                "coil's 2 A; the plant applies at most 2 A")


def test_a_restarted_driver_declares_again_the_latest_wins() -> None:
    lim = limit()
    lim.declare(1.8, 0)
    lim.run_started()
    lim.declare(1.2, 500)  # a restarted driver, another amplifier setting
    assert lim.declarations == 2
    assert lim.measured(1.5) is True
    assert lim.status()[0] == "error"
    # declared at the start, so no "late" warning
    assert "after the start" not in lim.status()[1]


def test_the_model_limit_must_be_a_positive_finite_current() -> None:
    for bad in (0.0, -1.0, math.nan, math.inf):
        with pytest.raises(ValueError, match="model_limit_a="):
            DeclaredLimit(bad, TOPIC, CURRENT)


def test_merge_status_takes_the_worst_level_and_joins_the_messages() -> None:
    assert merge_status() == ("ok", "")
    assert merge_status(("ok", ""), ("ok", "")) == ("ok", "")
    assert merge_status(("ok", ""), ("warn", "b")) == ("warn", "b")
    assert merge_status(("warn", "a"), ("ok", "")) == ("warn", "a")
    assert merge_status(("error", "a"), ("warn", "b")) == ("error", "a; b")
    assert merge_status(("warn", "a"), ("error", "b")) == ("error", "a; b")
