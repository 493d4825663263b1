"""Identify the eight parameters of Eqs 4-1/4-2 from rheometer data (thesis Eqs 4-3/4-4).

The thesis minimises ``J_G' = sum (G'_model - G'_exp)^2`` and ``J_G'' = sum (G''_model -
G''_exp)^2`` separately (Eqs 4-3/4-4). :func:`fit_material` does the same with
``scipy.optimize.least_squares`` and returns one-sigma parameter uncertainties from the
Jacobian at the optimum (``cov = s^2 (J^T J)^-1``, ``s^2`` = residual variance), so a
user with their own rheometer data can refit.

CSV format: a header with the columns ``b_t``, ``freq_hz``, ``storage_modulus_pa``,
``loss_modulus_pa`` (any order, extra columns ignored), one measured point per row.
"""

from __future__ import annotations

import csv
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.optimize import least_squares

from mreseat_core.errors import ConfigError, ParameterError
from mreseat_plant.mre.material import TABLE_4_1_STRAIN_15, MreMaterial

__all__ = ["CSV_COLUMNS", "MaterialFit", "fit_material", "fit_material_csv", "read_moduli_csv"]

CSV_COLUMNS = ("b_t", "freq_hz", "storage_modulus_pa", "loss_modulus_pa")


@dataclass(frozen=True, slots=True)
class MaterialFit:
    """Identified material with one-sigma uncertainties and the residual rms."""

    material: MreMaterial
    std_errors: dict[str, float]
    """One-sigma standard error of each of a1..a4, b1..b4 (same units as the parameter)."""
    rms_storage_pa: float
    rms_loss_pa: float
    n_points: int


def read_moduli_csv(path: str | Path) -> tuple[NDArray[np.float64], ...]:
    """Read ``(b_t, freq_hz, storage_modulus_pa, loss_modulus_pa)`` arrays from a CSV file.

    Raises
    ------
    ConfigError
        Unreadable file, missing columns, non-numeric or non-finite cells, negative
        moduli or flux densities, non-positive frequencies, or fewer than 5 rows.
    """
    p = Path(path)
    try:
        with p.open(newline="", encoding="utf-8") as handle:
            reader = csv.DictReader(handle)
            header = [h.strip() for h in (reader.fieldnames or [])]
            missing = [c for c in CSV_COLUMNS if c not in header]
            if missing:
                msg = f"{p}: missing column(s) {missing}; expected columns {list(CSV_COLUMNS)}"
                raise ConfigError(msg)
            rows = [{(k or "").strip(): v for k, v in row.items()} for row in reader]
    except OSError as err:
        msg = f"cannot read moduli CSV {p}: {err.strerror}"
        raise ConfigError(msg) from err
    columns: dict[str, list[float]] = {c: [] for c in CSV_COLUMNS}
    for line, row in enumerate(rows, start=2):
        for c in CSV_COLUMNS:
            cell = (row.get(c) or "").strip()
            try:
                value = float(cell)
            except ValueError:
                msg = f"{p}: line {line}, column {c}: {cell!r} is not a number"
                raise ConfigError(msg) from None
            if not math.isfinite(value):
                msg = f"{p}: line {line}, column {c}: {cell!r} is not finite"
                raise ConfigError(msg)
            if c == "freq_hz" and value <= 0:
                msg = f"{p}: line {line}: freq_hz={value!r} is out of range; expected > 0 Hz"
                raise ConfigError(msg)
            if c != "freq_hz" and value < 0:
                unit = "T" if c == "b_t" else "Pa"
                msg = f"{p}: line {line}: {c}={value!r} is negative; expected >= 0 {unit}"
                raise ConfigError(msg)
            columns[c].append(value)
    if len(rows) < 5:
        msg = f"{p}: {len(rows)} data rows; expected at least 5 to fit 4 parameters per modulus"
        raise ConfigError(msg)
    return tuple(np.asarray(columns[c]) for c in CSV_COLUMNS)


def _fit_one(
    b: NDArray[np.float64], f: NDArray[np.float64], g: NDArray[np.float64],
    start: tuple[float, float, float, float],
) -> tuple[NDArray[np.float64], NDArray[np.float64], float]:
    scale0 = start[0]

    def residual_pa(p: NDArray[np.float64]) -> NDArray[np.float64]:
        model: NDArray[np.float64] = (2.0 * p[0] * scale0 * f ** p[1]
                                      / (1.0 + np.exp(-p[2] * (b + p[3]))))
        return model - g

    p0 = np.array([1.0, start[1], start[2], start[3]])
    res = least_squares(residual_pa, p0, method="lm", x_scale="jac")
    dof = max(g.size - 4, 1)
    s2 = float(res.fun @ res.fun) / dof
    jac = np.asarray(res.jac, dtype=float)  # method="lm" gives a dense Jacobian
    try:
        cov = np.linalg.inv(jac.T @ jac) * s2
        std = np.sqrt(np.clip(np.diag(cov), 0.0, None))
    except np.linalg.LinAlgError:
        std = np.full(4, np.inf)
    params = res.x.copy()
    params[0] *= scale0
    std[0] *= scale0
    return params, std, math.sqrt(float(res.fun @ res.fun) / g.size)


def fit_material(
    b_t: ArrayLike, freq_hz: ArrayLike, storage_modulus_pa: ArrayLike,
    loss_modulus_pa: ArrayLike, *, strain: float = 0.15,
    start: MreMaterial = TABLE_4_1_STRAIN_15, label: str = "fitted",
) -> MaterialFit:
    """Least-squares fit of Eqs 4-1/4-2 (criteria Eqs 4-3/4-4) to measured moduli.

    Parameters
    ----------
    b_t, freq_hz, storage_modulus_pa, loss_modulus_pa : array_like
        Measured points: flux density [T], frequency [Hz], G' [Pa], G'' [Pa].
    strain : float
        Strain amplitude of the tests [-] (recorded in the result).
    start : MreMaterial
        Start values (default Table 4.1).
    """
    b, f, gs, gl = (np.asarray(a, dtype=float).ravel()
                    for a in (b_t, freq_hz, storage_modulus_pa, loss_modulus_pa))
    if not (b.size == f.size == gs.size == gl.size) or b.size < 5:
        msg = (f"got {b.size}, {f.size}, {gs.size}, {gl.size} points; expected equal counts "
               ">= 5")
        raise ParameterError(msg)
    if (f <= 0).any():
        msg = f"freq_hz contains {f.min()!r}; expected frequencies > 0 Hz"
        raise ParameterError(msg)
    pa, sa, rms_a = _fit_one(b, f, gs, (start.a1, start.a2, start.a3, start.a4))
    pb, sb, rms_b = _fit_one(b, f, gl, (start.b1, start.b2, start.b3, start.b4))
    a1, a2, a3, a4 = (float(v) for v in pa)
    b1, b2, b3, b4 = (float(v) for v in pb)
    material = MreMaterial(a1, a2, a3, a4, b1, b2, b3, b4, strain=strain, label=label)
    names = ("a1", "a2", "a3", "a4", "b1", "b2", "b3", "b4")
    return MaterialFit(
        material=material,
        std_errors=dict(zip(names, map(float, np.concatenate([sa, sb])), strict=True)),
        rms_storage_pa=rms_a, rms_loss_pa=rms_b, n_points=int(b.size),
    )


def fit_material_csv(path: str | Path, *, strain: float = 0.15) -> MaterialFit:
    """:func:`fit_material` on the columns of a CSV file (see :func:`read_moduli_csv`)."""
    b, f, gs, gl = read_moduli_csv(path)
    return fit_material(b, f, gs, gl, strain=strain, label=f"fit of {Path(path).name}")
