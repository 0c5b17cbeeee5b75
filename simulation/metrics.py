"""Per-step safety and comfort metrics of the ego: what the property tests and reports judge.

Collision (with whom), distance, time-to-collision and time headway to the closest object ahead in
the ego's lane, speed over the limit, and where the ego's full shape lies on the map.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

from scenario_library.network import RoadNetwork
from scenario_library.world import EgoState, Lead

__all__ = [
    "StepMetrics",
    "measure",
]


@dataclass(frozen=True, slots=True)
class StepMetrics:
    """Metrics of one step. Distances in m, times in s, speeds in m/s; ``inf`` where undefined.

    ``lanelets`` are the lanelets the ego's shape overlaps; ``within_lanelet`` is one lanelet that
    alone contains the full shape (``None`` if none does); ``within_lane`` one that contains it
    together with its predecessors and successors (``None`` while the ego straddles two lanes:
    passing from a lanelet to its successor is no lane change); ``on_road`` whether the
    overlapped lanelets together cover the shape.
    """

    collision: tuple[int, ...]
    lead_id: int | None
    lead_distance: float
    ttc: float
    headway: float
    velocity: float
    speed_limit: float
    over_limit: float
    lanelets: tuple[int, ...]
    within_lanelet: int | None
    on_road: bool
    within_lane: int | None

    @property
    def collided(self) -> bool:
        """Whether the ego touches any object."""
        return bool(self.collision)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready values (``inf`` becomes ``None``)."""

        def finite(value: float) -> float | None:
            return value if math.isfinite(value) else None

        return {
            "collision": list(self.collision),
            "lead_id": self.lead_id,
            "lead_distance": finite(self.lead_distance),
            "ttc": finite(self.ttc),
            "headway": finite(self.headway),
            "velocity": self.velocity,
            "speed_limit": finite(self.speed_limit),
            "over_limit": self.over_limit,
            "lanelets": list(self.lanelets),
            "within_lanelet": self.within_lanelet,
            "on_road": self.on_road,
            "within_lane": self.within_lane,
        }


def measure(
    network: RoadNetwork,
    ego: EgoState,
    collision: tuple[int, ...],
    lead: Lead | None,
    lanelets: tuple[int, ...] | None = None,
) -> StepMetrics:
    """The metrics of one step from the ego state, its collisions and its lead object; ``lanelets``
    are those the ego's outline overlaps where the caller has them (`World.ego_lanelets`)."""
    shape = ego.polygon()
    if lanelets is None:
        lanelets = network.lanelets_intersecting(shape)
    within = None
    for lanelet_id in lanelets:
        if network.polygon(lanelet_id).covers(shape):
            within = lanelet_id
            break
    on_road = within is not None or (bool(lanelets) and network.is_covered(shape, lanelets))
    lane = within
    if lane is None and on_road:
        lane = next((k for k in lanelets if network.lane_covers(k, shape)), None)
    limit = network.binding_speed_limit(lanelets, ego.x, ego.y, ego.heading)
    speed = abs(ego.velocity)
    return StepMetrics(
        collision=collision,
        lead_id=None if lead is None else lead.object_id,
        lead_distance=math.inf if lead is None else lead.distance,
        ttc=math.inf if lead is None else lead.ttc,
        headway=math.inf if lead is None else lead.headway,
        velocity=ego.velocity,
        speed_limit=limit,
        over_limit=max(0.0, speed - limit) if math.isfinite(limit) else 0.0,
        lanelets=lanelets,
        within_lanelet=within,
        on_road=on_road,
        within_lane=lane,
    )
