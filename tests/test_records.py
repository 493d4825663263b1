"""positional_constructor: the same objects as the dataclass's own __init__, or the class."""

from __future__ import annotations

import dataclasses

import pytest

from mreseat_core.interfaces import Measurement, measurement_factory
from mreseat_core.records import positional_constructor
from mreseat_plant.excitation import make_excitation
from mreseat_plant.simulation import PlantStepper
from mreseat_plant.simulation.stepper import StepOutputs


def test_measurement_constructor_equals_dataclass() -> None:
    values = (0.1, 1.0, -2.0, 3.5, 0.25, -0.5, 0.75, 1e-3, 2.0)
    made = positional_constructor(Measurement)(*values)
    assert type(made) is Measurement
    assert made == Measurement(*values)
    with pytest.raises(dataclasses.FrozenInstanceError):
        made.time_s = 1.0  # type: ignore[misc]
    with pytest.raises(TypeError):
        positional_constructor(Measurement)(*values[:-1])


@dataclasses.dataclass(frozen=True, slots=True)
class _Frozen:
    number: float
    items: tuple[int, ...]
    label: str = "default"
    extra: list[int] = dataclasses.field(default_factory=list)


@dataclasses.dataclass(slots=True)
class _Mutable:
    number: float
    mapping: dict[str, int]


@dataclasses.dataclass(frozen=True, slots=True)
class _Empty:
    pass


def _values(cls: type) -> tuple[object, ...]:
    """One distinct object per field (identity shows which field each value went to)."""
    samples: dict[type, tuple[object, ...]] = {
        Measurement: (0.1, 1.0, -2.0, 3.5, 0.25, -0.5, 0.75, 1e-3, 2.0),
        _Frozen: (2.5, (1, 2), "given", [3]),
        _Mutable: (-1.0, {"a": 1}),
        _Empty: (),
    }
    return samples.get(cls) or tuple(object() for _ in dataclasses.fields(cls))


@pytest.mark.parametrize(("cls", "frozen"),
                         [(Measurement, True), (StepOutputs, True), (_Frozen, True),
                          (_Mutable, False), (_Empty, True)])
def test_constructor_equals_the_dataclass_init(cls: type, frozen: bool) -> None:
    """make(*v) is what the dataclass's own generated __init__ makes of the same values."""
    values = _values(cls)
    reference = object.__new__(cls)
    cls.__init__(reference, *values)
    made = positional_constructor(cls)(*values)
    assert positional_constructor(cls) is not cls
    assert type(made) is cls
    assert made == reference
    for field, value in zip(dataclasses.fields(cls), values, strict=True):
        assert getattr(made, field.name) is getattr(reference, field.name) is value
    params = dataclasses.fields(cls)
    if params and frozen:
        with pytest.raises(dataclasses.FrozenInstanceError):
            setattr(made, params[0].name, 0.0)
    elif params:
        setattr(made, params[0].name, 0.0)
        assert getattr(made, params[0].name) == 0.0
    with pytest.raises(TypeError):
        positional_constructor(cls)(*values, 0.0)
    if values:
        with pytest.raises(TypeError):
            positional_constructor(cls)(*values[:-1])
        with pytest.raises(TypeError):  # positional only: no keyword form
            positional_constructor(cls)(*values[:-1], **{params[-1].name: values[-1]})


def test_constructor_generated_once_per_class() -> None:
    assert positional_constructor(Measurement) is positional_constructor(Measurement)
    assert measurement_factory() is measurement_factory()
    assert positional_constructor(_Frozen) is not positional_constructor(Measurement)
    assert positional_constructor(int) is int


def test_step_outputs_fields_mean_what_they_name() -> None:
    """The stepper builds StepOutputs positionally: every field holds its own quantity."""
    exc = make_excitation("bell412", 0.02, 1000.0)
    stepper = PlantStepper()
    for k in range(6):
        out = stepper.step(exc.sample(k), 1.25)
    sample, lv = exc.sample(5), stepper.level
    names = out.dof_names
    head, seat, conn = names.index("head"), names.index("seat"), names.index("connector")
    assert type(out) is StepOutputs
    assert out.time_s == sample.time_s
    assert out.floor == sample
    assert len(out.displacement_m) == len(out.velocity_m_per_s) == len(out.accel_m_per_s2) == 6
    assert out.head_accel_m_per_s2 == pytest.approx(out.accel_m_per_s2[head], rel=1e-12)
    assert out.seat_accel_m_per_s2 == pytest.approx(out.accel_m_per_s2[seat], rel=1e-12)
    assert out.relative_velocity_m_per_s == (out.velocity_m_per_s[seat]
                                             - sample.velocity_m_per_s)
    assert out.mre_deflection_m == out.displacement_m[conn] - sample.displacement_m
    assert out.mre_strain == abs(out.mre_deflection_m) / 0.025
    force = (lv.stiffness_n_per_m * (sample.displacement_m - out.displacement_m[conn])
             + lv.damping_n_s_per_m * (sample.velocity_m_per_s - out.velocity_m_per_s[conn]))
    assert out.mre_force_n == pytest.approx(force, rel=1e-12)
    assert out.command_current_a == out.coil_current_a == 1.25  # ideal coil
    assert out.mre_freq_hz == 10.0
    rebuilt = StepOutputs(**{f.name: getattr(out, f.name) for f in dataclasses.fields(out)})
    assert out == rebuilt


def test_classes_it_cannot_reproduce_are_returned() -> None:
    @dataclasses.dataclass(frozen=True, slots=True)
    class Checked:
        value: float

        def __post_init__(self) -> None:
            if self.value < 0:
                raise ValueError(self.value)

    @dataclasses.dataclass(frozen=True)
    class NoSlots:
        value: float

    @dataclasses.dataclass(slots=True)
    class NotInit:
        value: float
        derived: float = dataclasses.field(init=False, default=0.0)

    @dataclasses.dataclass(frozen=True, slots=True, kw_only=True)
    class KeywordOnly:
        value: float

    @dataclasses.dataclass(frozen=True, slots=True)
    class WithInitVar:
        value: float
        scale: dataclasses.InitVar[float]

    @dataclasses.dataclass(frozen=True, slots=True, init=False)
    class OwnInit:
        value: float

        def __init__(self, value: float) -> None:
            object.__setattr__(self, "value", 2.0 * value)

    @dataclasses.dataclass(slots=True)
    class OwnSetattr:
        value: float

        def __setattr__(self, name: str, value: object) -> None:
            object.__setattr__(self, name, value)

    @dataclasses.dataclass(frozen=True, slots=True)
    class OwnNew:
        value: float

        def __new__(cls, *args: object) -> OwnNew:
            return object.__new__(cls)

    @dataclasses.dataclass(frozen=True, slots=True)
    class Derived(_Frozen):
        more: float = 0.0

    for cls in (Checked, NoSlots, NotInit, KeywordOnly, WithInitVar, OwnInit, OwnSetattr,
                OwnNew, Derived, int):
        assert positional_constructor(cls) is cls
