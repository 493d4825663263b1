"""MRE moduli of Eqs 4-1/4-2 against hand evaluation and the thesis text (section 4.2.3)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from mreseat_core.errors import ParameterError
from mreseat_plant.mre.material import (
    TABLE_4_1_STRAIN_15,
    TABLE_4_2_STRAIN_30,
    MreMaterial,
    loss_modulus_pa,
    material_for_strain,
    storage_modulus_pa,
)


def test_table_values_by_hand() -> None:
    """G'(0.5 T, 5 Hz) with Table 4.1 typed out from Eq. 4-1 (math module, not numpy)."""
    expected = 2 * 1.523e5 * 5**0.078 / (1 + math.exp(-2.562 * (0.5 - 0.608)))
    assert storage_modulus_pa(0.5, 5.0) == pytest.approx(expected, rel=1e-12)
    expected_loss = 2 * 3.692e4 * 5**0.018 / (1 + math.exp(-3.615 * (0.5 - 0.458)))
    assert loss_modulus_pa(0.5, 5.0, TABLE_4_2_STRAIN_30) == pytest.approx(expected_loss,
                                                                            rel=1e-12)


def test_thesis_text_30_percent_at_0_6_tesla() -> None:
    """Section 4.2.3: at 0.6 T (30 % strain) G' goes from 120 kPa (1 Hz) to 135 kPa (10 Hz).

    Those are measured values (Figure 4.5); the fitted Table 4.2 model gives 111.1 and
    139.6 kPa (-7.4 %, +3.4 %): the power law f**0.099 rises 26 % over the decade where the
    data rise 12.5 %. Known deviation of the thesis's own fit, hence the 10 % tolerance.
    """
    g1 = TABLE_4_2_STRAIN_30.storage_modulus_pa(0.6, 1.0)
    g10 = TABLE_4_2_STRAIN_30.storage_modulus_pa(0.6, 10.0)
    assert g1 == pytest.approx(120e3, rel=0.10)
    assert g10 == pytest.approx(135e3, rel=0.10)


def test_strain_softening_and_monotonic() -> None:
    """Section 4.2.3: moduli grow with B and f; 15 % strain moduli exceed 30 % ones."""
    b = np.linspace(0.0, 1.0, 21)
    for f in (0.2, 1.0, 10.0):
        g15 = TABLE_4_1_STRAIN_15.storage_modulus_pa(b, f)
        g30 = TABLE_4_2_STRAIN_30.storage_modulus_pa(b, f)
        assert np.all(np.diff(g15) > 0)
        assert np.all(g15 > g30)
    f = np.linspace(0.2, 10.0, 30)
    assert np.all(np.diff(TABLE_4_1_STRAIN_15.loss_modulus_pa(0.3, f)) > 0)


def test_saturation_limit() -> None:
    """For B -> infinity the sigmoid saturates at 2 a1 f^a2 (Eq. 4-1)."""
    assert TABLE_4_1_STRAIN_15.storage_modulus_pa(50.0, 2.0) == pytest.approx(
        2 * 1.523e5 * 2**0.078, rel=1e-12)


def test_broadcasting_shape() -> None:
    b = np.linspace(0, 1, 4)[:, None]
    f = np.array([1.0, 2.0, 5.0])[None, :]
    assert TABLE_4_1_STRAIN_15.storage_modulus_pa(b, f).shape == (4, 3)
    assert isinstance(TABLE_4_1_STRAIN_15.storage_modulus_pa(0.1, 1.0), float)


def test_material_for_strain() -> None:
    assert material_for_strain(0.15) is TABLE_4_1_STRAIN_15
    assert material_for_strain(0.1) is TABLE_4_1_STRAIN_15
    assert material_for_strain(0.3) is TABLE_4_2_STRAIN_30
    with pytest.raises(ParameterError, match=r"strain=1\.5 is out of range"):
        material_for_strain(1.5)


def test_bad_inputs() -> None:
    with pytest.raises(ParameterError, match=r"freq_hz=0\.0 is out of range; expected finite "
                                             r"frequencies > 0 Hz"):
        storage_modulus_pa(0.2, 0.0)
    with pytest.raises(ParameterError, match=r"a1=-1\.0 is out of range; expected a value > 0 Pa"):
        MreMaterial(-1.0, 0.1, 1.0, 0.0, 1.0, 0.1, 1.0, 0.0)
    with pytest.raises(ParameterError, match="b_t"):
        storage_modulus_pa(float("nan"), 1.0)
