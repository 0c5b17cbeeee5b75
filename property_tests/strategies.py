"""Hypothesis strategies for random traffic scenarios inside an operational design domain.

`roads` draws a road (lanes, length, an optional bend, a speed limit, and the road features: an
on-ramp or a junction at its start, an exit or a parking lot at its end), `traffic` the road users
on it (IDM/MOBIL vehicles, the ODD's events: cut-ins, hard-braking leaders, stopped vehicles,
crossing pedestrians; vehicles and pedestrians crossing at a junction, parked cars and walkers in a
lot) and the ego (on the road, on an on-ramp, on a lot's access lane, or parked in a garage lot
before the road's start), `scenarios` both, built into the project's CommonRoad `Scenario`
model with a planning problem, so every generated scenario can be written as XML, read back equal
and replayed by anyone. Draws are ordered so that Hypothesis shrinks toward simple cases: one lane,
a straight road, the lowest limit, few and slow objects, no events, no road features.

Vehicles with a one-state trajectory are driven by IDM/MOBIL in the simulator; events are recorded
trajectories, replayed as they are (a cut-in does not wait for the ego).
"""

from __future__ import annotations

import math
import random
from collections.abc import Sequence
from dataclasses import dataclass, field
from itertools import repeat
from typing import Any, Literal, Protocol

import numpy as np
from hypothesis import strategies as st

from property_tests.odd import DEFAULT_ODD, URBAN_LIMIT, OperationalDesignDomain
from property_tests.properties import rss_safe_distance
from scenario_library.commonroad.model import (
    Interval,
    LaneletSet,
    Location,
    Obstacle,
    PlanningProblem,
    Rectangle,
    Scenario,
    State,
    unchecked,
)
from scenario_library.geometry import FloatArray, arc_lengths
from scenario_library.library.authoring import LANE_WIDTH, MapBuilder, Pose, RoadPath, Section, kmh

__all__ = [
    "ACCESS_STATION",
    "EGO_STATION",
    "RAMP_STATION",
    "TIME_STEP",
    "Actor",
    "ActorKind",
    "Draws",
    "EgoStart",
    "GeneratedScenario",
    "RoadSpec",
    "SeededDraws",
    "TrafficSpec",
    "build_scenario",
    "draw_road",
    "draw_traffic",
    "generated_scenarios",
    "has_garage_room",
    "roads",
    "scenarios",
    "seeded_scenario",
    "traffic",
]

TIME_STEP = 0.1
"""Time step (s) of every generated scenario: the simulator's and the built-ins' step."""

EGO_STATION = 30.0
"""Where the ego starts along the road (m): room behind it for followers."""

_VEHICLE_LENGTH, _VEHICLE_WIDTH = 4.5, 1.8
_PEDESTRIAN_SIZE = 0.6
_PEDESTRIAN_SPEED = 1.4
_FIRST_OBSTACLE_ID = 800

_EXIT_TAPER, _EXIT_AFTER = 150.0, 200.0
"""Lengths (m) of an exit's taper (where the exit lane runs beside the road) and of the road after it."""
_EXIT_RAMP_RADIUS, _EXIT_RAMP_DEGREES, _EXIT_RAMP_STRAIGHT = 300.0, -15.0, 120.0
_EXIT_RAMP_LIMIT = 80.0
"""Speed limit (km/h) of an exit ramp, or the road's if that is lower."""
_HIDDEN_OFFSET = 30.0
"""How far (m) right of the road an emerging vehicle waits, out of sight, before it comes into view."""

_RAMP_BEFORE = 100.0
"""Length (m) of the through road before an on-ramp's acceleration lane (traffic coming from behind)."""
_RAMP_STRAIGHT, _RAMP_RADIUS, _RAMP_DEGREES = 80.0, 400.0, 12.0
"""The on-ramp: a straight at ``_RAMP_DEGREES`` to the road, then a bend of ``_RAMP_RADIUS`` onto it
(the built-in ``highway_merge``'s ramp)."""
_RAMP_LIMIT = 80.0
"""Speed limit (km/h) of an on-ramp, or the road's if that is lower."""
RAMP_STATION = 20.0
"""Where an ego starting on an on-ramp starts along it (m)."""
_BOX = 2 * LANE_WIDTH
"""Length (m) of a junction's box along the road: the crossing road's two lanes."""
_CROSS_APPROACH = 150.0
"""Length (m) of the crossing road's arms on either side of a junction."""
_ACCESS = 60.0
"""Length (m) of a parking lot's access lane (it continues the road's right lane)."""
ACCESS_STATION = 15.0
"""Where an ego starting on a parking lot's access lane starts along it (m)."""
_LOT_DEPTH, _LOT_HALF, _SPOT_PITCH, _SPOTS_PER_ROW = 30.0, 18.0, 3.0, 5
"""A lot as the built-in ``paper_route``'s: 30 m deep, 36 m wide, two rows of five 3 m spots either
side of an 8 m aisle that continues the access lane."""
_LOT_WALK_SPEED = 1.2
_WALK = 7.0 + _LOT_HALF + 1.0
"""How far (m) a walker crossing a lot walks: from between the right row's cars across the aisle to
a metre past the lot's far edge, where it is in nobody's way."""

ActorKind = Literal[
    "vehicle",
    "stopped",
    "braking",
    "cut_in",
    "pedestrian",
    "emerging",
    "crossing",
    "parked",
    "walker",
    "merging",
]
EgoStart = Literal["road", "ramp", "access", "garage"]


@dataclass(frozen=True, slots=True)
class RoadSpec:
    """A one-way road: ``lanes`` parallel lanes, ``length`` metres, an optional bend of ``radius``
    metres turning ``bend`` degrees (left if positive) in its middle, a speed limit in km/h.

    With ``exit`` an exit lane opens on the right at ``length`` and runs beside the road for a taper
    before it leaves on a ramp, where the goal is; the road goes on past the taper.

    Before those ``length`` metres the road may have an ``on_ramp``: after `_RAMP_BEFORE` metres a
    ramp joins from the right into an acceleration lane of ``on_ramp`` metres that ends (lanelet
    type ``accessRamp`` with the road's right lane as its left neighbour, as in the built-in
    ``highway_merge``); or a ``junction``: ``junction`` metres ahead of the ego's start the road
    crosses a two-way road of one lane each way signed as the road (a crossing road's own limit
    would not bind the ego in the box: `RoadNetwork.binding_speed_limit`), a CommonRoad
    intersection whose incomings are the road's lanes and the crossing road's arms, the ego's
    incoming signed yield (205, the crossing road priority, 306) or, with ``right_before_left``,
    neither (the built-in ``urban_intersection`` and ``right_before_left``). With ``parking_limit``
    (km/h) the road's right lane goes on into an access lane of `_ACCESS` metres signed so,
    ending at a parking lot (a lanelet of type ``parking`` not linked by successors, as the
    built-in ``paper_route``'s); the other lanes end.
    """

    lanes: int
    length: float
    speed_limit: float
    radius: float | None = None
    bend: float = 0.0
    exit: bool = False
    on_ramp: float | None = None
    junction: float | None = None
    right_before_left: bool = False
    parking_limit: float | None = None

    @property
    def prefix(self) -> float:
        """Length (m) of the through road before its ``length`` metres: an on-ramp's, a junction's."""
        if self.on_ramp is not None:
            return _RAMP_BEFORE + self.on_ramp
        if self.junction is not None:
            return self.junction_station + _BOX
        return 0.0

    @property
    def junction_station(self) -> float:
        """Where (m along the road) a junction's box begins."""
        return EGO_STATION + (self.junction or 0.0)

    @property
    def shift(self) -> int:
        """Lane offset of the road's right lane: 1 where an exit or acceleration lane lies at 0."""
        return 1 if self.exit or self.on_ramp is not None else 0

    @property
    def total_length(self) -> float:
        """Length (m) of the through road: before it an on-ramp's or junction's part, with an exit
        the taper and the road after it too (a parking lot's access is not part of it)."""
        return self.prefix + self.length + (_EXIT_TAPER + _EXIT_AFTER if self.exit else 0.0)

    @property
    def highway(self) -> bool:
        """Roads signed 80 km/h and faster are highway lanelets."""
        return self.speed_limit >= 80.0


@dataclass(frozen=True, slots=True)
class Actor:
    """One road user: where it starts (lane, station), its speed, and what it does.

    ``vehicle`` is driven by IDM/MOBIL; ``stopped`` stands; ``braking`` drives at ``speed`` and
    brakes at ``deceleration`` from ``start`` seconds to a standstill; ``cut_in`` changes from its
    lane into ``target_lane`` from ``start`` seconds (starting far enough ahead to be the gap ahead of
    the ego then, however fast the ego went); a ``pedestrian`` crosses the road from the
    right edge at ``station`` from ``start`` seconds; an ``emerging`` vehicle waits out of sight
    beside the road (a hidden driveway) and from ``start`` seconds stands in lane ``lane`` at
    ``station``, at least ``gap`` seconds ahead of the ego at the speed it drives then (the
    station assumes the ego went at the limit, or its initial speed if faster). At a junction a
    ``crossing`` vehicle drives the crossing road from the ego's right (``lane`` 0) or left (1) at
    ``speed`` from ``station`` along its arm; in a parking lot a ``parked`` car stands in spot
    ``lane`` and a ``walker`` crosses the aisle level with spot ``lane`` from ``start`` seconds.
    A ``merging`` vehicle comes up the on-ramp at ``speed`` and from ``start`` seconds changes
    from the acceleration lane into the road's right lane (lane 0) at ``station`` along the road,
    ahead of the furthest the ego can be by then (a cut-in from the ramp; it does not wait).
    """

    kind: ActorKind
    lane: int
    station: float
    speed: float
    start: float = 0.0
    deceleration: float = 0.0
    target_lane: int = 0
    gap: float = 0.0


@dataclass(frozen=True, slots=True)
class TrafficSpec:
    """The ego's lane and speed and every other road user (speeds are written to the micrometre per
    second; the ODD parameters are the values drawn)."""

    ego_lane: int
    ego_speed: float
    actors: tuple[Actor, ...] = ()
    ego_share: float | None = None
    """The share of the limit ``ego_speed`` was drawn as (the ODD parameter), if drawn so."""
    ego_start: EgoStart = "road"
    """Where the ego starts: in lane ``ego_lane`` of the road, on its on-ramp (`RAMP_STATION`), on
    its parking lot's access lane (`ACCESS_STATION`) or parked in spot ``start_spot`` of the
    garage lot before the road (at rest); off the road, ``ego_lane`` is the lane the events were
    placed by."""
    goal_spot: int | None = None
    """On a road ending at a parking lot, the spot (0-9) the goal lies in."""
    start_spot: int | None = None
    """On a garage start, the spot (0-9) the ego stands in, nose in."""


@dataclass(frozen=True, slots=True)
class GeneratedScenario:
    """A generated scenario with the ODD parameters it was drawn from (for coverage and reports)."""

    scenario: Scenario
    road: RoadSpec
    traffic: TrafficSpec
    parameters: dict[str, float] = field(default_factory=dict)

    def __repr__(self) -> str:
        """The call that builds it again: a counterexample can be pasted back as code."""
        return f"build_scenario({self.road!r}, {self.traffic!r})"


class Draws(Protocol):
    """Where generation takes its choices from: Hypothesis (which then shrinks them) or a seed."""

    def integer(self, low: int, high: int) -> int:
        """An integer in ``[low, high]`` (shrinks toward ``low``)."""
        ...

    def real(self, low: float, high: float) -> float:
        """A float in ``[low, high]`` (shrinks toward ``low``)."""
        ...

    def optional_integer(self, low: int, high: int) -> int | None:
        """``None`` or an integer in ``[low, high]`` (shrinks toward ``None``)."""
        ...

    def count(self, low: int, high: int) -> int:
        """How many objects follow, each drawn by the same choices: an integer in ``[low, high]``
        (a shrinker may drop one object's choices with it)."""
        ...


@dataclass(frozen=True, slots=True)
class _HypothesisDraws:
    data: st.DrawFn

    def integer(self, low: int, high: int) -> int:
        return self.data(st.integers(low, high))

    def real(self, low: float, high: float) -> float:
        return self.data(st.floats(low, high))

    def optional_integer(self, low: int, high: int) -> int | None:
        return self.data(st.none() | st.integers(low, high))

    def count(self, low: int, high: int) -> int:
        return self.data(st.integers(low, high))


@dataclass(frozen=True, slots=True)
class SeededDraws:
    """Choices from a seeded generator: campaigns name every run by its seed and can redo it."""

    rng: random.Random

    @staticmethod
    def of(seed: int) -> SeededDraws:
        """The draws of run ``seed``."""
        return SeededDraws(random.Random(seed))

    def integer(self, low: int, high: int) -> int:
        return self.rng.randint(low, high)

    def real(self, low: float, high: float) -> float:
        return self.rng.uniform(low, high)

    def optional_integer(self, low: int, high: int) -> int | None:
        return None if self.rng.random() < 0.5 else self.rng.randint(low, high)

    def count(self, low: int, high: int) -> int:
        return self.rng.randint(low, high)


def draw_road(draws: Draws, odd: OperationalDesignDomain = DEFAULT_ODD) -> RoadSpec:
    """A road inside ``odd``: lanes, length, speed limit (5 km/h steps), an optional bend, an
    optional exit."""
    lanes = draws.integer(int(odd.lanes.low), int(odd.lanes.high))
    length = draws.integer(int(odd.road_length.low // 50), int(odd.road_length.high // 50)) * 50.0
    limit = 5.0 * draws.integer(math.ceil(odd.speed_limit.low / 5), int(odd.speed_limit.high // 5))
    radius: float | None = None
    bend = 0.0
    if odd.curves:
        drawn = draws.optional_integer(int(odd.curve_radius.low), int(odd.curve_radius.high))
        radius = None if drawn is None else float(drawn)
    if radius is not None:
        # The bend takes at most a third of the road; its sign picks the direction.
        widest = int(min(math.degrees(length / 3.0 / (radius + odd.lanes.high * LANE_WIDTH)), 90.0))
        bend = float(draws.integer(-widest, widest))
        if bend == 0.0:
            radius = None
    with_exit = odd.exits > 0 and draws.integer(1 if odd.every_event else 0, 1) == 1
    # The road features: every draw is behind its ODD switch, so an ODD without them draws exactly
    # a plain road's choices, and each draw shrinks toward no feature. A feature's switch is drawn
    # whether the road can have it or not (a junction or lot only below 80 km/h, an on-ramp only
    # without a junction, a lot only without an exit): the choices after it stay where they are
    # while the limit shrinks.
    least = 1 if odd.every_feature else 0
    urban = limit < URBAN_LIMIT
    on_ramp: float | None = None
    junction: float | None = None
    right_before_left = False
    parking: float | None = None
    if _feature(odd, odd.on_ramps) and draws.integer(least, 1) == 1:
        r = odd.on_ramp_length
        on_ramp = 10.0 * draws.integer(math.ceil(r.low / 10), int(r.high // 10))
    if _feature(odd, odd.junctions) and draws.integer(least, 1) == 1:
        r = odd.junction_distance
        drawn_distance = 10.0 * draws.integer(math.ceil(r.low / 10), int(r.high // 10))
        drawn_rule = draws.integer(0, 1) == 1
        if urban:  # a junction goes first: an urban road has one where both were drawn
            junction, right_before_left, on_ramp = drawn_distance, drawn_rule, None
    if _feature(odd, odd.parking_lots) and draws.integer(least, 1) == 1:
        r = odd.parking_speed_limit
        drawn_limit = 5.0 * draws.integer(math.ceil(r.low / 5), int(r.high // 5))
        if urban and not with_exit:
            parking = drawn_limit
    return RoadSpec(
        lanes, length, limit, radius, bend, with_exit, on_ramp, junction, right_before_left, parking
    )


def draw_traffic(draws: Draws, road: RoadSpec, odd: OperationalDesignDomain = DEFAULT_ODD) -> TrafficSpec:
    """The ego and the road users on ``road``, by the ODD's density, speeds and events."""
    limit = kmh(road.speed_limit)
    usable = road.total_length - 60.0
    ego_lane = draws.integer(0, road.lanes - 1)
    least = 1 if odd.every_feature else 0
    ego_start: EgoStart = "road"
    own_limit = limit  # the limit where the ego starts
    # Drawn whenever the ODD allows the feature, so the choices after them stay put while a
    # road's feature shrinks away.
    if _feature(odd, odd.on_ramps) and draws.integer(least, 1) == 1 and road.on_ramp is not None:
        ego_start, own_limit = "ramp", kmh(min(road.speed_limit, _RAMP_LIMIT))
    if _feature(odd, odd.parking_lots) and draws.integer(least, 1) == 1 and road.parking_limit is not None:
        ego_start, own_limit = "access", kmh(road.parking_limit)
    if ego_start != "road":
        ego_lane = 0  # the lane the ego merges into, or the one the lot continues
    share = draws.real(odd.ego_speed.low, odd.ego_speed.high)
    ego_speed = own_limit * share
    reach = max(ego_speed, limit)  # the ego goes no faster: events placed by it stay ahead of the ego
    density = draws.real(odd.density.low, odd.density.high)
    count = min(odd.max_vehicles, int(density * road.lanes * usable / 100.0))
    actors: list[Actor] = []
    for _ in range(draws.count(0, count)):
        lane = draws.integer(0, road.lanes - 1)
        station = float(draws.integer(0, int(usable)))
        speed = _down(limit * draws.real(odd.traffic_speed.low, odd.traffic_speed.high))
        actors.append(Actor("vehicle", lane, station, speed))
    for _ in range(_count(draws, odd, odd.stopped_vehicles)):
        station = float(draws.integer(int(EGO_STATION) + 40, int(usable)))
        actors.append(Actor("stopped", draws.integer(0, road.lanes - 1), station, 0.0))
    for _ in range(_count(draws, odd, odd.hard_braking_leaders)):
        gap = float(draws.integer(0, 60))
        speed = _down(limit * draws.real(odd.traffic_speed.low, odd.traffic_speed.high))
        deceleration = round(draws.real(odd.hard_braking.low, odd.hard_braking.high), 2)
        start = round(draws.real(0.5, odd.duration / 2), 1)
        safe = _VEHICLE_LENGTH + rss_safe_distance(ego_speed, speed) + 1.0
        actors.append(Actor("braking", ego_lane, EGO_STATION + safe + gap, speed, start, deceleration))
    # Counted on a single lane too, where none can cut in: the choices after it stay where they
    # are while a road's lanes shrink to one.
    cut_ins = _count(draws, odd, odd.cut_ins)
    for _ in range(cut_ins if road.lanes > 1 else 0):
        sides = [k for k in range(road.lanes) if abs(k - ego_lane) == 1]
        lane = sides[draws.integer(0, len(sides) - 1)]
        gap = float(draws.integer(5, 40))
        speed = round(max(ego_speed, 1.0) * draws.real(1.0, 1.3), 2)
        start = round(draws.real(0.5, odd.duration / 2), 1)
        # ``gap`` bumper to bumper when it starts, ahead of the furthest the ego can be by then
        station = EGO_STATION + _VEHICLE_LENGTH + gap + max(reach - speed, 0.0) * start
        actors.append(Actor("cut_in", lane, station, speed, start, target_lane=ego_lane))
    for _ in range(_count(draws, odd, odd.crossing_pedestrians)):
        station = float(draws.integer(int(EGO_STATION) + 30, int(usable)))
        start = round(draws.real(0.0, odd.duration / 2), 1)
        actors.append(Actor("pedestrian", 0, station, _PEDESTRIAN_SPEED, start))
    for _ in range(_count(draws, odd, odd.emerging_vehicles)):
        start = round(draws.real(0.5, odd.duration / 2), 1)
        gap = round(draws.real(odd.emerging_gap.low, odd.emerging_gap.high), 2)
        station = round(EGO_STATION + _VEHICLE_LENGTH + reach * (start + gap), 2)
        if station < usable and not _at_junction(road, station):
            actors.append(Actor("emerging", 0, station, 0.0, start, gap=gap))
    actors.extend(_junction_traffic(draws, road, odd, ego_speed, limit))
    goal_spot: int | None = None
    if road.parking_limit is not None:
        goal_spot = draws.integer(0, 2 * _SPOTS_PER_ROW - 1)
        actors.extend(_lot_traffic(draws, odd, goal_spot))
    # Off the road the ego overlaps no lane's actors; its lane's RSS rule is for an ego in the lane.
    kept = _apart(actors, ego_lane if ego_start == "road" else -1, ego_speed)
    # A garage start and vehicles off an on-ramp are drawn last, so that every choice before them
    # stays where it was (a seed's road users are the same with and without them) and they shrink
    # away alone. A road has room for at most one of them.
    if _feature(odd, odd.garage_starts) and draws.integer(least, 1) == 1 and has_garage_room(road):
        start_spot = draws.integer(0, 2 * _SPOTS_PER_ROW - 1)
        kept += _lot_traffic(draws, odd, start_spot, parked_in=True)
        return TrafficSpec(ego_lane, 0.0, tuple(kept), None, "garage", None, start_spot)
    if _feature(odd, odd.on_ramps) and road.on_ramp is not None and ego_start == "road":
        kept += _apart_from(kept, _ramp_traffic(draws, road, odd, ego_speed, reach, limit))
    return TrafficSpec(ego_lane, ego_speed, tuple(kept), share, ego_start, goal_spot)


def _ramp_traffic(
    draws: Draws, road: RoadSpec, odd: OperationalDesignDomain, ego_speed: float, reach: float, limit: float
) -> list[Actor]:
    """Vehicles coming off the on-ramp into the road's right lane ahead of the ego, each at a
    drawn station of the acceleration lane and gap, as fast as the ego or faster (up to the limit),
    their change done 3 s later before the lane ends; one that cannot be so placed is left out."""
    assert road.on_ramp is not None
    ramp = _RAMP_STRAIGHT + _RAMP_RADIUS * math.radians(_RAMP_DEGREES)
    actors: list[Actor] = []
    for _ in range(draws.count(0, odd.ramp_vehicles)):
        gap = float(draws.integer(5, 40))
        speed = _down(min(max(ego_speed, 1.0) * draws.real(1.0, 1.3), limit))
        last = int(_RAMP_BEFORE + road.on_ramp - _VEHICLE_LENGTH - _MERGE_TIME * speed)
        first = int(_RAMP_BEFORE) + 10
        at = float(draws.integer(first, max(first, last)))
        start = round(max((at - EGO_STATION - _VEHICLE_LENGTH - gap) / max(reach, 1.0), 0.5), 1)
        if last >= first and at - speed * start >= _RAMP_BEFORE - ramp + RAMP_STATION:
            actors.append(Actor("merging", 0, at, speed, start))
    return actors


_MERGE_TIME = 3.0
"""Seconds a vehicle takes to change lanes (a cut-in, one coming off the on-ramp)."""


def _apart_from(kept: list[Actor], added: list[Actor]) -> list[Actor]:
    """The ``added`` vehicles off the ramp that do not merge where another of them does (their
    changes 10 m apart at least); the road's own users are on other lanelets until then."""
    placed: list[float] = [a.station for a in kept if a.kind == "merging"]
    chosen = []
    for actor in added:
        if all(abs(actor.station - other) >= 10.0 for other in placed):
            placed.append(actor.station)
            chosen.append(actor)
    return chosen


def has_garage_room(road: RoadSpec) -> bool:
    """Whether a garage lot fits before ``road``'s start: an urban road with no on-ramp or
    junction there and no parking lot at its end (a scenario has one lot at most)."""
    return (
        road.speed_limit < URBAN_LIMIT
        and road.on_ramp is None
        and road.junction is None
        and road.parking_limit is None
    )


def _at_junction(road: RoadSpec, station: float, margin: float = 10.0) -> bool:
    """Whether ``station`` lies within ``margin`` of a junction's box: an emerging vehicle waiting
    there would wait on the crossing road, in sight."""
    start = road.junction_station
    return road.junction is not None and start - margin < station < start + _BOX + margin


def _junction_traffic(
    draws: Draws, road: RoadSpec, odd: OperationalDesignDomain, ego_speed: float, limit: float
) -> list[Actor]:
    """Vehicles on a junction's crossing road, timed to arrive about when the ego does (from the
    right only where the right goes first: one from the left would not yield either), and
    pedestrians crossing the road in the junction's box."""
    if road.junction is None:
        return []
    actors: list[Actor] = []
    least = 1 if odd.every_feature else 0
    arrival = road.junction / max(0.5 * (ego_speed + limit), 1.0)  # the ego's, roughly
    centre = _CROSS_APPROACH + 0.5 * road.lanes * LANE_WIDTH  # along an arm, to the road's middle
    for _ in range(draws.count(least if odd.crossing_vehicles > 0 else 0, odd.crossing_vehicles)):
        side = 0 if road.right_before_left else draws.integer(0, 1)
        drawn = draws.integer(math.ceil(odd.crossing_speed.low), int(odd.crossing_speed.high))
        speed = kmh(min(float(drawn), road.speed_limit))  # within the crossing road's limit
        lag = round(draws.real(-4.0, 4.0), 1)
        station = round(min(max(centre - speed * (arrival + lag), 0.0), _CROSS_APPROACH - 10.0), 2)
        actors.append(Actor("crossing", side, station, round(speed, 6)))
    for _ in range(draws.count(least if odd.junction_pedestrians > 0 else 0, odd.junction_pedestrians)):
        start = round(draws.real(0.0, odd.duration / 2), 1)
        actors.append(Actor("pedestrian", 0, road.junction_station + 1.0, _PEDESTRIAN_SPEED, start))
    return actors


def _lot_traffic(
    draws: Draws, odd: OperationalDesignDomain, goal_spot: int, parked_in: bool = False
) -> list[Actor]:
    """Parked cars in spots other than the goal's or the ego's (a spot drawn twice stays one car),
    and walkers crossing the lot's aisle (from the right row: none from the spot the ego is
    ``parked_in``, where it would start inside the ego)."""
    actors: list[Actor] = []
    taken = {goal_spot}
    for _ in range(draws.count(0, odd.parked_vehicles)):
        spot = draws.integer(0, 2 * _SPOTS_PER_ROW - 1)
        if spot not in taken:
            taken.add(spot)
            actors.append(Actor("parked", spot, 0.0, 0.0))
    least = 1 if odd.every_feature else 0
    for _ in range(draws.count(least if odd.lot_pedestrians > 0 else 0, odd.lot_pedestrians)):
        spot = draws.integer(0, _SPOTS_PER_ROW - 1)
        start = round(draws.real(0.0, odd.duration / 2), 1)
        if not (parked_in and spot == goal_spot):
            actors.append(Actor("walker", spot, 0.0, _LOT_WALK_SPEED, start))
    return actors


def roads(odd: OperationalDesignDomain = DEFAULT_ODD) -> st.SearchStrategy[RoadSpec]:
    """Roads inside ``odd`` (see `draw_road`), shrinking toward one straight lane at the lowest limit."""
    return st.composite(lambda data: draw_road(_HypothesisDraws(data), odd))()


def traffic(road: RoadSpec, odd: OperationalDesignDomain = DEFAULT_ODD) -> st.SearchStrategy[TrafficSpec]:
    """The ego and the road users on ``road`` (see `draw_traffic`), shrinking toward few, slow ones."""
    return st.composite(lambda data: draw_traffic(_HypothesisDraws(data), road, odd))()


def seeded_scenario(seed: int, odd: OperationalDesignDomain = DEFAULT_ODD) -> GeneratedScenario:
    """The scenario of campaign run ``seed``: the same drawing rules, choices from a seeded generator.

    Examples
    --------
    >>> seeded_scenario(7).scenario == seeded_scenario(7).scenario
    True
    """
    draws = SeededDraws.of(seed)
    road = draw_road(draws, odd)
    return build_scenario(road, draw_traffic(draws, road, odd), odd)


def _feature(odd: OperationalDesignDomain, most: int) -> bool:
    """Whether ``odd`` lets a road have a feature it allows ``most`` of: a focused event slice
    (``every_event``) keeps to plain roads unless it asks for the features too (``every_feature``)."""
    return most > 0 and (odd.every_feature or not odd.every_event)


def _count(draws: Draws, odd: OperationalDesignDomain, most: int) -> int:
    """How many of an event happen: up to ``most``, at least one if the ODD wants every event."""
    return draws.count(1 if odd.every_event and most > 0 else 0, most)


def _down(value: float) -> float:
    """``value`` rounded down to the centimetre: short files, and a share of a limit stays below it."""
    return math.floor(value * 100.0) / 100.0


def _apart(actors: list[Actor], ego_lane: int, ego_speed: float) -> list[Actor]:
    """Actors that do not start overlapping the ego or each other (later ones give way), and no
    vehicle ahead in the ego's lane closer than the RSS safe distance: every scenario starts in a
    state the ego is not already responsible for (a cut-in makes it unsafe later, by design)."""
    kept: list[Actor] = []
    taken = [(ego_lane, EGO_STATION)]
    for actor in actors:
        if actor.kind in ("emerging", "crossing", "parked", "walker"):
            kept.append(actor)  # out of sight at the start, or off the road's lanes
            continue
        if actor.kind != "pedestrian" and any(
            lane == actor.lane and abs(station - actor.station) < _VEHICLE_LENGTH + 2.0
            for lane, station in taken
        ):
            continue
        if actor.kind != "pedestrian" and actor.lane == ego_lane and actor.station > EGO_STATION:
            gap = actor.station - EGO_STATION - _VEHICLE_LENGTH
            if gap < rss_safe_distance(ego_speed, actor.speed) + 1.0:
                continue
        kept.append(actor)
        if actor.kind != "pedestrian":
            taken.append((actor.lane, actor.station))
    return kept


def generated_scenarios(
    odd: OperationalDesignDomain = DEFAULT_ODD,
) -> st.SearchStrategy[GeneratedScenario]:
    """Roads and traffic inside ``odd``, built, with the parameters they were drawn from."""
    return roads(odd).flatmap(
        lambda road: traffic(road, odd).map(lambda spec: build_scenario(road, spec, odd))
    )


def scenarios(odd: OperationalDesignDomain = DEFAULT_ODD) -> st.SearchStrategy[Scenario]:
    """CommonRoad scenarios with a planning problem inside ``odd`` (see the module docstring)."""
    return generated_scenarios(odd).map(lambda generated: generated.scenario)


@dataclass(frozen=True, slots=True)
class _LaneLine:
    """A lane's centre line with its arc lengths, for poses at many stations at once."""

    points: FloatArray
    stations: FloatArray

    @staticmethod
    def of(paths: Sequence[RoadPath], lane: int, lateral: float = 0.0) -> _LaneLine:
        """Lane ``lane``'s centre line along consecutive ``paths`` (one road's sections)."""
        offset = (lane + 0.5) * LANE_WIDTH + lateral
        pieces = [paths[0].points(offset)] + [path.points(offset)[1:] for path in paths[1:]]
        points = np.vstack(pieces)
        return _LaneLine(points, arc_lengths(points))

    def at(self, s: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray]:
        """``x``, ``y`` and heading at stations ``s`` (clipped to the line)."""
        s = np.clip(s, 0.0, self.stations[-1])
        x = np.interp(s, self.stations, self.points[:, 0])
        y = np.interp(s, self.stations, self.points[:, 1])
        ahead = np.clip(s + 0.5, 0.0, self.stations[-1])
        behind = np.clip(s - 0.5, 0.0, self.stations[-1])
        dx = np.interp(ahead, self.stations, self.points[:, 0]) - np.interp(
            behind, self.stations, self.points[:, 0]
        )
        dy = np.interp(ahead, self.stations, self.points[:, 1]) - np.interp(
            behind, self.stations, self.points[:, 1]
        )
        return x, y, np.arctan2(dy, dx)


def _reference(road: RoadSpec, start: Pose) -> RoadPath:
    """The road's ``length`` metres from ``start``: straight, or with its bend in the middle."""
    path = RoadPath(start)
    if road.radius is None or road.bend == 0.0:
        return path.straight(road.length, step=10.0)
    arc = math.radians(abs(road.bend)) * road.radius
    before = (road.length - arc) / 2.0
    return path.straight(before, step=10.0).turn(road.radius, road.bend, step=2.0).straight(before, step=10.0)


def _state(step: int, x: float, y: float, heading: float, speed: float) -> State:
    return State(
        time_step=step,
        position=np.array([round(x, 6), round(y, 6)]),
        orientation=round(heading, 6),
        velocity=round(speed, 6),
    )


def _states(rows: Sequence[tuple[float, float, float, float]]) -> list[State]:
    """``[_state(k, *row) for k, row in enumerate(rows)]``, built a field at a time without the
    per-state checks (`unchecked`): the points are made read-only ``(2,)`` float arrays here, the
    quantities are rounded floats, so there is nothing to check. A recorded actor has a state per
    time step. Agreement test: ``tests/property_tests/test_strategies.py``."""
    n = len(rows)
    points = []
    for x, y, _, _ in rows:
        point = np.array([round(x, 6), round(y, 6)])
        point.flags.writeable = False
        points.append(point)
    absent = repeat(None)
    return unchecked(
        State,
        n,
        range(n),
        points,
        [round(heading, 6) for _, _, heading, _ in rows],
        [round(speed, 6) for _, _, _, speed in rows],
        absent,
        absent,
        absent,
        absent,
        absent,
        absent,
        repeat(()),
    )


def _recorded(
    obstacle_id: int, kind: str, size: tuple[float, float], rows: Sequence[tuple[float, float, float, float]]
) -> Obstacle:
    states = _states(rows)
    return Obstacle(
        obstacle_id=obstacle_id,
        kind="dynamic",
        obstacle_type=kind,
        shape=Rectangle(length=size[0], width=size[1]),
        initial_state=states[0],
        trajectory=tuple(states[1:]),
    )


def _profile(actor: Actor, steps: int) -> tuple[FloatArray, FloatArray]:
    """Stations and speeds over ``steps + 1`` samples of a braking or cut-in actor."""
    times = np.arange(steps + 1) * TIME_STEP
    if actor.kind == "braking":
        braking = np.clip(times - actor.start, 0.0, None)
        stop = actor.speed / actor.deceleration if actor.deceleration > 0 else math.inf
        speed = np.where(
            times < actor.start, actor.speed, np.maximum(actor.speed - actor.deceleration * braking, 0.0)
        )
        moved = np.minimum(braking, stop)
        station = (
            actor.station
            + actor.speed * np.minimum(times, actor.start)
            + actor.speed * moved
            - 0.5 * actor.deceleration * moved**2
        )
        return np.asarray(station, dtype=np.float64), np.asarray(speed, dtype=np.float64)
    station = np.asarray(actor.station + actor.speed * times, dtype=np.float64)
    return station, np.full(steps + 1, actor.speed, dtype=np.float64)


def _obstacle(obstacle_id: int, actor: Actor, layout: _Layout, steps: int) -> Obstacle:
    size = (_VEHICLE_LENGTH, _VEHICLE_WIDTH)
    lines = layout.lines
    if actor.kind == "parked":
        spot = layout.spots[actor.lane]
        return Obstacle(
            obstacle_id=obstacle_id,
            kind="static",
            obstacle_type="parkedVehicle",
            shape=Rectangle(length=size[0], width=size[1]),
            initial_state=_state(0, spot.x, spot.y, spot.heading, 0.0),
        )
    if actor.kind == "crossing":
        line = layout.crossing[actor.lane]
        end = float(line.stations[-1]) - _VEHICLE_LENGTH
        count = min(steps, max(1, int((end - actor.station) / (actor.speed * TIME_STEP))))
        stations = actor.station + actor.speed * TIME_STEP * np.arange(count + 1, dtype=np.float64)
        x, y, h = line.at(stations)
        rows = [(float(x[k]), float(y[k]), float(h[k]), actor.speed) for k in range(count + 1)]
        return _recorded(obstacle_id, "car", size, rows)
    if actor.kind == "walker":
        aisle = layout.aisle
        assert aisle is not None
        walk = aisle.ahead(3.0 + (actor.lane + 0.5) * _SPOT_PITCH, -7.0)
        heading = aisle.heading + math.pi / 2
        rows = []
        lateral = 0.0
        for k in range(steps + 1):
            moving = k * TIME_STEP >= actor.start and lateral < _WALK
            point = walk.ahead(0.0, lateral)
            rows.append((point.x, point.y, heading, actor.speed if moving else 0.0))
            if moving:
                lateral += actor.speed * TIME_STEP
        return _recorded(obstacle_id, "pedestrian", (_PEDESTRIAN_SIZE, _PEDESTRIAN_SIZE), rows)
    if actor.kind in ("vehicle", "stopped"):
        x, y, h = lines[actor.lane].at(np.array([actor.station, actor.station + actor.speed * TIME_STEP]))
        if actor.kind == "stopped":
            return Obstacle(
                obstacle_id=obstacle_id,
                kind="static",
                obstacle_type="parkedVehicle",
                shape=Rectangle(length=size[0], width=size[1]),
                initial_state=_state(0, float(x[0]), float(y[0]), float(h[0]), 0.0),
            )
        rows = [(float(x[k]), float(y[k]), float(h[k]), actor.speed) for k in range(2)]
        return _recorded(obstacle_id, "car", size, rows)
    if actor.kind == "emerging":
        x, y, h = lines[actor.lane].at(np.array([actor.station]))
        hx = float(x[0]) + _HIDDEN_OFFSET * math.sin(float(h[0]))
        hy = float(y[0]) - _HIDDEN_OFFSET * math.cos(float(h[0]))
        shown = (float(x[0]), float(y[0]), float(h[0]), 0.0)
        hidden = (hx, hy, float(h[0]), 0.0)
        rows = [shown if k * TIME_STEP >= actor.start else hidden for k in range(steps + 1)]
        return _recorded(obstacle_id, "car", size, rows)
    if actor.kind == "pedestrian":
        across = len(lines) * LANE_WIDTH + 4.0
        times = np.arange(steps + 1) * TIME_STEP
        walked = np.clip(times - actor.start, 0.0, None) * actor.speed - 2.0
        base = lines[0].at(np.array([actor.station]))
        heading = float(base[2][0]) + math.pi / 2
        x0 = float(base[0][0]) - (0.5 * LANE_WIDTH) * math.cos(heading)
        y0 = float(base[1][0]) - (0.5 * LANE_WIDTH) * math.sin(heading)
        offsets = np.minimum(walked, across)
        moving = (times >= actor.start) & (walked < across)  # from the kerb 2 m off the road to the far side
        rows = [
            (
                x0 + d * math.cos(heading),
                y0 + d * math.sin(heading),
                heading,
                actor.speed if walking else 0.0,
            )
            for d, walking in zip(offsets, moving, strict=True)
        ]
        return _recorded(obstacle_id, "pedestrian", (_PEDESTRIAN_SIZE, _PEDESTRIAN_SIZE), rows)
    if actor.kind == "merging":
        return _merging(obstacle_id, actor, layout, steps, size)
    station, speed = _profile(actor, steps)
    if actor.kind == "braking":
        x, y, h = lines[actor.lane].at(station)
    else:
        times = np.arange(steps + 1) * TIME_STEP
        x, y, h = _changing(
            times, actor.start, lines[actor.lane].at(station), lines[actor.target_lane].at(station)
        )
    rows = [(float(x[k]), float(y[k]), float(h[k]), float(speed[k])) for k in range(steps + 1)]
    return _recorded(obstacle_id, "car", size, rows)


_Poses = tuple[FloatArray, FloatArray, FloatArray]


def _changing(times: np.ndarray[Any, Any], start: float, before: _Poses, after: _Poses) -> _Poses:
    """_Poses blended from ``before``'s line into ``after``'s over `_MERGE_TIME` from ``start``
    (a smooth step), heading along the motion (``before``'s where it stands still)."""
    (xa, ya, ha), (xb, yb, _) = before, after
    share = np.clip((times - start) / _MERGE_TIME, 0.0, 1.0)
    share = 0.5 - 0.5 * np.cos(math.pi * share)
    x, y = xa + share * (xb - xa), ya + share * (yb - ya)
    h = np.arctan2(np.gradient(y), np.gradient(x))
    h = np.where(np.hypot(np.gradient(x), np.gradient(y)) > 1e-9, h, ha)
    return x, y, h


def _merging(
    obstacle_id: int, actor: Actor, layout: _Layout, steps: int, size: tuple[float, float]
) -> Obstacle:
    """A vehicle up the on-ramp at constant speed, from ``start`` seconds changing over
    `_MERGE_TIME` from the acceleration lane into the road's right lane."""
    ramp = layout.ramp
    assert ramp is not None
    times = np.arange(steps + 1) * TIME_STEP
    along = np.asarray(actor.station + actor.speed * (times - actor.start), dtype=np.float64)
    on_ramp = ramp.at(np.asarray(along - _RAMP_BEFORE + layout.ramp_join, dtype=np.float64))
    x, y, h = _changing(times, actor.start, on_ramp, layout.lines[0].at(along))
    rows = [(float(x[k]), float(y[k]), float(h[k]), actor.speed) for k in range(steps + 1)]
    return _recorded(obstacle_id, "car", size, rows)


@dataclass(frozen=True, slots=True)
class _Layout:
    """Where a scenario's road users go: the road's lanes, the on-ramp, the crossing road's arms
    (from the right, from the left), the lot's spots and aisle, and the goal."""

    lines: list[_LaneLine]
    goal: LaneletSet | Rectangle | None
    """The goal area, or ``None`` where the goal is a parking spot (the traffic picks which)."""
    ramp: _LaneLine | None = None
    access: _LaneLine | None = None
    crossing: tuple[_LaneLine, ...] = ()
    spots: tuple[Pose, ...] = ()
    aisle: Pose | None = None
    ramp_join: float = 0.0
    """Where along ``ramp`` the acceleration lane begins (road station `_RAMP_BEFORE`)."""


def _road(builder: MapBuilder, road: RoadSpec, garage: bool = False) -> _Layout:
    """The road's lanelets (with its on-ramp or junction, its exit or parking lot, or with a
    ``garage`` lot before its start) in ``builder``."""
    kind = ("highway",) if road.highway else ("urban",)
    lanes = [k + road.shift for k in range(road.lanes)]  # an exit or acceleration lane takes offset 0
    limit = kmh(road.speed_limit)
    sections: list[Section] = []
    ramp: _LaneLine | None = None
    crossing: tuple[_LaneLine, ...] = ()
    start = Pose(0.0, 0.0, 0.0)
    if road.on_ramp is not None:
        ramp, sections = _on_ramp(builder, road, kind, lanes)
    elif road.junction is not None:
        crossing, sections = _junction(builder, road, kind, lanes)
    if sections:
        start = sections[-1].end
        sign = builder.sign_of(sections[0][lanes[0]])
        body = builder.section(_reference(road, start), lanes, kind, sign=sign)
        builder.link(sections[-1], body, {k: k for k in lanes})
    else:
        body = builder.section(_reference(road, start), lanes, kind, speed=limit)
    paths = [section.path for section in sections] + [body.path]
    goal: LaneletSet | Rectangle | None = None
    if road.exit:
        exit_lanelet, after = _exit(builder, body, road, kind)
        paths += after
        goal = LaneletSet((exit_lanelet,))
    lines = [_LaneLine.of(paths, lane) for lane in lanes]
    join = float(ramp.stations[-1]) - road.on_ramp if ramp is not None and road.on_ramp is not None else 0.0
    if garage:  # the lot ends where the road's right lane begins, its aisle in line with the lane
        aisle, spots = _lot(builder, start.ahead(-_LOT_DEPTH, lanes[0] * LANE_WIDTH))
        area = goal or _goal_area(lines, road.total_length)
        return _Layout(lines, area, ramp, None, crossing, spots, aisle, join)
    if road.parking_limit is None:
        area = goal or _goal_area(lines, road.total_length)
        return _Layout(lines, area, ramp, None, crossing, ramp_join=join)
    right = lanes[0]
    access = builder.section(
        RoadPath(body.end).straight(_ACCESS, step=10.0), [right], kind, speed=kmh(road.parking_limit)
    )
    builder.link(body, access, {right: right})
    aisle, spots = _lot(builder, access.end.ahead(0.0, right * LANE_WIDTH))
    access_line = _LaneLine.of([*paths, access.path], right)
    return _Layout(lines, None, ramp, access_line, crossing, spots, aisle, join)


def _on_ramp(
    builder: MapBuilder, road: RoadSpec, kind: tuple[str, ...], lanes: list[int]
) -> tuple[_LaneLine, list[Section]]:
    """The road before the acceleration lane, the lane beside it and the ramp into it: the ramp's
    centre line on into the acceleration lane, and the road's sections."""
    assert road.on_ramp is not None
    ramp_types = (*kind, "accessRamp")
    before = builder.section(
        RoadPath(Pose(0.0, 0.0, 0.0)).straight(_RAMP_BEFORE, step=10.0),
        lanes,
        kind,
        speed=kmh(road.speed_limit),
    )
    sign = builder.sign_of(before[lanes[0]])
    merge = builder.section(
        RoadPath(before.end).straight(road.on_ramp, step=10.0),
        [0, *lanes],
        kind,
        sign=sign,
        lane_types={0: ramp_types},
    )
    builder.link(before, merge, {k: k for k in lanes})
    # The ramp ends where the acceleration lane begins: trace it from the origin, then move it there.
    trial = RoadPath(Pose(0.0, 0.0, math.radians(_RAMP_DEGREES))).straight(_RAMP_STRAIGHT, step=10.0)
    trial = trial.turn(_RAMP_RADIUS, -_RAMP_DEGREES, step=5.0)
    join = before.end
    origin = Pose(join.x - trial.end.x, join.y - trial.end.y, math.radians(_RAMP_DEGREES))
    path = RoadPath(origin).straight(_RAMP_STRAIGHT, step=10.0).turn(_RAMP_RADIUS, -_RAMP_DEGREES, step=5.0)
    ramp = builder.section(path, [0], ramp_types, speed=kmh(min(road.speed_limit, _RAMP_LIMIT)))
    builder.connect(ramp[0], merge[0])
    return _LaneLine.of([path, merge.path], 0), [before, merge]


def _junction(
    builder: MapBuilder, road: RoadSpec, kind: tuple[str, ...], lanes: list[int]
) -> tuple[tuple[_LaneLine, ...], list[Section]]:
    """The road up to the junction and through its box, and the crossing road's two one-lane arms
    (from the ego's right and from its left, each in, through the box and out), as an intersection:
    the arms' centre lines and the road's sections."""
    limit = kmh(road.speed_limit)
    approach = builder.section(
        RoadPath(Pose(0.0, 0.0, 0.0)).straight(road.junction_station, step=10.0), lanes, kind, speed=limit
    )
    sign = builder.sign_of(approach[lanes[0]])
    box = builder.section(RoadPath(approach.end).straight(_BOX), lanes, ("urban", "intersection"), sign=sign)
    builder.link(approach, box, {k: k for k in lanes})
    edge = approach.end.ahead(0.0, lanes[0] * LANE_WIDTH)  # the road's right edge at the box
    width = road.lanes * LANE_WIDTH
    arms: list[tuple[Section, Section, Section]] = []
    right, left = edge.ahead(_BOX, -_CROSS_APPROACH), edge.ahead(0.0, width + _CROSS_APPROACH)
    for origin in (
        Pose(right.x, right.y, edge.heading + math.pi / 2),  # from the ego's right
        Pose(left.x, left.y, edge.heading - math.pi / 2),  # from its left
    ):
        incoming = builder.section(RoadPath(origin).straight(_CROSS_APPROACH, step=10.0), [0], speed=limit)
        cross_sign = builder.sign_of(incoming[0])
        inside = builder.section(
            RoadPath(incoming.end).straight(width), [0], ("urban", "intersection"), sign=cross_sign
        )
        outgoing = builder.section(
            RoadPath(inside.end).straight(_CROSS_APPROACH, step=10.0), [0], sign=cross_sign
        )
        builder.link(incoming, inside, {0: 0})
        builder.link(inside, outgoing, {0: 0})
        arms.append((incoming, inside, outgoing))
    if not road.right_before_left:
        builder.sign(
            "205", approach.end.ahead(-3.0, lanes[0] * LANE_WIDTH - 1.5).point, [approach[k] for k in lanes]
        )
        for incoming, _, _ in arms:
            builder.sign("306", incoming.end.ahead(-3.0, -1.5).point, [incoming[0]])
    builder.intersection(
        [
            {"incoming": [approach[k] for k in lanes], "straight": [box[k] for k in lanes]},
            *({"incoming": [incoming[0]], "straight": [inside[0]]} for incoming, inside, _ in arms),
        ]
    )
    lines = tuple(_LaneLine.of([a.path, b.path, c.path], 0) for a, b, c in arms)
    return lines, [approach, box]


def _lot(builder: MapBuilder, entrance: Pose) -> tuple[Pose, tuple[Pose, ...]]:
    """A lot (lanelet type ``parking``) beyond ``entrance`` (the access lane's right edge at its
    end), not linked by successors: the aisle's start pose and the ten spots (nose in from the
    aisle, the right row first)."""
    aisle = entrance.ahead(0.0, LANE_WIDTH / 2)
    right_edge = aisle.ahead(0.0, -_LOT_HALF)
    path = RoadPath(right_edge).straight(_LOT_DEPTH, step=_LOT_DEPTH)
    builder.lanelet(path.points(2 * _LOT_HALF), path.points(0.0), ("parking",))
    spots = []
    for row, lateral in ((0, -(4.0 + 2.5)), (1, 4.0 + 2.5)):
        for k in range(_SPOTS_PER_ROW):
            spot = aisle.ahead(3.0 + _SPOT_PITCH / 2 + k * _SPOT_PITCH, lateral)
            spots.append(Pose(spot.x, spot.y, aisle.heading + (-math.pi / 2 if row == 0 else math.pi / 2)))
    return aisle, tuple(spots)


def _rect_goal(spot: Pose) -> Rectangle:
    return Rectangle(
        length=5.0,
        width=_SPOT_PITCH,
        center=np.array([round(spot.x, 6), round(spot.y, 6)]),
        orientation=round(spot.heading, 6),
    )


def build_scenario(
    road: RoadSpec, spec: TrafficSpec, odd: OperationalDesignDomain = DEFAULT_ODD
) -> GeneratedScenario:
    """The CommonRoad scenario of a drawn road and traffic, with its planning problem.

    The goal is the road's last 60 m in any lane, reachable within the ODD's duration plus half; on
    a road with an exit it is the exit ramp; on a road ending at a parking lot it is the goal spot
    (facing its way within 25 degrees), as in the built-in ``paper_route``.
    """
    builder = MapBuilder()
    garage = spec.ego_start == "garage"
    if garage and not has_garage_room(road):
        raise ValueError(f"a garage start needs an urban road with no other feature, got {road!r}")
    layout = _road(builder, road, garage)
    lines = layout.lines
    steps = round(odd.duration / TIME_STEP)
    obstacles = {
        _FIRST_OBSTACLE_ID + k: _obstacle(_FIRST_OBSTACLE_ID + k, actor, layout, steps)
        for k, actor in enumerate(spec.actors)
    }
    line = lines[spec.ego_lane]
    station = EGO_STATION
    if spec.ego_start == "ramp" and layout.ramp is not None:
        line, station = layout.ramp, RAMP_STATION
    elif spec.ego_start == "access" and layout.access is not None:
        line, station = layout.access, road.total_length + ACCESS_STATION
    x, y, h = line.at(np.array([station]))
    if garage:
        parked = layout.spots[spec.start_spot or 0]
        x, y, h = np.array([parked.x]), np.array([parked.y]), np.array([parked.heading])
    initial = State(
        time_step=0,
        position=np.array([round(float(x[0]), 6), round(float(y[0]), 6)]),
        orientation=round(float(h[0]), 6),
        velocity=round(spec.ego_speed, 6),
        yaw_rate=0.0,
        slip_angle=0.0,
    )
    position = layout.goal
    orientation: Interval | None = None
    if position is None:
        spot = layout.spots[spec.goal_spot or 0]
        position = _rect_goal(spot)
        orientation = Interval(
            round(spot.heading - _SPOT_TOLERANCE, 6), round(spot.heading + _SPOT_TOLERANCE, 6)
        )
    goal = State(time_step=Interval(1, round(1.5 * steps)), position=position, orientation=orientation)
    lanelets, signs, intersections = builder.freeze()
    scenario = Scenario(
        time_step=TIME_STEP,
        benchmark_id="ZAM_Generated-1_1_T-1",
        lanelets=lanelets,
        traffic_signs=signs,
        intersections=intersections,
        obstacles=obstacles,
        planning_problems={1: PlanningProblem(1, initial, (goal,))},
        location=Location(),
        tags=(
            "simulated",
            "highway" if road.highway else "urban",
            "multi_lane" if road.lanes > 1 else "single_lane",
            *(("slip_road",) if road.exit or road.on_ramp is not None else ()),
            *(("merging_lanes",) if road.on_ramp is not None else ()),
            *(("intersection",) if road.junction is not None else ()),
        ),
        author="arbitration-harness",
        affiliation="arbitration-harness property tests",
        source="generated by property_tests.strategies",
        date="2026-01-01",
    )
    return GeneratedScenario(scenario, road, spec, _parameters(road, spec))


_SPOT_TOLERANCE = math.radians(25.0)
"""How far (rad) the goal's heading in a parking spot may be off the spot's."""


def _parameters(road: RoadSpec, spec: TrafficSpec) -> dict[str, float]:
    """The ODD parameters a scenario was drawn from (a feature's only where the road has it)."""
    parameters = {
        "lanes": float(road.lanes),
        "road_length": road.length,
        "speed_limit": road.speed_limit,
        "density": 100.0
        * sum(a.kind == "vehicle" for a in spec.actors)
        / (road.lanes * max(road.total_length - 60.0, 1.0)),
    }
    if spec.ego_start != "garage":  # a parked ego starts at rest, at no share of a limit
        parameters["ego_speed"] = (
            spec.ego_share if spec.ego_share is not None else spec.ego_speed / kmh(road.speed_limit)
        )
    if road.radius is not None:
        parameters["curve_radius"] = road.radius
    gaps = [actor.gap for actor in spec.actors if actor.kind == "emerging"]
    if gaps:
        parameters["emerging_gap"] = min(gaps)
    if road.on_ramp is not None:
        parameters["on_ramp_length"] = road.on_ramp
    if road.junction is not None:
        parameters["junction_distance"] = road.junction
    crossing = [actor.speed for actor in spec.actors if actor.kind == "crossing"]
    if crossing:
        parameters["crossing_speed"] = round(min(crossing) * 3.6, 3)
    if road.parking_limit is not None:
        parameters["parking_speed_limit"] = road.parking_limit
    return parameters


def _exit(
    builder: MapBuilder, main: Section, road: RoadSpec, kind: tuple[str, ...]
) -> tuple[int, list[RoadPath]]:
    """The taper beside the road's end, the road after it and the exit ramp: the ramp's lanelet and
    the through road's sections after ``main``."""
    lanes = list(range(1, road.lanes + 1))
    sign = builder.sign_of(main[1])
    exit_types = (*kind, "exitRamp") if road.highway else kind
    taper = builder.section(
        RoadPath(main.end).straight(_EXIT_TAPER, step=10.0),
        [0, *lanes],
        kind,
        sign=sign,
        lane_types={0: exit_types},
    )
    builder.link(main, taper, {k: k for k in lanes})
    after = builder.section(RoadPath(taper.end).straight(_EXIT_AFTER, step=10.0), lanes, kind, sign=sign)
    builder.link(taper, after, {k: k for k in lanes})
    ramp_path = (
        RoadPath(taper.end)
        .turn(_EXIT_RAMP_RADIUS, _EXIT_RAMP_DEGREES, step=5.0)
        .straight(_EXIT_RAMP_STRAIGHT, step=10.0)
    )
    ramp = builder.section(ramp_path, [0], exit_types, speed=kmh(min(road.speed_limit, _EXIT_RAMP_LIMIT)))
    builder.connect(taper[0], ramp[0])
    return ramp[0], [taper.path, after.path]


def _goal_area(lines: list[_LaneLine], length: float) -> LaneletSet | Rectangle:
    """A rectangle over every lane's last 60 m before station ``length`` (oriented with the road there)."""
    first = lines[0].at(np.array([length - 30.0]))
    last = lines[-1].at(np.array([length - 30.0]))
    cx, cy = (float(first[0][0]) + float(last[0][0])) / 2, (float(first[1][0]) + float(last[1][0])) / 2
    return Rectangle(
        length=60.0,
        width=len(lines) * LANE_WIDTH,
        center=np.array([round(cx, 6), round(cy, 6)]),
        orientation=round(float(first[2][0]), 6),
    )
