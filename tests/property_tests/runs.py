"""Constructed closed-loop runs: the exact ticks a property must accept or reject."""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

from scenario_library.world import EgoState, Objects
from simulation import RunResult, StepMetrics, TickRecord
from simulation.closed_loop import Outcome

DT = 0.1


@dataclass(frozen=True, slots=True)
class Row:
    """One tick of a constructed run (only what the properties read)."""

    velocity: float = 10.0
    acceleration: float = 0.0
    behavior: str = "FollowEgoLane"
    lead_id: int | None = None
    lead_distance: float = math.inf
    ttc: float = math.inf
    over_limit: float = 0.0
    within_lanelet: int | None = 1
    on_road: bool = True
    collision: tuple[int, ...] = ()
    violations: tuple[str, ...] = ()
    x: float = 0.0
    situation: Mapping[str, Any] | None = None


def run_of(rows: Sequence[Row], outcome: Outcome = "duration", objects: Sequence[Objects] = ()) -> RunResult:
    """A `RunResult` whose ticks carry ``rows`` (0.1 s apart)."""
    ticks = []
    for step, row in enumerate(rows):
        metrics = StepMetrics(
            collision=row.collision,
            lead_id=row.lead_id,
            lead_distance=row.lead_distance,
            ttc=row.ttc,
            headway=math.inf,
            velocity=row.velocity,
            speed_limit=30.0,
            over_limit=row.over_limit,
            lanelets=(1,),
            within_lanelet=row.within_lanelet,
            on_road=row.on_road,
            within_lane=row.within_lanelet,
        )
        ego = EgoState(row.x, 0.0, 0.0, row.velocity, acceleration=row.acceleration)
        path = ("ROOT", row.behavior) if row.behavior else ()
        ticks.append(
            TickRecord(
                step * DT, step, path, metrics, ego, domain_violations=row.violations, situation=row.situation
            )
        )
    return RunResult("constructed", outcome, "constructed run", tuple(ticks), DT, 0.0, objects=tuple(objects))
