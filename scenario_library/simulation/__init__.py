"""Lightweight kinematic traffic simulator: ego, IDM/MOBIL agents, replay, walkers, closed-loop runs.

The public names are importable from here; they are loaded on first use, so that importing one
module of the package (``lanes`` from the environment model, say) does not import them all.

- `simulate`, `Experiment`, `RunResult`, `TickRecord` (``run``): closed-loop runs of a graph.
- `Simulator`, `SimulationConfig`, `SimulationError` (``simulator``): the world stepping.
- `TrackingController`, `Control` (``controller``): command execution.
- `VehicleParameters`, `VehicleState`, `BMW_320I` (``vehicle``): the ego's single-track model.
- `StepMetrics` (``metrics``), `save_run_plot` (``plot``), `lane_keeping_graph` (``lane_keeping``).
"""

from __future__ import annotations

import importlib
from typing import Any

_EXPORTS: dict[str, str] = {
    "simulate": "run",
    "Experiment": "run",
    "RunResult": "run",
    "TickRecord": "run",
    "Simulator": "simulator",
    "SimulationConfig": "simulator",
    "SimulationError": "simulator",
    "TrackingController": "controller",
    "Control": "controller",
    "VehicleParameters": "vehicle",
    "VehicleState": "vehicle",
    "BMW_320I": "vehicle",
    "StepMetrics": "metrics",
    "save_run_plot": "plot",
    "lane_keeping_graph": "lane_keeping",
}

__all__ = sorted(_EXPORTS)


def __getattr__(name: str) -> Any:
    module = _EXPORTS.get(name)
    if module is None:
        raise AttributeError(f"module 'scenario_library.simulation' has no attribute {name!r}")
    return getattr(importlib.import_module(f"scenario_library.simulation.{module}"), name)
