"""The closed loop: a kinematic traffic simulator and the runner that ticks a graph on a scenario.

- `simulate`, `Experiment`, `RunResult`, `TickRecord` (``closed_loop``): closed-loop runs of any graph
  with any situation function; the runner knows nothing of the paper's behaviors.
- `Simulator`, `SimulationConfig`, `SimulationError` (``simulator``): the world stepping at a fixed step:
  the ego's single-track model, replayed trajectories, IDM/MOBIL agents, pedestrians, collisions.
- `TrackingController`, `Control` (``controller``): how a driving command becomes steering and acceleration.
- `StepMetrics`, `measure` (``metrics``) and `save_run_plot` (``plot``).
"""

from simulation.closed_loop import (
    DEFAULT_DURATION,
    Experiment,
    Graph,
    Outcome,
    RunResult,
    TickRecord,
    default_duration,
    goal_reached,
    simulate,
)
from simulation.controller import Control, TrackingController
from simulation.metrics import StepMetrics, measure
from simulation.plot import save_run_plot
from simulation.simulator import SimulationConfig, SimulationError, Simulator

__all__ = [
    "DEFAULT_DURATION",
    "Control",
    "Experiment",
    "Graph",
    "Outcome",
    "RunResult",
    "SimulationConfig",
    "SimulationError",
    "Simulator",
    "StepMetrics",
    "TickRecord",
    "TrackingController",
    "default_duration",
    "goal_reached",
    "measure",
    "save_run_plot",
    "simulate",
]
