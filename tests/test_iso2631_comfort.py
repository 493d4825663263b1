"""Comfort reactions of thesis Table 3.1 (ISO 2631-1:1997 C.2.3), overlaps reported in full."""

from __future__ import annotations

import math

import pytest

from mreseat_core.errors import ParameterError
from mreseat_iso2631 import comfort_label, comfort_reactions


@pytest.mark.parametrize(("aw", "expected"), [
    # values and labels of thesis Table 3.1
    (0.0, ("not uncomfortable",)),
    (0.3149, ("not uncomfortable",)),
    (0.315, ("a little uncomfortable",)),
    (0.45, ("a little uncomfortable",)),
    (0.5, ("a little uncomfortable", "fairly uncomfortable")),
    (0.63, ("a little uncomfortable", "fairly uncomfortable")),
    (0.7, ("fairly uncomfortable",)),
    (0.9, ("fairly uncomfortable", "uncomfortable")),
    (1.1, ("uncomfortable",)),
    (1.4, ("uncomfortable", "very uncomfortable")),
    (1.8, ("very uncomfortable",)),
    (2.0, ("very uncomfortable",)),
    (2.2, ("very uncomfortable", "extremely uncomfortable")),
    (2.6, ("extremely uncomfortable",)),
    (30.0, ("extremely uncomfortable",)),
])
def test_table_3_1(aw: float, expected: tuple[str, ...]) -> None:
    assert comfort_reactions(aw) == expected
    assert comfort_label(aw) == " / ".join(expected)


def test_every_value_has_a_reaction() -> None:
    """The table's ranges cover [0, inf) with no gap."""
    for i in range(0, 4000):
        assert comfort_reactions(i * 1e-3)


@pytest.mark.parametrize("bad", [-0.1, math.nan, math.inf])
def test_bad_value(bad: float) -> None:
    with pytest.raises(ParameterError, match=r"aw_m_s2=.* is out of range; expected a finite"):
        comfort_reactions(bad)
