"""The cases of a study: grid, list or Latin hypercube, each a full set of run parameters.

Every :class:`Case` holds a value for every parameter of
:data:`~mreseat_study.schema.PARAMETERS` (the study's fixed values and defaults fill what the
axes leave open), the options of its controller, and ``case_id``: the SHA-256 (first 16 hex
digits) of the canonical JSON of all of that plus the SHA-256 of every file it names. The id
identifies a result whatever the case's position in the study: ``--resume`` keeps the rows
whose id is already in the table, and the same inputs give the same id on any machine.
"""

from __future__ import annotations

import hashlib
import itertools
import json
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path

from scipy.stats import qmc

from mreseat_study.schema import PARAMETERS, Study

__all__ = ["Case", "generate_cases"]

FILE_PARAMETERS = ("floor_csv", "occupant_file", "isolator_file")


@lru_cache(maxsize=256)
def file_sha256(path: str) -> str:
    """SHA-256 of a file's bytes (cached per path for one study)."""
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()


@dataclass(frozen=True)
class Case:
    """One run of a study."""

    index: int
    """Position in the study (the table's order)."""
    values: dict[str, object]
    """Every parameter of :data:`~mreseat_study.schema.PARAMETERS`."""
    controller_options: dict[str, object]
    """Options the controller is made with (besides the per-case excitation/config/plant)."""
    case_id: str
    """Hash of the inputs (see the module docstring)."""
    input_sha256: str
    """The full SHA-256 the id is cut from."""


def _canonical(values: dict[str, object], options: dict[str, object]) -> str:
    files = {name: file_sha256(str(values[name])) for name in FILE_PARAMETERS
             if values.get(name) is not None}
    option_files = {k: file_sha256(str(v)) for k, v in options.items()
                    if isinstance(v, str) and Path(v).is_file()}
    return json.dumps({"values": values, "options": options, "files": files,
                       "option_files": option_files}, sort_keys=True, default=repr)


def _full(study: Study, varying: dict[str, object]) -> dict[str, object]:
    values = {name: spec.default for name, spec in PARAMETERS.items()}
    values.update(study.fixed)
    values.update(varying)
    return values


def _grid(axes: dict[str, list[object]]) -> list[dict[str, object]]:
    names = list(axes)
    return [dict(zip(names, combo, strict=True))
            for combo in itertools.product(*(axes[n] for n in names))]


def _lhs_points(study: Study) -> list[dict[str, object]]:
    names = list(study.lhs_box)
    sampler = qmc.LatinHypercube(d=len(names), rng=study.lhs_seed)
    unit = sampler.random(study.lhs_n)
    lows = [study.lhs_box[n][0] for n in names]
    highs = [study.lhs_box[n][1] for n in names]
    points = qmc.scale(unit, lows, highs)
    return [{n: float(p[i]) for i, n in enumerate(names)} for p in points]


def generate_cases(study: Study) -> list[Case]:
    """The study's cases in table order (see :mod:`mreseat_study.schema` for the sampling)."""
    if study.sampling == "list":
        varying = [dict(c) for c in study.cases]
    elif study.sampling == "lhs":
        varying = [{**point, **combo} for point in _lhs_points(study)
                   for combo in _grid(study.axes)]
    else:
        varying = _grid(study.axes)
    cases = []
    for index, entry in enumerate(varying):
        values = _full(study, entry)
        options = dict(study.controller_options.get(str(values["controller"]), {}))
        digest = hashlib.sha256(_canonical(values, options).encode()).hexdigest()
        cases.append(Case(index=index, values=values, controller_options=options,
                          case_id=digest[:16], input_sha256=digest))
    return cases
