"""The closed loop: a kinematic traffic simulator and the runner that ticks a graph on a scenario.

- `simulate`, `Experiment`, `RunResult`, `TickRecord` (``closed_loop``): closed-loop runs of any graph
  with any situation function; the runner knows nothing of the paper's behaviors.
- `Simulator`, `SimulationConfig`, `Observation` (``simulator``): the world stepping at a fixed step:
  the ego's single-track model, replayed trajectories, IDM/MOBIL agents, pedestrians, collisions.
- `Traffic` (``agents``), `Replay` (``replay``), `Pedestrians` (``pedestrians``) and the IDM/MOBIL
  parameters (``idm``): the other road users.
- `TrackingController`, `Control` (``controller``): how a driving command becomes steering and acceleration.
- `StepMetrics`, `measure` (``metrics``), `save_run_plot` (``plot``); `SimulationError` (``errors``)
  is the root of every error raised here.
"""

from simulation.agents import LateralParameters, Occupants, Traffic
from simulation.closed_loop import (
    DEFAULT_DURATION,
    Experiment,
    Graph,
    Outcome,
    RunResult,
    SituationFunction,
    TickRecord,
    default_duration,
    goal_reached,
    route_position,
    simulate,
)
from simulation.controller import ACC_IDM, STOP_IDM, Control, ControllerParameters, TrackingController
from simulation.errors import SimulationError
from simulation.idm import (
    IDMParameters,
    MOBILParameters,
    ModelParameterError,
    equilibrium_gap,
    idm_acceleration,
    idm_scalar,
)
from simulation.metrics import StepMetrics, measure
from simulation.pedestrians import Pedestrians
from simulation.plot import behavior_timeline, save_run_plot
from simulation.replay import Footprint, Replay, ReplayError, footprint
from simulation.simulator import (
    DEFAULT_DT,
    VEHICLE_TYPES,
    WALKER_TYPES,
    Observation,
    SimulationConfig,
    Simulator,
    TrafficMode,
    speed_limits,
)

__all__ = [
    "ACC_IDM",
    "DEFAULT_DT",
    "DEFAULT_DURATION",
    "STOP_IDM",
    "VEHICLE_TYPES",
    "WALKER_TYPES",
    "Control",
    "ControllerParameters",
    "Experiment",
    "Footprint",
    "Graph",
    "IDMParameters",
    "LateralParameters",
    "MOBILParameters",
    "ModelParameterError",
    "Observation",
    "Occupants",
    "Outcome",
    "Pedestrians",
    "Replay",
    "ReplayError",
    "RunResult",
    "SimulationConfig",
    "SimulationError",
    "Simulator",
    "SituationFunction",
    "StepMetrics",
    "TickRecord",
    "TrackingController",
    "Traffic",
    "TrafficMode",
    "behavior_timeline",
    "default_duration",
    "equilibrium_gap",
    "footprint",
    "goal_reached",
    "idm_acceleration",
    "idm_scalar",
    "measure",
    "route_position",
    "save_run_plot",
    "simulate",
    "speed_limits",
]
