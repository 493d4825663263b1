"""MreIsolator (Eqs 4-20/4-21/4-23) and its versioned YAML file."""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from mreseat_core.errors import ConfigError, ParameterError
from mreseat_plant.mre.isolator import (
    MreIsolator,
    default_isolator,
    default_isolator_path,
    load_isolator,
    load_isolator_file,
    save_isolator_file,
)
from mreseat_plant.mre.material import TABLE_4_1_STRAIN_15


def test_default_isolator_reading() -> None:
    """Packaged file: A/l = 0.15 m (Eq. 5-20), l = 25 mm (Table 4.3 x2), B = 0.2705 I (Eq. 4-23),
    7.5 mm = 30 % of 25 mm (Eq. 4-35), Table 4.1 material."""
    iso = default_isolator()
    assert iso.area_over_thickness_m == pytest.approx(0.15, rel=1e-12)
    assert iso.thickness_m == 0.025
    assert iso.b_per_current_t_per_a == 0.2705
    assert iso.max_deflection_m == pytest.approx(7.5e-3, rel=1e-12)
    assert iso.material == TABLE_4_1_STRAIN_15


def test_stiffness_damping_closed_form() -> None:
    """Eq. 5-20: F = 0.15 G' (x0 - xc) + (0.15/omega) G'' (x0' - xc')."""
    iso = default_isolator()
    i, f = 1.3, 6.0
    b = 0.2705 * i
    gs = TABLE_4_1_STRAIN_15.storage_modulus_pa(b, f)
    gl = TABLE_4_1_STRAIN_15.loss_modulus_pa(b, f)
    assert iso.flux_density_t(i) == pytest.approx(b, rel=1e-12)
    assert iso.stiffness_n_per_m(i, f) == pytest.approx(0.15 * gs, rel=1e-12)
    assert iso.damping_n_s_per_m(i, f) == pytest.approx(0.15 * gl / (2 * np.pi * f), rel=1e-12)
    k_star = iso.dynamic_stiffness(i, f)
    assert k_star == pytest.approx(iso.stiffness_n_per_m(i, f)
                                   + 2j * np.pi * f * iso.damping_n_s_per_m(i, f), rel=1e-12)


def test_vectorised() -> None:
    iso = default_isolator()
    current = np.linspace(0, 2, 5)[:, None]
    freq = np.array([1.0, 4.0, 10.0])
    k = iso.stiffness_n_per_m(current, freq)
    assert k.shape == (5, 3)
    assert np.all(np.diff(k, axis=0) > 0)
    assert iso.dynamic_stiffness(current, freq).shape == (5, 3)


def test_bad_values() -> None:
    iso = default_isolator()
    with pytest.raises(ParameterError, match=r"current_a=2\.5 is out of range; expected 0 <= "
                                             r"value <= 2\.0 A"):
        iso.stiffness_n_per_m(2.5, 5.0)
    with pytest.raises(ParameterError, match=r"freq_hz=-1\.0 is out of range"):
        iso.damping_n_s_per_m(1.0, -1.0)
    with pytest.raises(ParameterError, match=r"thickness_m=0\.0 is out of range"):
        MreIsolator(thickness_m=0.0)


def test_yaml_round_trip(tmp_path: Path) -> None:
    content = load_isolator_file(default_isolator_path())
    changed = replace(content, isolator=replace(content.isolator, b_per_current_t_per_a=0.5))
    path = save_isolator_file(tmp_path / "sub" / "iso.yaml", changed)
    back = load_isolator_file(path)
    assert back.isolator == changed.isolator
    assert back.seat == changed.seat
    assert back.design["geometry_mm"]["x2"] == 25.0
    assert load_isolator(path).b_per_current_t_per_a == 0.5


def test_bad_yaml(tmp_path: Path) -> None:
    text = default_isolator_path().read_text(encoding="utf-8")
    p = tmp_path / "v2.yaml"
    p.write_text(text.replace("schema_version: 1", "schema_version: 2"), encoding="utf-8")
    with pytest.raises(ConfigError, match=r"schema_version=2 is not supported; expected 1"):
        load_isolator(p)
    p.write_text(text.replace("thickness_m: 0.025", "thickness_m: thin"), encoding="utf-8")
    with pytest.raises(ConfigError, match=r"isolator\.thickness_m='thin' is not a finite number"):
        load_isolator(p)
    p.write_text(text.replace("thickness_m: 0.025", "thickness_m: -0.025"), encoding="utf-8")
    with pytest.raises(ConfigError, match=r"thickness_m=-0\.025 is out of range"):
        load_isolator(p)
    p.write_text("[1, 2", encoding="utf-8")
    with pytest.raises(ConfigError, match="is not valid YAML"):
        load_isolator(p)
    with pytest.raises(ConfigError, match="cannot read isolator file"):
        load_isolator(tmp_path / "none.yaml")
