"""Refit of Eqs 4-1/4-2 (criteria Eqs 4-3/4-4): recover known parameters from noisy data."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from mreseat_core.errors import ConfigError
from mreseat_plant.mre.fitting import fit_material, fit_material_csv, read_moduli_csv
from mreseat_plant.mre.material import TABLE_4_1_STRAIN_15, TABLE_4_2_STRAIN_30

NAMES = ("a1", "a2", "a3", "a4", "b1", "b2", "b3", "b4")


def synthetic(rng: np.random.Generator, noise: float) -> tuple[np.ndarray, ...]:
    """The rheometer grid of section 4.2.2 (0-1 T, 0.2-10 Hz) with multiplicative noise."""
    b, f = np.meshgrid(np.linspace(0.0, 1.0, 11), [0.2, 0.5, 1, 2, 4, 6, 8, 10])
    b, f = b.ravel(), f.ravel()
    m = TABLE_4_2_STRAIN_30
    gs = m.storage_modulus_pa(b, f) * (1 + noise * rng.standard_normal(b.size))
    gl = m.loss_modulus_pa(b, f) * (1 + noise * rng.standard_normal(b.size))
    return b, f, gs, gl


def test_recovers_table_4_2_from_noisy_data() -> None:
    """Start at Table 4.1, recover Table 4.2 from 2 % noise; truth within 4 sigma and 10 %."""
    b, f, gs, gl = synthetic(np.random.default_rng(3), 0.02)
    fit = fit_material(b, f, gs, gl, start=TABLE_4_1_STRAIN_15, strain=0.30)
    for name in NAMES:
        truth = getattr(TABLE_4_2_STRAIN_30, name)
        got = getattr(fit.material, name)
        assert abs(got - truth) <= 4 * fit.std_errors[name], name
        assert got == pytest.approx(truth, rel=0.10, abs=0.005), name
    assert fit.material.strain == 0.30
    # Residual rms ~ 2 % of the moduli (tens of kPa -> ~1-3 kPa).
    assert 0.3e3 < fit.rms_storage_pa < 5e3


def test_exact_data_gives_exact_parameters() -> None:
    b, f, gs, gl = synthetic(np.random.default_rng(0), 0.0)
    fit = fit_material(b, f, gs, gl)
    for name in NAMES:
        assert getattr(fit.material, name) == pytest.approx(
            getattr(TABLE_4_2_STRAIN_30, name), rel=1e-6, abs=1e-9)


def write_csv(path: Path, header: str, rows: list[str]) -> Path:
    path.write_text("\n".join([header, *rows]) + "\n", encoding="utf-8")
    return path


def test_csv_round_trip(tmp_path: Path) -> None:
    b, f, gs, gl = synthetic(np.random.default_rng(1), 0.01)
    rows = [f"{x},{y},{z},{w},extra" for x, y, z, w in zip(b, f, gs, gl, strict=True)]
    path = write_csv(tmp_path / "m.csv", "freq_hz,b_t,storage_modulus_pa,loss_modulus_pa,note",
                     [",".join([r.split(",")[1], r.split(",")[0], *r.split(",")[2:]])
                      for r in rows])
    fit = fit_material_csv(path, strain=0.3)
    assert fit.n_points == b.size
    assert fit.material.a1 == pytest.approx(TABLE_4_2_STRAIN_30.a1, rel=0.05)


def test_bad_csv(tmp_path: Path) -> None:
    good = ["0.1,1.0,50000,10000"] * 6
    with pytest.raises(ConfigError, match=r"missing column\(s\) \['loss_modulus_pa'\]"):
        read_moduli_csv(write_csv(tmp_path / "a.csv", "b_t,freq_hz,storage_modulus_pa",
                                  ["0.1,1,2"] * 6))
    with pytest.raises(ConfigError, match=r"line 3: storage_modulus_pa=-5\.0 is negative"):
        read_moduli_csv(write_csv(tmp_path / "b.csv",
                                  "b_t,freq_hz,storage_modulus_pa,loss_modulus_pa",
                                  [good[0], "0.1,1.0,-5,10", *good]))
    with pytest.raises(ConfigError, match=r"line 2, column b_t: 'abc' is not a number"):
        read_moduli_csv(write_csv(tmp_path / "c.csv",
                                  "b_t,freq_hz,storage_modulus_pa,loss_modulus_pa",
                                  ["abc,1,2,3", *good]))
    with pytest.raises(ConfigError, match=r"2 data rows; expected at least 5"):
        read_moduli_csv(write_csv(tmp_path / "d.csv",
                                  "b_t,freq_hz,storage_modulus_pa,loss_modulus_pa", good[:2]))
    with pytest.raises(ConfigError, match="cannot read moduli CSV"):
        read_moduli_csv(tmp_path / "missing.csv")
