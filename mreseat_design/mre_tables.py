"""Tables 4.3-4.5 of the thesis reproduced side by side (``mreseat design mre``, demo).

Readings (docs/mre_isolator.md): B per ampere from Eq. 4-9 with ``l_MRE = x2`` per pad
and 1838 turns per coil x 2 coils; ``k_MRE = 0.15 m x G'`` (Eq. 5-20) with Table 4.1
(15 % strain) at :data:`~mreseat_plant.mre.suspension.DESIGN_FREQ_HZ`; the 7.5 mm limit
of Eq. 4-35 is a dynamic limit.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

from mreseat_core.comparison import ComparisonRow
from mreseat_design.isolator_design import DesignResult, design_isolator
from mreseat_plant.models.human import HumanParameters
from mreseat_plant.mre.isolator import (
    IsolatorFile,
    MreIsolator,
    default_isolator_path,
    load_isolator_file,
)
from mreseat_plant.mre.magnetic_circuit import (
    TABLE_4_3_GEOMETRY,
    TABLE_4_3_TURNS_PER_COIL,
    analyse_circuit,
)
from mreseat_plant.mre.suspension import SpringDesign, design_springs, evaluate_springs

__all__ = [
    "THESIS_TABLE_4_3",
    "THESIS_TABLE_4_5",
    "ChapterFourResults",
    "chapter_4_results",
    "reproduce_tables_4_3_to_4_5",
    "rows_from_results",
]

THESIS_TABLE_4_3 = {"x1_mm": 30.0, "x2_mm": 25.0, "x3_mm": 100.0, "x4_mm": 20.0,
                    "x5_mm": 45.0, "x6_mm": 0.723, "turns": 1838.0}
"""Thesis Table 4.3 (optimised outputs) and Eq. 4-23 (0.2705 T/A)."""
THESIS_B_PER_CURRENT_T_PER_A = 0.2705
THESIS_TABLE_4_4 = {"k_s1_n_per_m": 1006.0, "k_s2_n_per_m": 50000.0}
THESIS_TABLE_4_5 = {"k_eq_0a_n_per_m": 8935.0, "k_eq_2a_n_per_m": 17503.0,
                    "f_n_0a_hz": 1.76, "f_n_2a_hz": 2.27}


@dataclass(frozen=True, slots=True)
class ChapterFourResults:
    """Everything the chapter-4 tables and figures need."""

    packaged: IsolatorFile
    isolator_design: DesignResult
    springs: SpringDesign
    thesis_springs: SpringDesign
    """Table 4.5 quantities evaluated with the thesis's own springs (1006 / 50000 N/m)."""
    physical_springs: SpringDesign
    """Same springs with the physical two-pads-in-parallel stiffness (A/l = 2 x1 x3 / x2)."""


def chapter_4_results(
    *, seed: int = 0, de_maxiter: int = 200, de_popsize: int = 20, progress: bool = True,
    human: HumanParameters | None = None,
) -> ChapterFourResults:
    """Run the isolator design (Eqs 4-17..4-19) and the spring design (Eqs 4-30..4-35)."""
    packaged = load_isolator_file(default_isolator_path())
    iso_design = design_isolator(seed=seed, maxiter=de_maxiter, popsize=de_popsize,
                                 progress=progress)
    springs = design_springs(packaged.isolator, packaged.seat, human, seed=seed,
                             progress=progress)
    thesis_springs = evaluate_springs(THESIS_TABLE_4_4["k_s1_n_per_m"],
                                      THESIS_TABLE_4_4["k_s2_n_per_m"],
                                      packaged.isolator, packaged.seat, human)
    report = analyse_circuit(TABLE_4_3_GEOMETRY)
    physical_iso: MreIsolator = replace(
        packaged.isolator, shear_area_m2=2.0 * report.pad_area_m2,
        thickness_m=report.pad_thickness_m,
    )
    physical = evaluate_springs(THESIS_TABLE_4_4["k_s1_n_per_m"],
                                THESIS_TABLE_4_4["k_s2_n_per_m"], physical_iso,
                                packaged.seat, human)
    return ChapterFourResults(packaged, iso_design, springs, thesis_springs, physical)


def rows_from_results(res: ChapterFourResults) -> list[ComparisonRow]:
    """The comparison rows of Tables 4.3, Eq. 4-23, 4.4 and 4.5."""
    rows: list[ComparisonRow] = []
    opt = res.isolator_design
    case = "DE+SLSQP optimum (Eqs 4-17..4-19)"
    for name, value in zip(("x1_mm", "x2_mm", "x3_mm", "x4_mm", "x5_mm", "x6_mm"),
                           opt.geometry.as_vector(), strict=True):
        rows.append(ComparisonRow("4.3", case, name, "mm", THESIS_TABLE_4_3[name], value))
    rows.append(ComparisonRow("4.3", case, "turns", "1 (per coil)", THESIS_TABLE_4_3["turns"],
                              opt.report.turns_per_coil))
    rows.append(ComparisonRow("4.3", case, "b_per_current_t_per_a", "T/A",
                              THESIS_B_PER_CURRENT_T_PER_A, opt.report.b_per_current_t_per_a))
    rows.append(ComparisonRow("4.3", case, "isolator_mass_kg", "kg", None, opt.report.mass_kg))
    table_geo = analyse_circuit(TABLE_4_3_GEOMETRY)
    table_geo_turns = analyse_circuit(TABLE_4_3_GEOMETRY,
                                      turns_per_coil=TABLE_4_3_TURNS_PER_COIL)
    case_t = "Table 4.3 geometry, Eq 4-7 turns"
    rows.append(ComparisonRow("4.3", case_t, "turns", "1 (per coil)",
                              THESIS_TABLE_4_3["turns"], table_geo.turns_per_coil))
    rows.append(ComparisonRow("4.3", case_t, "b_per_current_t_per_a", "T/A",
                              THESIS_B_PER_CURRENT_T_PER_A, table_geo.b_per_current_t_per_a))
    rows.append(ComparisonRow("4.3", case_t, "isolator_mass_kg", "kg", None, table_geo.mass_kg))
    rows.append(ComparisonRow("4.3", case_t, "current_density_a_per_mm2", "A/mm^2", None,
                              2.0 * table_geo.current_density_a_per_mm2_per_a))
    rows.append(ComparisonRow("Eq 4-23", "Table 4.3 geometry, 1838 turns/coil x 2",
                              "b_per_current_t_per_a", "T/A", THESIS_B_PER_CURRENT_T_PER_A,
                              table_geo_turns.b_per_current_t_per_a))
    rows.append(ComparisonRow("Eq 4-23", "packaged isolator file", "b_per_current_t_per_a",
                              "T/A", THESIS_B_PER_CURRENT_T_PER_A,
                              res.packaged.isolator.b_per_current_t_per_a))
    sp = res.springs
    case_s = f"DE+SLSQP (Eqs 4-30..4-35), G' at {sp.freq_hz:g} Hz"
    rows.append(ComparisonRow("4.4", case_s, "k_s1_n_per_m", "N/m",
                              THESIS_TABLE_4_4["k_s1_n_per_m"], sp.parallel_stiffness_n_per_m))
    rows.append(ComparisonRow("4.4", case_s, "k_s2_n_per_m", "N/m",
                              THESIS_TABLE_4_4["k_s2_n_per_m"], sp.series_stiffness_n_per_m))
    rows.append(ComparisonRow("4.4", case_s, "mre_peak_dynamic_deflection_mm", "mm", None,
                              1e3 * sp.peak_dynamic_mre_deflection_m))
    rows.append(ComparisonRow("4.4", case_s, "mre_static_deflection_0a_mm", "mm", None,
                              1e3 * sp.static_mre_deflection_0a_m))
    for label, design in (("our springs", sp), ("thesis springs 1006/50000", res.thesis_springs),
                          ("physical A/l=2x1x3/x2, thesis springs", res.physical_springs)):
        case_e = f"{label}, Eq 4-31 m={design.mass_kg:g} kg"
        rows.append(ComparisonRow("4.5", case_e, "k_eq_0a_n_per_m", "N/m",
                                  THESIS_TABLE_4_5["k_eq_0a_n_per_m"], design.k_eq_0a_n_per_m))
        rows.append(ComparisonRow("4.5", case_e, "k_eq_2a_n_per_m", "N/m",
                                  THESIS_TABLE_4_5["k_eq_2a_n_per_m"], design.k_eq_max_n_per_m))
        rows.append(ComparisonRow("4.5", case_e, "f_n_0a_hz", "Hz",
                                  THESIS_TABLE_4_5["f_n_0a_hz"], design.f_n_0a_hz))
        rows.append(ComparisonRow("4.5", case_e, "f_n_2a_hz", "Hz",
                                  THESIS_TABLE_4_5["f_n_2a_hz"], design.f_n_max_hz))
        case_6 = f"{label}, coupled 6-DOF (Eqs 4-24..4-29)"
        rows.append(ComparisonRow("4.5", case_6, "f_n_0a_hz", "Hz",
                                  THESIS_TABLE_4_5["f_n_0a_hz"], design.f_n_6dof_0a_hz))
        rows.append(ComparisonRow("4.5", case_6, "f_n_2a_hz", "Hz",
                                  THESIS_TABLE_4_5["f_n_2a_hz"], design.f_n_6dof_max_hz))
    return rows


def reproduce_tables_4_3_to_4_5(
    *, seed: int = 0, de_maxiter: int = 200, de_popsize: int = 20, progress: bool = True,
) -> list[ComparisonRow]:
    """Rows of Tables 4.3-4.5 (and Eq. 4-23) beside the thesis; the lead's demo calls this."""
    return rows_from_results(chapter_4_results(seed=seed, de_maxiter=de_maxiter,
                                               de_popsize=de_popsize, progress=progress))
