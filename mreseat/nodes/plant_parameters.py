"""The plant node's parameters (ROS parameters of the same names) and the stepper they build.

One concept apart from the node's shell (:mod:`mreseat.nodes.plant_node`, which re-exports
both names): the table of ``docs/node_graph.md`` is generated from this dataclass.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

from mreseat.plant_loop.silence import FAULT_TIMEOUT_S, SILENCE_PERIODS
from mreseat.runtime.input_guard import INPUT_RATE_FACTOR
from mreseat.runtime.parameters import param
from mreseat_core.errors import ParameterError
from mreseat_core.modes import TimeMode, require_time_mode

if TYPE_CHECKING:
    from mreseat_plant.simulation.stepper import PlantStepper

__all__ = ["PACINGS", "PlantNodeParameters", "build_stepper"]

PACINGS = ("thread", "timer", "busy")


@dataclass(frozen=True, slots=True)
class PlantNodeParameters:
    """Parameters of the plant node (simulation switches as in ``SimulationConfig``)."""

    rate_hz: float = param(1000.0, "Plant step rate [Hz] (thesis: 1 kHz)", low=1.0, high=100000.0)
    time_mode: TimeMode = param("lockstep", "lockstep (simulated time) or realtime (wall clock)")
    duration_s: float = param(
        0.0, "Simulated duration [s]; 0 = until the floor record ends", low=0.0, high=86400.0
    )
    discretisation: str = param("foh", "Plant discretisation: foh, zoh or euler (Eq. 5-14)")
    control_delay_steps: int = param(0, "Extra whole-step delay of the current", low=0, high=1000)
    mre_frequency: str = param("fixed", "MRE evaluation frequency: fixed or online")
    mre_freq_hz: float = param(10.0, "Fixed MRE evaluation frequency [Hz]", low=0.01, high=1000.0)
    mre_freq_time_constant_s: float = param(
        0.5, "Averaging time constant of the online frequency [s]", low=1e-3, high=100.0
    )
    current_resolution_a: float = param(
        1e-3, "Current quantum of the cached discrete plant levels [A]", low=1e-6, high=1.0
    )
    prewarm_levels: bool = param(
        False,
        "Discretise every current level before starting (real time: no expm in the loop; "
        "fixed MRE frequency only)",
    )
    initial_state: str = param("floor", "Initial state: floor (rigid start) or rest (zeros)")
    initial_current_a: float = param(0.0, "Coil current at t = 0 [A]", low=0.0, high=2.0)
    command_timeout_s: float = param(
        2.0, "Lock-step: wall time to wait for the reply to a state; then the run ends with "
        "an error naming the silent node and the step [s]",
        low=1e-4, high=3600.0,
    )
    first_reply_timeout_s: float = param(
        10.0, "Lock-step: wall time to wait for the reply to step 0's state (the controller "
        "and the coil driver may still be matching over DDS) [s]",
        low=1e-4, high=3600.0,
    )
    startup_timeout_s: float = param(
        60.0, "Give up when the graph is not connected after this wall time [s]",
        low=0.1, high=3600.0,
    )
    startup_settle_s: float = param(
        1.0, "Wall time to wait after the graph is connected, for DDS matching [s]",
        low=0.0, high=60.0,
    )
    floor_timeout_s: float = param(
        10.0, "End the run when no floor sample arrives for this wall time [s]",
        low=0.01, high=3600.0,
    )
    floor_buffer_s: float = param(
        60.0, "Largest span of buffered floor samples ahead of the plant [s]",
        low=0.01, high=86400.0,
    )
    realtime_pacing: str = param(
        "thread",
        "Real time: thread (a pacing thread sleeping to absolute deadlines), timer "
        "(an executor timer) or busy (the executor is polled without sleeping and the plant "
        "ticks between events: no thread hand-off, one CPU kept busy; not with "
        "thread_priority)",
    )
    pairing_horizon_s: float = param(
        0.1,
        "Real time: a state unanswered for this long [s] is no longer paired with a later "
        "command or current (counted in expired_commands / expired_replies)",
        low=1e-3, high=60.0,
    )
    monitor_command: bool = param(
        True,
        "Also read coil/current_cmd (remapped like the driver's): real time, the "
        "sensor-to-command latency and the controller's silence; lock-step, whether a "
        "missing reply is the controller's or the coil driver's",
    )
    input_rate_factor: float = param(
        INPUT_RATE_FACTOR, "Real time: monitored commands admitted at most at "
        "input_rate_factor x rate_hz on average (bursts of 1 s of the loop); more are dropped "
        "before they "
        "are paired, counted, WARN (0 = no limit; lock-step: none, every reply is paired)",
        low=0.0, high=1000.0,
    )
    silence_periods: int = param(
        SILENCE_PERIODS,
        "Real time: ticks in a row without a measured current, command or floor sample that "
        "make its node silent (ERROR in /diagnostics)",
        low=1, high=100000,
    )
    fault_timeout_s: float = param(
        FAULT_TIMEOUT_S,
        "Real time: a silence lasting this long [s] ends the run with an error naming the "
        "node",
        low=1e-3, high=3600.0,
    )
    publish_clock: bool = param(True, "Publish /clock in lock-step mode")
    clock_period_steps: int = param(
        10, "Publish /clock every this many steps (10 = 100 Hz at 1 kHz)", low=1, high=100000
    )
    publish_sensor_topics: bool = param(True, "Publish floor/seat/head accel every step")
    wait_for_recorder: bool = param(False, "Start only when a recorder subscribes")
    summary_path: str = param("", "Write a JSON run summary (counters, latencies) here at the end")
    progress_path: str = param(
        "", "Rewrite a JSON {state, step, steps, sim_time_s, wall_s} here 4 times a second"
        " (the launcher's progress bar; '' = off)")
    diagnostics_period_s: float = param(
        1.0, "Wall-clock period of /diagnostics [s] (0 = off)", low=0.0, high=60.0
    )

    def __post_init__(self) -> None:
        require_time_mode(self.time_mode)
        if self.realtime_pacing not in PACINGS:
            msg = (f"realtime_pacing={self.realtime_pacing!r} is invalid; "
                   f"expected one of {PACINGS}")
            raise ParameterError(msg)

    @property
    def dt_s(self) -> float:
        """Plant step [s]."""
        return 1.0 / self.rate_hz


def build_stepper(params: PlantNodeParameters) -> PlantStepper:
    """The library stepper (ideal coil: the coil model is the coil driver node's)."""
    from mreseat_plant.simulation.config import SimulationConfig
    from mreseat_plant.simulation.stepper import PlantStepper

    config = SimulationConfig(
        discretisation=params.discretisation,
        control_delay_steps=params.control_delay_steps,
        coil=None,
        mre_frequency=params.mre_frequency,
        mre_freq_hz=params.mre_freq_hz,
        mre_freq_time_constant_s=params.mre_freq_time_constant_s,
        initial_state=params.initial_state,
        initial_current_a=params.initial_current_a,
        current_resolution_a=params.current_resolution_a,
    )
    stepper = PlantStepper(config=config, dt_s=params.dt_s)
    if params.prewarm_levels and params.mre_frequency == "fixed":
        stepper.plant.level_table(params.mre_freq_hz)
    return stepper
