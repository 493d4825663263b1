"""The study file (YAML, schema ``mreseat-study`` version 1): axes, sampling, settings.

A study declares its **parameters** (every input of one run, :data:`PARAMETERS`) either as
fixed values (``fixed:``) or as axes (``axes:``, a list of values each), and how cases are
drawn from the axes (``sampling:``):

``grid``
    every combination of the axes' values;
``list``
    the cases of ``cases:`` (each a mapping of parameter: value), on top of ``fixed:``;
``lhs``
    ``lhs.n`` points of a Latin hypercube over the box ``lhs.box`` (parameter: [low, high],
    continuous parameters only; ``scipy.stats.qmc.LatinHypercube`` seeded with
    ``lhs.seed``), each crossed with the grid of ``axes:`` (so every controller sees the same
    points).

``controller_options:`` maps a controller name to the options it is made with (those its
factory in :mod:`mreseat_control.registry` accepts). ``baseline: true`` (default) adds
``passive`` (0 A) to a ``controller`` axis that lacks it, so that every case has its passive
reference. The loader checks everything before anything runs: unknown keys and values,
numbers out of range, controllers not in the registry, options a controller does not take,
and files that do not exist or do not load (occupant and isolator YAML, floor CSV, PSO-FNN
parameter files). Every error is a :class:`~mreseat_core.errors.ConfigError` naming the
file, the key and what is allowed.
"""

from __future__ import annotations

import hashlib
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Literal

import yaml

from mreseat_control.registry import CONTROLLERS, controller_names, controller_options
from mreseat_core.errors import ConfigError, MreseatError
from mreseat_plant.excitation.profiles import EXCITATION_NAMES

__all__ = [
    "CONTINUOUS",
    "FORMATS",
    "PARAMETERS",
    "STUDY_SCHEMA",
    "Parameter",
    "Study",
    "load_study",
    "parse_study",
]

STUDY_SCHEMA = "mreseat-study"
STUDY_SCHEMA_VERSION = 1
SAMPLINGS = ("grid", "list", "lhs")
FORMATS = ("parquet", "csv")
"""Formats of the results table (``mreseat sweep --format``)."""
EXCITATIONS = (*EXCITATION_NAMES, "csv")
"""The built-in profiles, and ``csv``: the floor record of ``floor_csv``."""

Kind = Literal["float", "int", "choice", "file", "str"]


@dataclass(frozen=True, slots=True)
class Parameter:
    """One input of a run: its kind, default, allowed range or values, and meaning."""

    kind: Kind
    default: object
    help: str
    low: float | None = None
    high: float | None = None
    choices: tuple[str, ...] = ()


PARAMETERS: dict[str, Parameter] = {
    "controller": Parameter("choice", "passive", "a registered controller (any name of "
                            "mreseat_control.registry; 'all' in an axis: every one)"),
    "excitation": Parameter("choice", "bell412-noise", "floor excitation", choices=EXCITATIONS),
    "seed": Parameter("int", 0, "seed of the noise", low=0, high=2**32 - 1),
    "rotor_speed_scale": Parameter("float", 1.0, "Bell-412 rotor speed / nominal (every "
                                   "harmonic frequency of Table 5.1 scaled)", 0.5, 2.0),
    "amplitude_scale": Parameter("float", 1.0, "scale of the harmonics' amplitudes (of the bump "
                                 "height, of the sweep amplitude)", 0.0, 20.0),
    "noise_rms_m_s2": Parameter("float", 0.223, "rms of the random floor acceleration [m/s^2]",
                                1e-6, 20.0),
    "floor_csv": Parameter("file", None, "CSV floor record (time_s, accel) for excitation csv"),
    "occupant_file": Parameter("file", None, "occupant YAML (HumanParameters); default "
                               "Table 2.1"),
    "occupant_mass_kg": Parameter("float", None, "total mass of the 4-DOF occupant model [kg]; "
                                  "the occupant's four masses scaled by mass / its own mass, "
                                  "stiffness and damping kept (HumanParameters.scaled_to_mass)",
                                  10.0, 300.0),
    "isolator_file": Parameter("file", None, "isolator YAML (mreseat-isolator); default the "
                               "packaged thesis design"),
    "parallel_stiffness_n_per_m": Parameter("float", None, "k_s1 [N/m] (Table 4.4)", 0.0, 1e7),
    "series_stiffness_n_per_m": Parameter("float", None, "k_s2 [N/m] (Table 4.4)", 1.0, 1e8),
    "seat_mass_kg": Parameter("float", None, "seat mass ms [kg]", 0.1, 200.0),
    "duration_s": Parameter("float", 10.0, "record length [s]", 1.1, 36_000.0),
    "fs_hz": Parameter("float", 1000.0, "sample rate = plant step rate [Hz]", 500.0, 20_000.0),
    "discretisation": Parameter("choice", "foh", "plant discretisation",
                                choices=("foh", "zoh", "euler")),
    "discard_s": Parameter("float", 0.0, "start of the record left out of every metric [s]",
                           0.0, 3600.0),
}
"""Every input of one run (the columns of the results table that hold the axes)."""

CONTINUOUS = tuple(name for name, p in PARAMETERS.items() if p.kind == "float")
"""Parameters a Latin-hypercube box may span."""

TOP_KEYS = ("schema", "schema_version", "name", "description", "sampling", "fixed", "axes",
            "cases", "lhs", "controller_options", "baseline", "report")


@dataclass(frozen=True)
class Study:
    """A validated study file (see the module docstring)."""

    name: str
    path: Path | None
    sampling: str
    fixed: dict[str, object]
    axes: dict[str, list[object]]
    cases: list[dict[str, object]]
    lhs_n: int
    lhs_seed: int
    lhs_box: dict[str, tuple[float, float]]
    controller_options: dict[str, dict[str, object]]
    report: dict[str, object] = field(default_factory=dict)
    description: str = ""
    source_sha256: str = ""
    """SHA-256 of the study file's bytes (the results' provenance)."""

    def axis_names(self) -> list[str]:
        """Parameters that vary over the study (axes, list keys, the LHS box)."""
        names = list(self.axes)
        for case in self.cases:
            names.extend(k for k in case if k not in names)
        names.extend(k for k in self.lhs_box if k not in names)
        return names


def _where(path: Path | None) -> str:
    return f"study {str(path)!r}" if path is not None else "study"


def _fail(path: Path | None, key: str, problem: str) -> ConfigError:
    return ConfigError(f"{_where(path)}: {key}: {problem}")


def _resolve_file(value: object, key: str, path: Path | None) -> str:
    if not isinstance(value, str) or not value:
        raise _fail(path, key, f"{value!r} is not a file path; expected a string")
    file = Path(value).expanduser()
    if not file.is_absolute() and path is not None:
        file = path.parent / file
    if not file.is_file():
        raise _fail(path, key, f"file {str(file)!r} does not exist")
    return str(file.resolve())


def check_value(name: str, value: object, path: Path | None, key: str) -> object:
    """``value`` of parameter ``name`` checked (files resolved to absolute paths)."""
    spec = PARAMETERS[name]
    if value is None and spec.default is None and spec.kind in ("file", "float"):
        return None
    if spec.kind == "float":
        if isinstance(value, bool) or not isinstance(value, int | float) or not math.isfinite(
                value):
            raise _fail(path, key, f"{value!r} is not a number; expected {spec.help}")
        number = float(value)
        low, high = spec.low or 0.0, spec.high or 0.0
        if not low <= number <= high:
            raise _fail(path, key, f"{value!r} is out of range; expected {low:g} to "
                        f"{high:g} ({spec.help})")
        return number
    if spec.kind == "int":
        if isinstance(value, bool) or not isinstance(value, int):
            raise _fail(path, key, f"{value!r} is not an integer; expected {spec.help}")
        low, high = spec.low or 0.0, spec.high or 0.0
        if not low <= value <= high:
            raise _fail(path, key, f"{value!r} is out of range; expected {low:g} to {high:g}")
        return int(value)
    if spec.kind == "file":
        return _resolve_file(value, key, path)
    allowed = controller_names() if name == "controller" else spec.choices
    if value not in allowed:
        raise _fail(path, key, f"{value!r} is unknown; expected one of {list(allowed)}")
    return value


def _mapping(data: object, key: str, path: Path | None) -> dict[str, object]:
    if data is None:
        return {}
    if not isinstance(data, dict) or not all(isinstance(k, str) for k in data):
        raise _fail(path, key, f"{data!r} is not a mapping; expected key: value entries")
    return dict(data)


def _parameter_name(name: str, key: str, path: Path | None) -> str:
    if name not in PARAMETERS:
        raise _fail(path, key, f"{name!r} is not a study parameter; expected one of "
                    f"{sorted(PARAMETERS)}")
    return name


def _check_options(options: dict[str, dict[str, object]], path: Path | None) -> None:
    """Each controller's options exist in its factory; files exist and load."""
    for name, opts in options.items():
        key = f"controller_options.{name}"
        if name not in CONTROLLERS:
            raise _fail(path, key, f"controller {name!r} is unknown; expected one of "
                        f"{list(controller_names())}")
        accepted = controller_options(name)
        for option, value in opts.items():
            if option not in accepted or option in ("excitation", "config", "plant"):
                settable = [o for o in accepted if o not in ("excitation", "config", "plant")]
                raise _fail(path, f"{key}.{option}", f"controller {name!r} takes no option "
                            f"{option!r}; expected one of {settable}")
            if option.endswith("_path") or option.endswith("_file"):
                opts[option] = _resolve_file(value, f"{key}.{option}", path)


def _try_build_options(options: dict[str, dict[str, object]], path: Path | None,
                       used: set[str]) -> None:
    """Controllers that only load files (no tuning) are built once, so a bad file fails now."""
    from mreseat_control.registry import make_controller

    for name in sorted(used):
        opts = options.get(name, {})
        accepted = controller_options(name)
        if "excitation" in accepted or not opts:
            continue  # tuned per case (costly); their options were checked by name
        try:
            make_controller(name, **opts)
        except (MreseatError, OSError, ValueError) as err:
            raise _fail(path, f"controller_options.{name}", str(err)) from err


def _check_files(values: dict[str, object], path: Path | None, key: str) -> None:
    """Occupant and isolator files load; a CSV floor record reads (before anything runs)."""
    from mreseat_iso2631.sources import read_csv_signal
    from mreseat_plant.models.human import HumanParameters
    from mreseat_plant.mre.isolator import load_isolator_file

    loaders = {"occupant_file": HumanParameters.from_yaml,
               "isolator_file": load_isolator_file,
               "floor_csv": read_csv_signal}
    for name, loader in loaders.items():
        file = values.get(name)
        if isinstance(file, str):
            try:
                loader(file)
            except MreseatError as err:
                where = key if key.endswith("]") else f"{key}.{name}"
                raise _fail(path, where, str(err)) from err


def parse_study(data: object, path: Path | None = None, source: bytes = b"") -> Study:
    """Validate a parsed study document (see the module docstring).

    Raises
    ------
    ConfigError
        Naming the key and what is allowed.
    """
    top = _mapping(data, "the document", path)
    unknown = sorted(set(top) - set(TOP_KEYS))
    if unknown:
        raise _fail(path, unknown[0], f"unknown key; expected one of {list(TOP_KEYS)}")
    if top.get("schema") != STUDY_SCHEMA:
        raise _fail(path, "schema", f"{top.get('schema')!r}; expected {STUDY_SCHEMA!r}")
    if top.get("schema_version") != STUDY_SCHEMA_VERSION:
        raise _fail(path, "schema_version", f"{top.get('schema_version')!r} is not supported; "
                    f"expected {STUDY_SCHEMA_VERSION}")
    sampling = top.get("sampling", "grid")
    if sampling not in SAMPLINGS:
        raise _fail(path, "sampling", f"{sampling!r} is unknown; expected one of "
                    f"{list(SAMPLINGS)}")
    fixed = {}
    for name, value in _mapping(top.get("fixed"), "fixed", path).items():
        fixed[_parameter_name(name, f"fixed.{name}", path)] = check_value(
            name, value, path, f"fixed.{name}")
    axes: dict[str, list[object]] = {}
    for name, values in _mapping(top.get("axes"), "axes", path).items():
        key = f"axes.{name}"
        _parameter_name(name, key, path)
        if name == "controller" and values == "all":
            values = list(controller_names())
        if not isinstance(values, list) or not values:
            raise _fail(path, key, f"{values!r} is not a non-empty list of values")
        if name in fixed:
            raise _fail(path, key, "is both fixed and an axis; expected one of the two")
        checked = [check_value(name, v, path, f"{key}[{i}]") for i, v in enumerate(values)]
        if len(set(map(repr, checked))) != len(checked):
            raise _fail(path, key, f"{values!r} repeats a value; expected distinct values")
        axes[name] = checked
    if top.get("baseline", True) is True and "controller" in axes and (
            "passive" not in axes["controller"]):
        axes["controller"] = ["passive", *axes["controller"]]
    cases: list[dict[str, object]] = []
    raw_cases = top.get("cases")
    if sampling == "list":
        if not isinstance(raw_cases, list) or not raw_cases:
            raise _fail(path, "cases", "sampling 'list' needs a non-empty list of cases")
        for i, raw in enumerate(raw_cases):
            case = {}
            for name, value in _mapping(raw, f"cases[{i}]", path).items():
                key = f"cases[{i}].{name}"
                case[_parameter_name(name, key, path)] = check_value(name, value, path, key)
            cases.append(case)
    elif raw_cases is not None:
        raise _fail(path, "cases", f"only sampling 'list' takes cases; sampling is {sampling!r}")
    lhs = _mapping(top.get("lhs"), "lhs", path)
    box: dict[str, tuple[float, float]] = {}
    n_lhs, seed_lhs = 0, 0
    if sampling == "lhs":
        bad = sorted(set(lhs) - {"n", "seed", "box"})
        if bad:
            raise _fail(path, f"lhs.{bad[0]}", "unknown key; expected n, seed, box")
        raw_n, raw_seed = lhs.get("n"), lhs.get("seed", 0)
        if isinstance(raw_n, bool) or not isinstance(raw_n, int) or raw_n < 1:
            raise _fail(path, "lhs.n", f"{raw_n!r}; expected an integer >= 1 (points)")
        if isinstance(raw_seed, bool) or not isinstance(raw_seed, int) or raw_seed < 0:
            raise _fail(path, "lhs.seed", f"{raw_seed!r}; expected an integer >= 0")
        n_lhs, seed_lhs = raw_n, raw_seed
        for name, bounds in _mapping(lhs.get("box"), "lhs.box", path).items():
            key = f"lhs.box.{name}"
            if name not in CONTINUOUS:
                raise _fail(path, key, f"{name!r} cannot span a box; expected one of "
                            f"{list(CONTINUOUS)}")
            if name in axes or name in fixed:
                raise _fail(path, key, "is also fixed or an axis; expected one of the two")
            if not isinstance(bounds, list) or len(bounds) != 2:
                raise _fail(path, key, f"{bounds!r}; expected [low, high]")
            lo = check_value(name, bounds[0], path, f"{key}[0]")
            hi = check_value(name, bounds[1], path, f"{key}[1]")
            if not (isinstance(lo, float) and isinstance(hi, float) and lo < hi):
                raise _fail(path, key, f"{bounds!r}; expected low < high")
            box[name] = (lo, hi)
        if not box:
            raise _fail(path, "lhs.box", "sampling 'lhs' needs at least one parameter range")
    elif lhs:
        raise _fail(path, "lhs", f"only sampling 'lhs' takes lhs; sampling is {sampling!r}")
    options_raw = _mapping(top.get("controller_options"), "controller_options", path)
    options = {name: _mapping(v, f"controller_options.{name}", path)
               for name, v in options_raw.items()}
    _check_options(options, path)
    used = {str(c) for c in axes.get("controller", [])}
    used |= {str(c["controller"]) for c in cases if "controller" in c}
    used.add(str(fixed.get("controller", PARAMETERS["controller"].default)))
    _try_build_options(options, path, used)
    _check_files(fixed, path, "fixed")
    for name in ("occupant_file", "isolator_file", "floor_csv"):
        for i, value in enumerate(axes.get(name, [])):
            _check_files({name: value}, path, f"axes.{name}[{i}]")
    for i, case in enumerate(cases):
        _check_files(case, path, f"cases[{i}]")
    excitations = set(axes.get("excitation", [])) | {c.get("excitation") for c in cases}
    excitations.add(fixed.get("excitation", PARAMETERS["excitation"].default))
    has_csv = "floor_csv" in fixed or "floor_csv" in axes or any("floor_csv" in c for c in cases)
    if "csv" in excitations and not has_csv:
        raise _fail(path, "excitation", "'csv' needs a floor_csv file (fixed, axis or case)")
    study_name = str(top.get("name", path.stem if path is not None else "study"))
    report = _mapping(top.get("report"), "report", path)
    for key in ("heatmap",):
        axes_pair = report.get(key)
        if axes_pair is not None and (not isinstance(axes_pair, list) or len(axes_pair) != 2
                                      or any(a not in PARAMETERS for a in axes_pair)):
            raise _fail(path, f"report.{key}", f"{axes_pair!r}; expected two parameter names")
    return Study(name=study_name, path=path, sampling=str(sampling), fixed=fixed, axes=axes,
                 cases=cases, lhs_n=int(n_lhs or 0), lhs_seed=int(seed_lhs or 0), lhs_box=box,
                 controller_options=options, report=report,
                 description=str(top.get("description", "")),
                 source_sha256=hashlib.sha256(source).hexdigest())


def load_study(path: str | Path) -> Study:
    """Read and validate a study YAML file (see :func:`parse_study`)."""
    file = Path(path)
    try:
        source = file.read_bytes()
        data = yaml.safe_load(source.decode("utf-8"))
    except OSError as err:
        msg = f"cannot read study {str(file)!r}: {err.strerror}"
        raise ConfigError(msg) from err
    except (yaml.YAMLError, UnicodeDecodeError) as err:
        msg = f"study {str(file)!r} is not valid YAML: {err}"
        raise ConfigError(msg) from err
    return parse_study(data, file.resolve(), source)

