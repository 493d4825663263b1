"""The one time-domain simulation core of the MRE seat (thesis ch. 5).

``plant``    current-dependent discretised 6-DOF plant (FOH / ZOH / Euler, cached levels)
``coil``     coil driver models (ideal; L/R lag with slew and current limits)
``config``   the realism switches of a run
``stepper``  one call per simulated step (wrapped by the ROS plant node)
``core``     offline ``simulate`` / ``simulate_batch`` built on the same math
``metrics``  ISO 2631-1 and effort metrics of a run
"""

from mreseat_core.interfaces import BatchController, BatchMeasurement, SwitchingController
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
from mreseat_plant.simulation.core import (
    ENGINES,
    MRE_STRAIN_LIMIT,
    BatchResult,
    SimulationResult,
    constant_current_states,
    simulate,
    simulate_batch,
    simulate_constant_current,
)
from mreseat_plant.simulation.metrics import RunMetrics, compute_metrics
from mreseat_plant.simulation.plant import (
    DISCRETISATIONS,
    DiscretePlant,
    FixedMre,
    LevelMatrices,
    MreLaw,
    default_plant,
)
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
