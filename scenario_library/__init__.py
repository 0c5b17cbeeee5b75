"""The world as data: CommonRoad scenarios, road network, routing, corridors, the environment model.

Everything here is plain data and geometry; it imports nothing else of the project, so the closed
loop (:mod:`simulation`) and the behaviors (:mod:`behaviors`) can both build on it. The CommonRoad
model in detail lives behind :mod:`scenario_library.commonroad`, the built-in scenarios behind
:mod:`scenario_library.library`.
"""

from scenario_library.boxes import (
    box_circle_overlap,
    box_corners,
    box_overlap,
    boxes_overlap,
    pairwise_overlaps,
)
from scenario_library.commands import (
    CommandError,
    CorridorCommand,
    DrivingCommand,
    ManeuverVariant,
    ObjectRole,
    PredictedObject,
    TrajectoryCommand,
    VirtualStop,
    corridor_command,
)
from scenario_library.commonroad import (
    Scenario,
    ScenarioFormatError,
    ScenarioWarning,
    ScenarioWriteError,
    read,
    read_bytes,
    to_bytes,
    write,
)
from scenario_library.corridor import (
    Corridor,
    CorridorError,
    LaneBand,
    follow_lane_corridor,
    lane_band,
    lane_change_corridor,
    lane_corridor,
    lane_sequence,
    two_lane_corridor,
)
from scenario_library.errors import ScenarioLibraryError
from scenario_library.geometry import FloatArray, GeometryError, Projection
from scenario_library.lane_frame import LANE_GAP, LaneFrame, LaneFrameError, LanePoints
from scenario_library.library import UnknownScenarioError, describe, load, names
from scenario_library.network import (
    DRIVABLE_EXCLUDED_TYPES,
    EmptyNetworkError,
    LanePosition,
    Locations,
    RoadNetwork,
    UnknownLaneletError,
)
from scenario_library.routing import (
    LaneStatus,
    NoRouteError,
    Route,
    RoutingError,
    goal_lanelets,
    plan_route,
    route_for_problem,
    start_lanelets,
)
from scenario_library.vehicle import (
    BMW_320I,
    VehicleLimitError,
    VehicleParameters,
    VehicleState,
    state_from_center,
    step,
)
from scenario_library.world import EgoState, Gap, Lead, Objects, TrackedObject, World

__all__ = [
    "BMW_320I",
    "DRIVABLE_EXCLUDED_TYPES",
    "LANE_GAP",
    "CommandError",
    "Corridor",
    "CorridorCommand",
    "CorridorError",
    "DrivingCommand",
    "EgoState",
    "EmptyNetworkError",
    "FloatArray",
    "Gap",
    "GeometryError",
    "LaneBand",
    "LaneFrame",
    "LaneFrameError",
    "LanePoints",
    "LanePosition",
    "LaneStatus",
    "Lead",
    "Locations",
    "ManeuverVariant",
    "NoRouteError",
    "ObjectRole",
    "Objects",
    "PredictedObject",
    "Projection",
    "RoadNetwork",
    "Route",
    "RoutingError",
    "Scenario",
    "ScenarioFormatError",
    "ScenarioLibraryError",
    "ScenarioWarning",
    "ScenarioWriteError",
    "TrackedObject",
    "TrajectoryCommand",
    "UnknownLaneletError",
    "UnknownScenarioError",
    "VehicleLimitError",
    "VehicleParameters",
    "VehicleState",
    "VirtualStop",
    "World",
    "box_circle_overlap",
    "box_corners",
    "box_overlap",
    "boxes_overlap",
    "corridor_command",
    "describe",
    "follow_lane_corridor",
    "goal_lanelets",
    "lane_band",
    "lane_change_corridor",
    "lane_corridor",
    "lane_sequence",
    "load",
    "names",
    "pairwise_overlaps",
    "plan_route",
    "read",
    "read_bytes",
    "route_for_problem",
    "start_lanelets",
    "state_from_center",
    "step",
    "to_bytes",
    "two_lane_corridor",
    "write",
]
