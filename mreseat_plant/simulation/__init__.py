"""The one time-domain simulation core of the MRE seat (thesis ch. 5).

``plant``             current-dependent discretised 6-DOF plant (FOH / ZOH / Euler, cached
                      levels)
``coil``              coil driver models (ideal; L/R lag with slew and current limits)
``config``            the realism switches of a run
``stepper``           THE plant recursion, one call per simulated step (wrapped by the ROS
                      plant node; the step engine calls it too)
``run``               offline ``simulate``: picks the engine and runs it
``engine_step``       the stepper with one controller call per sample (the reference)
``engine_lean``       the step loop cut down for an ideal coil and fixed MRE frequency
``engine_constant``   a constant current: the LTI recursion solved without a loop
``engine_switching``  a few-level switching rule (skyhook) event by event
``modal``             the constant-current solution in modal coordinates
``batch``             ``simulate_batch``: many plants stepped together
``results``           ``SimulationResult`` (with CSV export), ``BatchResult``
``checks``            excitation check, divergence check, the MRE strain limit
``progress``          the optional progress bar
``metrics``           ISO 2631-1 and effort metrics of a run
"""

from mreseat_core.interfaces import BatchController, BatchMeasurement, SwitchingController
from mreseat_plant.simulation.batch import simulate_batch
from mreseat_plant.simulation.checks import MRE_STRAIN_LIMIT
from mreseat_plant.simulation.coil import (
    CoilDriver,
    CoilDriverParameters,
    CoilStep,
    IdealCoilDriver,
    LagCoilDriver,
    make_coil_driver,
)
from mreseat_plant.simulation.config import (
    DEFAULT_MRE_FREQ_HZ,
    INITIAL_STATES,
    MRE_FREQUENCY_MODES,
    SimulationConfig,
    default_plant_for,
)
from mreseat_plant.simulation.engine_constant import simulate_constant_current
from mreseat_plant.simulation.metrics import RunMetrics, compute_metrics
from mreseat_plant.simulation.modal import constant_current_states
from mreseat_plant.simulation.plant import (
    DISCRETISATIONS,
    DiscretePlant,
    FixedMre,
    LevelMatrices,
    MreLaw,
    default_plant,
)
from mreseat_plant.simulation.results import BatchResult, SimulationResult
from mreseat_plant.simulation.run import ENGINES, EngineChoice, choose_engine, simulate
from mreseat_plant.simulation.stepper import (
    PlantStepper,
    RiceFrequencyEstimator,
    StepOutputs,
    measurement_from_outputs,
)

__all__ = [
    "DEFAULT_MRE_FREQ_HZ",
    "DISCRETISATIONS",
    "ENGINES",
    "INITIAL_STATES",
    "MRE_FREQUENCY_MODES",
    "MRE_STRAIN_LIMIT",
    "BatchController",
    "BatchMeasurement",
    "BatchResult",
    "CoilDriver",
    "CoilDriverParameters",
    "CoilStep",
    "DiscretePlant",
    "EngineChoice",
    "FixedMre",
    "IdealCoilDriver",
    "LagCoilDriver",
    "LevelMatrices",
    "MreLaw",
    "PlantStepper",
    "RiceFrequencyEstimator",
    "RunMetrics",
    "SimulationConfig",
    "SimulationResult",
    "StepOutputs",
    "SwitchingController",
    "choose_engine",
    "compute_metrics",
    "constant_current_states",
    "default_plant",
    "default_plant_for",
    "make_coil_driver",
    "measurement_from_outputs",
    "simulate",
    "simulate_batch",
    "simulate_constant_current",
]
