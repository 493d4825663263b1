"""mreseat.runtime.discovery: LOCALHOST unless the network is asked for (issue 12)."""

from __future__ import annotations

import pytest

from mreseat.runtime.discovery import apply_discovery_default, require_discovery_range
from mreseat_core.errors import ParameterError


def test_unset_means_this_host_only() -> None:
    env: dict[str, str] = {}
    assert apply_discovery_default(env) == "localhost"
    assert env == {"ROS_AUTOMATIC_DISCOVERY_RANGE": "LOCALHOST"}  # ROS's default: SUBNET


@pytest.mark.parametrize("value", ["SUBNET", "subnet", "LOCALHOST", "OFF", "SYSTEM_DEFAULT"])
def test_an_explicit_environment_is_kept(value: str) -> None:
    env = {"ROS_AUTOMATIC_DISCOVERY_RANGE": value}
    assert apply_discovery_default(env) == value.lower()
    assert env == {"ROS_AUTOMATIC_DISCOVERY_RANGE": value}


def test_the_launch_option_wins_and_the_legacy_variable_counts() -> None:
    env = {"ROS_AUTOMATIC_DISCOVERY_RANGE": "LOCALHOST", "ROS_LOCALHOST_ONLY": "1"}
    assert apply_discovery_default(env, "subnet") == "subnet"
    assert env == {"ROS_AUTOMATIC_DISCOVERY_RANGE": "SUBNET"}
    legacy = {"ROS_LOCALHOST_ONLY": "1"}
    assert apply_discovery_default(legacy) == "localhost"
    assert legacy == {"ROS_LOCALHOST_ONLY": "1"}


def test_a_bad_value_is_an_error_not_the_subnet() -> None:
    with pytest.raises(ParameterError, match=r"discovery range 'lan' is invalid; expected one "
                                             r"of \['localhost', 'subnet'"):
        apply_discovery_default({"ROS_AUTOMATIC_DISCOVERY_RANGE": "lan"})
    with pytest.raises(ParameterError, match="'everywhere' is invalid"):
        require_discovery_range("everywhere")
