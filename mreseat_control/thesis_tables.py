"""Thesis Tables 5.3/5.4 reproduced, and every controller against passive 0 A and the bound.

Tables 5.3 (harmonics + random noise) and 5.4 (bump shock; called "Table 5.5" in the
thesis text) give the Wk-weighted rms head acceleration of the PSO-FNN, the on-off
(skyhook, Eq. 5-18) controller and the passive seat, and the reduction against passive.

Readings (docs/controllers.md):

* "Passive" is the MRE seat at 0 A (the de-energised isolator).
* Excitation of Table 5.3: Table 5.1 harmonics + white noise of 0.223 m/s^2 rms
  (``bell412-noise``, seed 0), 10 s at 1 kHz (the thesis gives no duration). Table 5.4:
  the bump of Eq. 5-52 (``bump``), 2 s (the thesis's Figure 5.18 runs to about 1.8 s).
* "Weighted rms" is ISO 2631-1 Wk over the whole record from t = 0 (no settling discarded;
  the runs start from the floor's rigid-body motion).
* The PSO-FNN uses the packaged trained parameters (``mreseat train psofnn``); the thesis's
  own alpha = 3.1810, beta = 0.1459 are reported as an extra case.
"""

from __future__ import annotations

from collections.abc import Callable, Collection, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

from mreseat_core.comparison import ComparisonRow
from mreseat_core.interfaces import Controller

if TYPE_CHECKING:  # the simulation stack is imported when a table is run, not with this module
    from mreseat_control.psofnn.parameters import PsoFnnParameters
    from mreseat_plant.excitation.profiles import FloorExcitation
    from mreseat_plant.simulation.config import SimulationConfig
    from mreseat_plant.simulation.results import SimulationResult

__all__ = [
    "THESIS_TABLES",
    "ControllerRun",
    "comparison_rows",
    "format_comparison_table",
    "format_thesis_layout",
    "reproduce_tables_5_3_5_4",
    "run_controller_comparison",
    "run_thesis_cases",
]

# Thesis Tables 5.3 and 5.4: weighted rms head acceleration [m/s^2] and reduction [%].
THESIS_TABLES: dict[str, dict[str, Any]] = {
    "5.3": {
        "title": "Vibration reduction under harmonic and random noise excitation",
        "excitation": "bell412-noise",
        "duration_s": 10.0,
        "values": {  # Table 5.3
            "PSO-FNN": (0.0652, 62.59),
            "ON-OFF": (0.0880, 49.51),
            "Passive": (0.1743, 0.0),
        },
    },
    "5.4": {
        "title": "Vibration reduction under bump shock excitation",
        "excitation": "bump",
        "duration_s": 2.0,
        "values": {  # Table 5.4 ("Table 5.5" in the text of section 5.6.4)
            "PSO-FNN": (0.2547, 72.69),
            "ON-OFF": (0.2591, 72.22),
            "Passive": (0.9327, 0.0),
        },
    },
}

CASES = ("PSO-FNN", "ON-OFF", "Passive")


@dataclass(frozen=True, slots=True)
class ControllerRun:
    """Metrics of one controller on one excitation."""

    excitation: str
    controller: str
    metrics: dict[str, float]
    result: SimulationResult
    """The :class:`~mreseat_plant.simulation.results.SimulationResult` (for figures)."""


def _thesis_controllers(parameters: PsoFnnParameters | None = None,
                        ) -> dict[str, Callable[[], Controller]]:
    from mreseat_control.passive import PassiveController
    from mreseat_control.psofnn.controller import PsoFnnController
    from mreseat_control.psofnn.parameters import load_parameters
    from mreseat_control.skyhook import SkyhookController

    params = parameters if parameters is not None else load_parameters()
    return {
        "PSO-FNN": lambda: PsoFnnController(params),
        "ON-OFF": lambda: SkyhookController(),
        "Passive": lambda: PassiveController(0.0),
    }


def _run(excitation: FloorExcitation, controller: Controller, config: SimulationConfig | None,
         ) -> tuple[dict[str, float], SimulationResult]:
    from mreseat_plant.simulation.metrics import compute_metrics
    from mreseat_plant.simulation.run import simulate

    result = simulate(excitation, controller, config)
    return compute_metrics(result).as_dict(), result


def run_thesis_cases(table: str, *, seed: int = 0, config: SimulationConfig | None = None,
                     parameters: PsoFnnParameters | None = None, duration_s: float | None = None,
                     ) -> dict[str, ControllerRun]:
    """Simulate the three cases of thesis Table ``table`` ("5.3" or "5.4")."""
    from mreseat_control.psofnn.controller import PsoFnnController
    from mreseat_plant.excitation.profiles import make_excitation

    spec = THESIS_TABLES[table]
    ex = make_excitation(spec["excitation"], duration_s or spec["duration_s"], 1000.0, seed)
    runs = {}
    for case, factory in _thesis_controllers(parameters).items():
        metrics, result = _run(ex, factory(), config)
        runs[case] = ControllerRun(spec["excitation"], case, metrics, result)
    # Extra case: the thesis's own alpha, beta (section 5.5.2) with our learning loop.
    metrics, result = _run(ex, PsoFnnController(_thesis_alpha_beta()), config)
    runs["PSO-FNN (thesis alpha, beta)"] = ControllerRun(spec["excitation"],
                                                         "PSO-FNN (thesis alpha, beta)",
                                                         metrics, result)
    return runs


def _thesis_alpha_beta() -> PsoFnnParameters:
    from mreseat_control.fnn.parameters import FnnParameters
    from mreseat_control.psofnn.parameters import (
        THESIS_ALPHA_M_PER_S2,
        THESIS_BETA_M_PER_S,
        PsoFnnParameters,
    )

    return PsoFnnParameters(fnn=FnnParameters(alpha_m_per_s2=THESIS_ALPHA_M_PER_S2,
                                              beta_m_per_s=THESIS_BETA_M_PER_S),
                            training={"source": "thesis section 5.5.2"})


def _reduction_pct(value: float, passive: float) -> float:
    return 100.0 * (passive - value) / passive


def reproduce_tables_5_3_5_4(*, seed: int = 0, config: SimulationConfig | None = None,
                             parameters: PsoFnnParameters | None = None,
                             runs: dict[str, dict[str, ControllerRun]] | None = None,
                             ) -> list[ComparisonRow]:
    """Thesis Tables 5.3 and 5.4 as :class:`~mreseat_core.comparison.ComparisonRow` rows.

    Quantities per case (PSO-FNN, ON-OFF, Passive, and the extra "PSO-FNN (thesis alpha,
    beta)"): ``head_aw_m_s2`` (the tables' "Weighted rms"), ``reduction_pct`` (against
    passive 0 A), and, without thesis values, ``head_rms_m_s2`` (unweighted) and
    ``mean_current_a``.

    Parameters
    ----------
    seed
        Noise seed of the Table 5.3 excitation.
    config
        :class:`~mreseat_plant.simulation.config.SimulationConfig` (default: simulation
        defaults).
    parameters
        PSO-FNN parameters (default: the packaged trained file).
    runs
        Precomputed :func:`run_thesis_cases` results keyed by table (to share with figures).
    """
    rows: list[ComparisonRow] = []
    for table, spec in THESIS_TABLES.items():
        table_runs = (runs or {}).get(table) or run_thesis_cases(
            table, seed=seed, config=config, parameters=parameters)
        passive_aw = table_runs["Passive"].metrics["head_aw_m_s2"]
        passive_rms = table_runs["Passive"].metrics["head_rms_m_s2"]
        for case, run in table_runs.items():
            thesis_aw, thesis_red = spec["values"].get(case, (None, None))
            m = run.metrics
            rows += [
                ComparisonRow(table, case, "head_aw_m_s2", "m/s^2", thesis_aw,
                              m["head_aw_m_s2"]),
                ComparisonRow(table, case, "reduction_pct", "%", thesis_red,
                              _reduction_pct(m["head_aw_m_s2"], passive_aw)),
                ComparisonRow(table, case, "head_rms_m_s2", "m/s^2", None, m["head_rms_m_s2"]),
                ComparisonRow(table, case, "rms_reduction_pct", "%", None,
                              _reduction_pct(m["head_rms_m_s2"], passive_rms)),
                ComparisonRow(table, case, "mean_current_a", "A", None, m["mean_current_a"]),
            ]
    return rows


def format_thesis_layout(rows: Sequence[ComparisonRow]) -> str:
    """Tables 5.3/5.4 in the thesis's layout (cases as columns), ``ours (thesis)`` per cell."""
    lines: list[str] = []
    for table, spec in THESIS_TABLES.items():
        cells = {(r.case, r.quantity): r for r in rows if r.table == table}
        lines.append(f"Table {table}: {spec['title']} (ours, thesis in brackets)")
        lines.append(f"  {'':18s}" + "".join(f"{c:>24s}" for c in CASES))
        for quantity, label, fmt in (("head_aw_m_s2", "Weighted rms", "{:.4f} m/s^2"),
                                     ("reduction_pct", "Reduction of rms", "{:.2f} %")):
            out = f"  {label:18s}"
            for case in CASES:
                r = cells.get((case, quantity))
                if r is None:
                    out += f"{'-':>24s}"
                    continue
                ours = fmt.format(r.ours).split()[0]
                thesis = "-" if r.thesis is None else fmt.format(r.thesis).split()[0]
                out += f"{ours + ' (' + thesis + ')':>24s}"
            unit = "m/s^2" if quantity == "head_aw_m_s2" else "%"
            lines.append(out + f"  [{unit}]")
        lines.append("")
    return "\n".join(lines)


# ============================================================ controller comparison
METRIC_UNITS = {
    "head_aw_m_s2": "m/s^2",
    "head_mtvv_m_s2": "m/s^2",
    "head_vdv_m_s175": "m/s^1.75",
    "head_rms_m_s2": "m/s^2",
    "head_peak_m_s2": "m/s^2",
    "mre_strain_peak": "-",
    "mean_current_a": "A",
    "current_sq_mean_a2": "A^2",
}

COMPARISON_EXCITATIONS: dict[str, float] = {
    "bell412": 10.0, "noise": 10.0, "bell412-noise": 10.0, "bump": 2.0, "sweep": 20.0}
"""Excitations and durations [s] of the controller comparison."""


def _comparison_controllers(excitation: FloorExcitation, config: SimulationConfig | None,
                            bound_segments: int, parameters: PsoFnnParameters | None,
                            ) -> dict[str, Callable[[], Controller]]:
    from mreseat_control.best_constant import BestConstantController
    from mreseat_control.bound import OfflineBoundController
    from mreseat_control.passive import PassiveController
    from mreseat_control.psofnn.controller import PsoFnnController
    from mreseat_control.psofnn.parameters import load_parameters
    from mreseat_control.scheduled import ScheduledController
    from mreseat_control.skyhook import SkyhookController
    from mreseat_control.stiffness_switching import StiffnessSwitchingController

    params = parameters if parameters is not None else load_parameters()
    return {
        "passive-0A": lambda: PassiveController(0.0),
        "passive-2A": lambda: PassiveController(2.0),
        "skyhook": lambda: SkyhookController(),
        "psofnn": lambda: PsoFnnController(params),
        "psofnn-flc": lambda: PsoFnnController(params, learning=False),
        "psofnn-thesis-ab": lambda: PsoFnnController(_thesis_alpha_beta()),
        "scheduled": lambda: ScheduledController(),
        "stiffness-switching": lambda: StiffnessSwitchingController(),
        "best-constant": lambda: BestConstantController(excitation, config=config),
        "bound": lambda: OfflineBoundController(excitation, config=config,
                                                n_segments=bound_segments),
    }


def run_controller_comparison(excitations: dict[str, float] | None = None, *, seed: int = 0,
                              config: SimulationConfig | None = None, bound_segments: int = 50,
                              parameters: PsoFnnParameters | None = None,
                              progress: Callable[[str], None] | None = None,
                              skip: Collection[str] = (),
                              ) -> dict[str, dict[str, ControllerRun]]:
    """Every registered controller on every excitation: ``{excitation: {controller: run}}``
    (the controllers named in ``skip`` are neither built nor run)."""
    from mreseat_plant.excitation.profiles import make_excitation

    out: dict[str, dict[str, ControllerRun]] = {}
    for name, duration in (excitations or COMPARISON_EXCITATIONS).items():
        ex = make_excitation(name, duration, 1000.0, seed)
        out[name] = {}
        for ctrl_name, factory in _comparison_controllers(ex, config, bound_segments,
                                                          parameters).items():
            if ctrl_name in skip:
                continue
            if progress is not None:
                progress(f"{name} / {ctrl_name}")
            metrics, result = _run(ex, factory(), config)
            out[name][ctrl_name] = ControllerRun(name, ctrl_name, metrics, result)
    return out


def comparison_rows(runs: dict[str, dict[str, ControllerRun]]) -> list[ComparisonRow]:
    """Rows (table ``"controllers"``, case ``"<excitation> / <controller>"``): every metric,
    ``reduction_pct`` against passive 0 A and ``vs_bound_pct`` = 100 (aw - aw_bound) /
    aw_bound (negative: better than the bound's trajectory). No thesis values."""
    rows: list[ComparisonRow] = []
    for ex, by_ctrl in runs.items():
        passive = by_ctrl["passive-0A"].metrics["head_aw_m_s2"]
        bound = by_ctrl["bound"].metrics["head_aw_m_s2"] if "bound" in by_ctrl else None
        for ctrl, run in by_ctrl.items():
            case = f"{ex} / {ctrl}"
            for key, unit in METRIC_UNITS.items():
                rows.append(ComparisonRow("controllers", case, key, unit, None, run.metrics[key]))
            aw = run.metrics["head_aw_m_s2"]
            rows.append(ComparisonRow("controllers", case, "reduction_pct", "%", None,
                                      _reduction_pct(aw, passive)))
            if bound is not None:
                rows.append(ComparisonRow("controllers", case, "vs_bound_pct", "%", None,
                                          100.0 * (aw - bound) / bound))
    return rows


def format_comparison_table(runs: dict[str, dict[str, ControllerRun]]) -> str:
    """A compact markdown table of :func:`run_controller_comparison` results."""
    head = ("| excitation | controller | aw Wk [m/s^2] | MTVV [m/s^2] | VDV [m/s^1.75] | "
            "rms [m/s^2] | peak [m/s^2] | strain peak | mean I [A] | I^2 [A^2] | "
            "aw vs passive 0 A | aw vs bound |")
    lines = [head, "|" + "---|" * 12]
    for ex, by_ctrl in runs.items():
        passive = by_ctrl["passive-0A"].metrics["head_aw_m_s2"]
        bound = by_ctrl["bound"].metrics["head_aw_m_s2"] if "bound" in by_ctrl else None
        for ctrl, run in by_ctrl.items():
            m = run.metrics
            aw = m["head_aw_m_s2"]
            vs_bound = "-" if bound is None else f"{100 * (aw - bound) / bound:+.1f} %"
            lines.append(
                f"| {ex} | {ctrl} | {aw:.4f} | {m['head_mtvv_m_s2']:.4f} | "
                f"{m['head_vdv_m_s175']:.4f} | {m['head_rms_m_s2']:.4f} | "
                f"{m['head_peak_m_s2']:.3f} | {m['mre_strain_peak']:.3f} | "
                f"{m['mean_current_a']:.3f} | {m['current_sq_mean_a2']:.3f} | "
                f"{-_reduction_pct(aw, passive):+.1f} % | {vs_bound} |")
    return "\n".join(lines)
