"""Fuzzing every parser of outside input (issue 12): bad input is a clear error, never a crash.

Hypothesis generates arbitrary bytes for the message parsers of the graph's wire path and
the bag readers, and arbitrary YAML documents (and text) for the occupant, isolator and
launch-file loaders. The contract under test: each either returns or raises the project's
own error for that input (``MessageError``, ``BagError``, ``ConfigError`` or
``ParameterError``, all ``MreseatError``) whose message is not empty; any other exception
(``TypeError``, ``struct.error``, ``RecursionError``, ...) is a defect. Examples are bounded
(``max_examples``) to keep the suite fast; the seed is Hypothesis's own, derandomized in CI.
"""

from __future__ import annotations

import math
import string
from pathlib import Path
from typing import Any

import pytest
import yaml

hypothesis = pytest.importorskip("hypothesis")
from hypothesis import HealthCheck, given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402

from mreseat_core.errors import BagError, ConfigError, MreseatError  # noqa: E402

FUZZ = settings(max_examples=150, deadline=None, derandomize=True,
                suppress_health_check=[HealthCheck.function_scoped_fixture,
                                       HealthCheck.too_slow])

# YAML-ish values: scalars of every kind, nested lists and mappings
_SCALARS = st.one_of(st.none(), st.booleans(), st.integers(-10**6, 10**6),
                     st.floats(allow_nan=True, allow_infinity=True),
                     st.text(string.printable, max_size=12))
_VALUES = st.recursive(_SCALARS, lambda inner: st.one_of(
    st.lists(inner, max_size=4),
    st.dictionaries(st.text(string.ascii_lowercase + "_", min_size=1, max_size=10), inner,
                    max_size=4)), max_leaves=12)


def _outcome(call: Any, *args: Any) -> tuple[Any, MreseatError | None]:
    """``(result, None)`` or ``(None, error)`` for the project's own error; any other
    exception propagates, and the test fails on it."""
    try:
        return call(*args), None
    except MreseatError as err:
        return None, err


def _finite_fields(record: Any) -> bool:
    """Every numeric field of a dataclass instance is finite."""
    import dataclasses
    import math

    return all(math.isfinite(v) for f in dataclasses.fields(record)
               if isinstance(v := getattr(record, f.name), float))


def _cdr(body: bytes) -> bytes:
    """``body`` behind a little-endian CDR header, the usual start of a DDS sample."""
    return b"\x00\x01\x00\x00" + body


pytest.importorskip("rclpy")


@FUZZ
@given(st.one_of(st.binary(max_size=300), st.binary(max_size=300).map(_cdr)))
def test_message_parsers_take_any_bytes(data: bytes) -> None:
    from mreseat_core.errors import MessageError
    from mreseat_msgs_py import wire

    for parse, valid in ((lambda b: wire.measurement_from_state_cdr(b, 1000.0), _finite_fields),
                         (wire.current_from_cdr, math.isfinite),
                         (wire.floor_message_from_cdr, lambda msg: len(msg) == 2)):
        result, err = _outcome(parse, data)
        if result is None:
            assert isinstance(err, MessageError), err
            assert str(err)
        else:  # parsed: usable values only (non-finite ones are MessageErrors)
            assert valid(result), result
    assert wire.is_end_of_run_cdr(data) is False  # random bytes are never the marker


@FUZZ
@given(st.integers(0, 251), st.binary(min_size=1, max_size=8))
def test_a_valid_state_with_bytes_overwritten_parses_or_is_a_message_error(
        at: int, patch: bytes) -> None:
    """Mutations of a real state: the fast path's layout checks and the general path."""
    from mreseat_core.errors import MessageError
    from mreseat_msgs_py import wire

    data = bytearray(wire.state_values_to_cdr(123, *([0.5] * 13)))
    data[4 + at:4 + at + len(patch)] = patch
    state, err = _outcome(wire.measurement_from_state_cdr, bytes(data[:256]), 1000.0)
    if state is None:
        assert isinstance(err, MessageError), err
        assert str(err)
    else:  # parsed: every value finite, the layout's stamp or a valid other stamp
        assert _finite_fields(state), state


def _occupant_fields() -> list[str]:
    import dataclasses

    from mreseat_plant.models.human import HumanParameters

    return [f.name for f in dataclasses.fields(HumanParameters)]


@FUZZ
@given(st.one_of(_VALUES, st.dictionaries(st.sampled_from(_occupant_fields()), _VALUES,
                                          max_size=4)))
def test_the_occupant_loader_takes_any_yaml(tmp_path_factory: Any, document: Any) -> None:
    from mreseat_plant.models.human import HumanParameters

    path = Path(tmp_path_factory.mktemp("occupant")) / "o.yaml"
    path.write_text(yaml.safe_dump(document))
    params, err = _outcome(HumanParameters.from_yaml, path)
    if params is None:  # a ConfigError naming the file, whatever was wrong
        assert isinstance(err, ConfigError), err
        assert "o.yaml" in str(err), err
    else:  # loaded: every parameter a finite positive number
        assert _finite_fields(params)
        assert all(v > 0 for v in params.to_dict().values()), params


@FUZZ
@given(st.text(max_size=200))
def test_the_occupant_loader_takes_any_text(tmp_path_factory: Any, text: str) -> None:
    from mreseat_plant.models.human import HumanParameters

    path = Path(tmp_path_factory.mktemp("occupant")) / "o.yaml"
    path.write_text(text)
    params, err = _outcome(HumanParameters.from_yaml, path)
    if params is None:  # a ConfigError naming the file, whatever was wrong
        assert isinstance(err, ConfigError), err
        assert "o.yaml" in str(err), err
    else:  # loaded: every parameter a finite positive number
        assert _finite_fields(params)
        assert all(v > 0 for v in params.to_dict().values()), params


@FUZZ
@given(_VALUES)
def test_the_isolator_loader_takes_any_yaml(tmp_path_factory: Any, document: Any) -> None:
    from mreseat_plant.mre.isolator import load_isolator_file

    path = Path(tmp_path_factory.mktemp("isolator")) / "i.yaml"
    document = {"schema": "mreseat-isolator", "schema_version": 1, "isolator": document,
                "springs": document} if isinstance(document, dict) else document
    path.write_text(yaml.safe_dump(document))
    loaded, err = _outcome(load_isolator_file, path)
    assert loaded is None  # a random document never holds every required field
    assert isinstance(err, ConfigError), err
    assert "i.yaml" in str(err), err


_ENTITY = st.dictionaries(
    st.sampled_from(["arg", "let", "node", "executable", "group", "include",
                     "push-ros-namespace", "other"]), _VALUES, min_size=1, max_size=1)


@FUZZ
@given(st.one_of(_VALUES, st.fixed_dictionaries({"launch": st.lists(_ENTITY, max_size=5)})))
def test_the_launch_file_loader_takes_any_yaml(tmp_path_factory: Any, document: Any) -> None:
    from mreseat.launcher.description import parse_launch_file

    folder = Path(tmp_path_factory.mktemp("launch"))
    path = folder / "x.launch.yaml"
    path.write_text(yaml.safe_dump(document))
    description, err = _outcome(parse_launch_file, path)
    if description is None:
        assert isinstance(err, ConfigError), err
        assert str(err)
    else:  # parsed: a sequence of actions (no random entity names a real node)
        assert isinstance(description.actions, tuple)


@FUZZ
@given(st.binary(max_size=600), st.booleans())
def test_the_bag_readers_take_any_file(tmp_path_factory: Any, data: bytes,
                                       with_magic: bool) -> None:
    from mreseat.bags import bag_info, read_recording

    folder = Path(tmp_path_factory.mktemp("bag"))
    (folder / "bag.mcap").write_bytes((b"\x89MCAP0\r\n" if with_magic else b"") + data)
    for target in (folder, folder / "bag.mcap"):
        for reader in (bag_info, read_recording):
            result, err = _outcome(reader, target)
            assert result is None  # random bytes are never a readable bag
            assert isinstance(err, BagError), err
            assert str(err)
