"""Every ``--json`` document and summary file is strict JSON: non-finite numbers are null."""

from __future__ import annotations

import json
import math

import pytest

from mreseat.cli import main
from mreseat_core.strict_json import strict_json


def _strict_loads(text: str) -> object:
    def refuse(constant: str) -> float:
        msg = f"non-standard JSON constant {constant}"
        raise ValueError(msg)

    return json.loads(text, parse_constant=refuse)


def test_non_finite_numbers_become_null_at_any_depth() -> None:
    document = {"a": math.nan, "b": [1.0, math.inf, (-math.inf, 2)], "c": {"d": math.nan},
                3: "key made a string"}
    assert _strict_loads(strict_json(document, indent=2)) == {
        "a": None, "b": [1.0, None, [None, 2]], "c": {"d": None}, "3": "key made a string"}
    with pytest.raises(ValueError, match="NaN"):  # the reference parser refuses plain dumps
        _strict_loads(json.dumps({"a": math.nan}))


def test_simulate_json_is_one_strict_document(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["simulate", "--excitation", "bump", "--duration", "2", "--controller",
                 "passive", "--json"]) == 0
    doc = _strict_loads(capsys.readouterr().out)
    assert isinstance(doc, dict)
    assert doc["engine"] == "constant"
