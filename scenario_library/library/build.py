"""Author the built-in scenarios and write them as CommonRoad 2020a files next to this module.

Run ``python -m scenario_library.library.build`` after changing a scenario here; the XML files are
generated artefacts and a test checks that they equal what this module produces.
"""

from __future__ import annotations

import math
import sys
from collections.abc import Callable, Sequence
from dataclasses import replace
from pathlib import Path

import numpy as np

from scenario_library.commonroad.model import (
    Interval,
    LaneletSet,
    Location,
    Obstacle,
    PlanningProblem,
    Rectangle,
    Scenario,
    State,
    TrafficLight,
    TrafficLightCycleElement,
)
from scenario_library.geometry import FloatArray
from scenario_library.library import CATALOGUE, LIBRARY_DIR
from scenario_library.library.authoring import (
    LANE_WIDTH,
    MapBuilder,
    Pose,
    RoadPath,
    Section,
    kmh,
    vehicle,
)

__all__ = [
    "BUILDERS",
    "HIGHWAY",
    "SPOT_PITCH",
    "TIME_STEP",
    "TURN_RADIUS",
    "build",
    "cut_in",
    "emergency_in_parking",
    "evade_stopped_car",
    "highway_dense",
    "highway_exit",
    "highway_exit_lane",
    "highway_merge",
    "leave_garage",
    "lost_route",
    "main",
    "merge_dense_left",
    "merge_dense_right",
    "paper_route",
    "pedestrian_crossing",
    "right_before_left",
    "signalised_junction",
    "unavoidable_obstacle",
    "urban_intersection",
    "urban_overtake",
]

TIME_STEP = 0.1
"""Time step (s) of every built-in scenario."""

TURN_RADIUS = 20.0
"""Radius (m) of the reference (right) edge of a turning lane; its inner bound stays >= 16.5 m."""

SPOT_PITCH = 3.0
"""Width (m) of a parking spot."""


def _problem(
    problem_id: int,
    start: Pose,
    speed: float,
    goal_position: Rectangle | LaneletSet,
    goal_steps: tuple[int, int],
    goal_orientation: Interval | None = None,
) -> PlanningProblem:
    initial = State(
        time_step=0,
        position=np.array([round(start.x, 6), round(start.y, 6)]),
        orientation=round(start.heading, 6),
        velocity=round(speed, 6),
        yaw_rate=0.0,
        slip_angle=0.0,
    )
    goal = State(
        time_step=Interval(goal_steps[0], goal_steps[1]),
        position=goal_position,
        orientation=goal_orientation,
    )
    return PlanningProblem(problem_id, initial, (goal,))


def _scenario(
    name: str,
    builder: MapBuilder,
    problem: PlanningProblem,
    obstacles: list[Obstacle] | None = None,
    tags: tuple[str, ...] = (),
) -> Scenario:
    lanelets, signs, intersections = builder.freeze()
    return Scenario(
        time_step=TIME_STEP,
        benchmark_id=CATALOGUE[name].benchmark_id,
        lanelets=lanelets,
        traffic_signs=signs,
        intersections=intersections,
        obstacles={o.obstacle_id: o for o in obstacles or ()},
        planning_problems={problem.planning_problem_id: problem},
        location=Location(),
        tags=tags,
        author="arbitration-harness",
        affiliation="arbitration-harness built-in scenario library",
        source="authored by scenario_library.library.build",
        date="2026-01-01",
    )


def _rect_goal(pose: Pose, length: float, width: float) -> Rectangle:
    return Rectangle(
        length=length,
        width=width,
        center=np.array([round(pose.x, 6), round(pose.y, 6)]),
        orientation=round(pose.heading, 6),
    )


def _around(heading: float, tolerance: float) -> Interval:
    return Interval(round(heading - tolerance, 6), round(heading + tolerance, 6))


def _parking_problem(start: Pose, spot: Pose, last_step: int) -> PlanningProblem:
    """Start at rest at ``start``, park in ``spot`` (facing its way within 25 degrees) by ``last_step``."""
    goal = _rect_goal(spot, 5.0, SPOT_PITCH)
    return _problem(1, start, 0.0, goal, (1, last_step), _around(spot.heading, math.radians(25.0)))


def _turn(
    b: MapBuilder,
    section: Section,
    lane: int,
    degrees: float,
    sign: int | None,
    types: tuple[str, ...] = ("urban", "intersection"),
) -> Section:
    """A one-lane turning connector from the end of ``lane`` of ``section``."""
    start = section.end.ahead(0.0, lane * LANE_WIDTH)
    turn = b.section(RoadPath(start).turn(TURN_RADIUS, degrees), [0], types, sign=sign)
    b.connect(section[lane], turn[0])
    return turn


def _through(
    b: MapBuilder,
    section: Section,
    lanes: list[int],
    length: float,
    sign: int | None,
    types: tuple[str, ...] = ("urban", "intersection"),
) -> Section:
    """Straight connectors through an intersection for ``lanes`` of ``section``."""
    through = b.section(RoadPath(section.end).straight(length), lanes, types, sign=sign)
    b.link(section, through, {k: k for k in lanes})
    return through


# --- paper_route ------------------------------------------------------------------------------


def paper_route() -> Scenario:
    """Urban route after the paper's test track; see the module docstring of the package."""
    b = MapBuilder()
    width = TURN_RADIUS + 2 * LANE_WIDTH  # the span a turning lane needs across a junction
    # Campus exit: one lane, 30 km/h, heading east; it becomes the left lane of a 50 km/h road.
    campus = b.section(RoadPath(Pose(0.0, 0.0, 0.0)).straight(60.0), [1], speed=kmh(30))
    s2 = b.section(RoadPath(campus.end).straight(160.0), [0, 1], speed=kmh(50))
    b.link(campus, s2, {1: 1})
    # Junction A: the route turns right (lane change right needed); the left lane goes straight on.
    a_right = _turn(b, s2, 0, -90.0, b.sign_of(s2[0]))
    a_straight = _through(b, s2, [1], width, b.sign_of(s2[1]))
    a_out = b.section(RoadPath(a_straight.end).straight(60.0), [1], sign=b.sign_of(s2[1]))
    b.link(a_straight, a_out, {1: 1})
    b.intersection([{"incoming": [s2[0], s2[1]], "right": [a_right[0]], "straight": [a_straight[1]]}])
    # Southwards, 50 km/h: two lanes; the route turns left at junction B (lane change left).
    s3 = b.section(RoadPath(a_right.end).straight(140.0), [0, 1], speed=kmh(50))
    b.connect(a_right[0], s3[0])
    b_left = _turn(b, s3, 1, 90.0, b.sign_of(s3[1]))
    b_straight = _through(b, s3, [0], width, b.sign_of(s3[0]))
    b_out = b.section(RoadPath(b_straight.end).straight(60.0), [0], sign=b.sign_of(s3[0]))
    b.link(b_straight, b_out, {0: 0})
    b.intersection([{"incoming": [s3[0], s3[1]], "left": [b_left[0]], "straight": [b_straight[0]]}])
    # Eastwards, 60 km/h, two lanes entered on the left lane; a crossroads C in the middle with a
    # northbound one-way road yielding; the route turns right at its end (point E of the paper).
    s4_start = b_left.end.ahead(0.0, -LANE_WIDTH)
    s4a = b.section(RoadPath(s4_start).straight(110.0), [0, 1], speed=kmh(60))
    b.connect(b_left[0], s4a[1])
    cross_w = 2 * LANE_WIDTH
    s4x = b.section(
        RoadPath(s4a.end).straight(cross_w), [0, 1], ("urban", "intersection"), sign=b.sign_of(s4a[0])
    )
    b.link(s4a, s4x, {0: 0, 1: 1})
    s4b = b.section(RoadPath(s4x.end).straight(130.0), [0, 1], sign=b.sign_of(s4a[0]))
    b.link(s4x, s4b, {0: 0, 1: 1})
    cross_start = s4a.end.ahead(0.0, 0.0)
    c_in_start = Pose(cross_start.x + cross_w, cross_start.y - 80.0, math.pi / 2)
    c_in = b.section(RoadPath(c_in_start).straight(80.0), [0, 1], speed=kmh(50))
    c_x = b.section(
        RoadPath(c_in.end).straight(cross_w), [0, 1], ("urban", "intersection"), sign=b.sign_of(c_in[0])
    )
    b.link(c_in, c_x, {0: 0, 1: 1})
    c_out = b.section(RoadPath(c_x.end).straight(80.0), [0, 1], sign=b.sign_of(c_in[0]))
    b.link(c_x, c_out, {0: 0, 1: 1})
    b.sign("306", s4a.path.start.ahead(5.0, -1.5).point, [s4a[0], s4a[1]])
    b.sign("205", c_in.end.ahead(-3.0, -1.5).point, [c_in[0], c_in[1]])
    b.intersection(
        [
            {"incoming": [s4a[0], s4a[1]], "straight": [s4x[0], s4x[1]]},
            {"incoming": [c_in[0], c_in[1]], "straight": [c_x[0], c_x[1]]},
        ]
    )
    # Junction D: right turn from the right lane; the left lane goes straight on.
    d_right = _turn(b, s4b, 0, -90.0, b.sign_of(s4b[0]))
    d_straight = _through(b, s4b, [1], width, b.sign_of(s4b[1]))
    d_out = b.section(RoadPath(d_straight.end).straight(60.0), [1], sign=b.sign_of(s4b[1]))
    b.link(d_straight, d_out, {1: 1})
    b.intersection([{"incoming": [s4b[0], s4b[1]], "right": [d_right[0]], "straight": [d_straight[1]]}])
    # Southwards, 50 km/h: from the rightmost lane two lane changes reach a left-turn exit lane
    # that opens on the left for the last 80 m (the paper's double lane change after point E).
    s5a = b.section(RoadPath(d_right.end).straight(110.0), [0, 1], speed=kmh(50))
    b.connect(d_right[0], s5a[0])
    s5b = b.section(RoadPath(s5a.end).straight(80.0), [0, 1, 2], sign=b.sign_of(s5a[0]))
    b.link(s5a, s5b, {0: 0, 1: 1})
    e_left = _turn(b, s5b, 2, 90.0, b.sign_of(s5b[2]))
    e_straight = _through(b, s5b, [0, 1], width, b.sign_of(s5b[0]))
    e_out = b.section(RoadPath(e_straight.end).straight(60.0), [0, 1], sign=b.sign_of(s5b[0]))
    b.link(e_straight, e_out, {0: 0, 1: 1})
    b.intersection(
        [
            {
                "incoming": [s5b[0], s5b[1], s5b[2]],
                "left": [e_left[0]],
                "straight": [e_straight[0], e_straight[1]],
            }
        ]
    )
    # Back to the campus, 30 km/h, ending at the parking lot.
    s6 = b.section(RoadPath(e_left.end).straight(90.0), [0], speed=kmh(30))
    b.connect(e_left[0], s6[0])
    spots = _parking_lot(b, s6.end)
    goal_spot = spots[7]
    parked = [_parked_car(900 + i, spot) for i, spot in enumerate(spots) if i in (0, 2, 4, 6, 9)]
    start = campus.pose(1, 10.0)
    problem = _parking_problem(start, goal_spot, 6000)
    return _scenario(
        "paper_route",
        b,
        problem,
        parked,
        (
            "urban",
            "multi_lane",
            "lane_change",
            "intersection",
            "turn_left",
            "turn_right",
            "speed_limit",
            "simulated",
        ),
    )


def _parking_lot(b: MapBuilder, entrance: Pose) -> list[Pose]:
    """A 30 m x 36 m lot (lanelet type ``parking``) beyond ``entrance`` (right edge of the access).

    The lot is not linked to the road by successors: it is unstructured space, driven with
    trajectories. Spots are 3 m x 5 m, perpendicular to the access direction, in two rows on
    either side of an 8 m aisle that continues the access lane.
    """
    depth, half = 30.0, 18.0
    lane_mid = entrance.ahead(0.0, LANE_WIDTH / 2)
    right_edge = lane_mid.ahead(0.0, -half)
    path = RoadPath(right_edge).straight(depth, step=depth)
    b.lanelet(path.points(2 * half), path.points(0.0), ("parking",))
    spots = []
    for row, lateral in ((0, -(4.0 + 2.5)), (1, 4.0 + 2.5)):
        for k in range(5):
            spot = lane_mid.ahead(3.0 + SPOT_PITCH / 2 + k * SPOT_PITCH, lateral)
            # Nose into the spot: driving forward from the aisle.
            heading = entrance.heading + (-math.pi / 2 if row == 0 else math.pi / 2)
            spots.append(Pose(spot.x, spot.y, heading))
    return spots


def _parked_car(obstacle_id: int, spot: Pose) -> Obstacle:
    return Obstacle(
        obstacle_id=obstacle_id,
        kind="static",
        obstacle_type="parkedVehicle",
        shape=Rectangle(length=4.5, width=1.8),
        initial_state=State(
            time_step=0,
            position=np.array([round(spot.x, 6), round(spot.y, 6)]),
            orientation=round(spot.heading, 6),
            velocity=0.0,
        ),
    )


# --- traffic ----------------------------------------------------------------------------------


def _samples(points: np.ndarray, speeds: np.ndarray) -> list[tuple[float, float, float, float]]:
    """``(x, y, heading, speed)`` samples; headings follow the path (finite differences)."""
    delta = np.gradient(points, axis=0)
    headings = np.arctan2(delta[:, 1], delta[:, 0])
    rows = zip(points, headings, speeds, strict=True)
    return [(float(p[0]), float(p[1]), float(h), float(v)) for p, h, v in rows]


def _facing(
    points: Sequence[Sequence[float] | FloatArray], speeds: list[float], heading: float
) -> list[tuple[float, float, float, float]]:
    """Samples of something that keeps facing ``heading`` (a walker, a car nosing out)."""
    return [(float(p[0]), float(p[1]), heading, v) for p, v in zip(points, speeds, strict=True)]


def _track(
    start: Pose, speed: float, steps: int, distance: float = math.inf
) -> list[tuple[float, float, float, float]]:
    """Samples of a vehicle driving straight along ``start``'s heading at constant ``speed``,
    for ``steps`` steps or until it has covered ``distance`` (the end of its road)."""
    if math.isfinite(distance):
        steps = max(1, min(steps, int(distance / (speed * TIME_STEP))))
    points = np.array([start.ahead(speed * k * TIME_STEP).point for k in range(steps + 1)])
    return _samples(points, np.full(steps + 1, speed))


def _smooth_step(t: float, t0: float, duration: float, distance: float) -> float:
    """A cosine ramp from 0 to ``distance`` between ``t0`` and ``t0 + duration``."""
    if t <= t0:
        return 0.0
    if t >= t0 + duration:
        return distance
    return distance * (1.0 - math.cos(math.pi * (t - t0) / duration)) / 2.0


def _lanes_goal(ids: list[int]) -> LaneletSet:
    return LaneletSet(tuple(ids))


def _road_end_goal(first: Pose, last: Pose, length: float = 40.0) -> Rectangle:
    """A goal rectangle over the lanes from ``first`` to ``last`` (poses at one station): the road's end.

    A goal on the starting lanelets would be reached at once; this one is reached by driving on.
    """
    centre = Pose((first.x + last.x) / 2, (first.y + last.y) / 2, first.heading)
    across = math.hypot(last.x - first.x, last.y - first.y) + LANE_WIDTH
    return _rect_goal(centre, length, across)


# --- highways ---------------------------------------------------------------------------------

HIGHWAY = ("highway", "mainCarriageWay")


def highway_merge() -> Scenario:
    """On-ramp onto a two-lane highway through an acceleration lane."""
    b = MapBuilder()
    ramp = RoadPath(Pose(0.0, -40.0, math.radians(12.0))).straight(120.0).turn(400.0, -12.0, step=5.0)
    ramp_lane = b.section(ramp, [0], ("highway", "accessRamp"), speed=kmh(80))
    merge = b.section(
        RoadPath(ramp.end).straight(220.0),
        [0, 1, 2],
        HIGHWAY,
        speed=kmh(120),
        lane_types={0: ("highway", "accessRamp")},
    )
    before = b.section(RoadPath(ramp.end.ahead(-300.0)).straight(300.0), [1, 2], HIGHWAY, speed=kmh(120))
    after = b.section(RoadPath(merge.end).straight(400.0), [1, 2], HIGHWAY, sign=b.sign_of(merge[1]))
    b.connect(ramp_lane[0], merge[0])
    b.link(before, merge, {1: 1, 2: 2})
    b.link(merge, after, {1: 1, 2: 2})
    steps = 250
    road = before.path.length + merge.path.length + after.path.length
    traffic = [
        vehicle(800 + i, _track(before.pose(1, s), 24.0, steps, road - s - 5.0))
        for i, s in enumerate(60.0 + 45.0 * np.arange(5))
    ] + [
        vehicle(810 + i, _track(before.pose(2, s), 30.0, steps, road - s - 5.0))
        for i, s in enumerate(40.0 + 70.0 * np.arange(3))
    ]
    start = ramp_lane.pose(0, 20.0)
    problem = _problem(1, start, 20.0, _lanes_goal([after[1], after[2]]), (1, 400))
    return _scenario(
        "highway_merge",
        b,
        problem,
        traffic,
        ("highway", "merging_lanes", "multi_lane", "slip_road", "simulated"),
    )


def highway_exit() -> Scenario:
    """Three-lane highway left by an exit lane opening on the right."""
    b = MapBuilder()
    main = b.section(RoadPath(Pose(0.0, 0.0, 0.0)).straight(450.0), [1, 2, 3], HIGHWAY, speed=kmh(120))
    taper = b.section(
        RoadPath(main.end).straight(180.0),
        [0, 1, 2, 3],
        HIGHWAY,
        sign=b.sign_of(main[1]),
        lane_types={0: ("highway", "exitRamp")},
    )
    b.link(main, taper, {1: 1, 2: 2, 3: 3})
    on = b.section(RoadPath(taper.end).straight(300.0), [1, 2, 3], HIGHWAY, sign=b.sign_of(main[1]))
    b.link(taper, on, {1: 1, 2: 2, 3: 3})
    ramp_path = RoadPath(taper.end).turn(300.0, -15.0, step=5.0).straight(120.0)
    ramp = b.section(ramp_path, [0], ("highway", "exitRamp"), speed=kmh(80))
    b.connect(taper[0], ramp[0])
    steps = 250
    road = main.path.length + taper.path.length + on.path.length
    traffic = [
        vehicle(800 + i, _track(main.pose(1, s), 25.0, steps, road - s - 5.0))
        for i, s in enumerate(80.0 + 60.0 * np.arange(4))
    ] + [
        vehicle(810 + i, _track(main.pose(3, s), 33.0, steps, road - s - 5.0))
        for i, s in enumerate(30.0 + 90.0 * np.arange(3))
    ]
    start = main.pose(2, 40.0)
    problem = _problem(1, start, 30.0, _lanes_goal([ramp[0]]), (1, 400))
    return _scenario(
        "highway_exit",
        b,
        problem,
        traffic,
        ("highway", "multi_lane", "lane_change", "slip_road", "simulated"),
    )


def highway_dense() -> Scenario:
    """Three lanes, 3 km, 30 vehicles for IDM/MOBIL; trajectories are one step long."""
    b = MapBuilder()
    sections: list[Section] = []
    start_pose = Pose(0.0, 0.0, 0.0)
    for k in range(6):
        path = RoadPath(sections[-1].end if sections else start_pose).straight(500.0, step=25.0)
        speed = kmh(130) if k == 0 else None
        sign = None if k == 0 else b.sign_of(sections[0][0])
        section = b.section(path, [0, 1, 2], HIGHWAY, speed=speed, sign=sign)
        if sections:
            b.link(sections[-1], section, {0: 0, 1: 1, 2: 2})
        sections.append(section)
    first = Section({}, RoadPath(start_pose).straight(3000.0, step=25.0))  # positions along the road
    ego_s = 200.0
    traffic = []
    slot = 0
    for i in range(40):
        lane, s = i % 3, 30.0 + 26.0 * i
        if lane == 1 and abs(s - ego_s) < 30.0:
            continue
        speed = 22.0 + (7 * i) % 9
        traffic.append(vehicle(800 + slot, _track(first.pose(lane, s), speed, 1)))
        slot += 1
        if slot == 30:
            break
    problem = _problem(
        1, first.pose(1, ego_s), 25.0, _lanes_goal([sections[-1][k] for k in range(3)]), (1, 1200)
    )
    return _scenario(
        "highway_dense",
        b,
        problem,
        traffic,
        ("highway", "multi_lane", "parallel_lanes", "simulated", "traffic_jam"),
    )


# --- urban encounters -------------------------------------------------------------------------


def cut_in() -> Scenario:
    """A faster car from the left lane cuts in 15 m ahead of ego and then brakes."""
    b = MapBuilder()
    road = b.section(
        RoadPath(Pose(0.0, 0.0, 0.0)).straight(600.0, step=20.0), [0, 1], HIGHWAY, speed=kmh(100)
    )
    start = road.pose(0, 20.0)
    cutter_start = road.pose(1, 32.0)
    travelled, speeds, v = [], [], 28.0
    x = 0.0
    for k in range(121):
        travelled.append(x)
        speeds.append(v)
        braking = k * TIME_STEP >= 4.5 and v > 18.0
        v_next = max(18.0, v - 3.0 * TIME_STEP) if braking else v
        x += 0.5 * (v + v_next) * TIME_STEP
        v = v_next
    points = np.array(
        [
            cutter_start.ahead(d, -_smooth_step(k * TIME_STEP, 1.0, 3.0, LANE_WIDTH)).point
            for k, d in enumerate(travelled)
        ]
    )
    samples = _samples(points, np.array(speeds))
    problem = _problem(1, start, 25.0, _road_end_goal(road.pose(0, 560.0), road.pose(1, 560.0)), (1, 400))
    return _scenario(
        "cut_in", b, problem, [vehicle(800, samples)], ("cut_in", "multi_lane", "critical", "simulated")
    )


def pedestrian_crossing() -> Scenario:
    """A pedestrian steps onto a crosswalk of a two-way urban road ahead of ego."""
    b = MapBuilder()
    path = RoadPath(Pose(0.0, 0.0, 0.0)).straight(300.0, step=10.0)
    road = b.section(path, [0], speed=kmh(50))
    back = b.oncoming(path, 1, b.sign_of(road[0]))
    b.opposite(road[0], back)
    for lateral in (-2.5, 2 * LANE_WIDTH):
        b.lanelet(path.points(lateral + 2.5), path.points(lateral), ("sidewalk",))
    crossing_x = 150.0
    across = RoadPath(Pose(crossing_x + 2.0, -2.5, math.pi / 2)).straight(2 * LANE_WIDTH + 5.0, step=20.0)
    b.lanelet(across.points(4.0), across.points(0.0), ("crosswalk",))
    b.sign("350", np.array([crossing_x - 3.0, -1.5]), [road[0]])
    start_x, speed, t_go = 70.0, 1.0, 2.0
    points, speeds = [], []
    y = -1.5
    for k in range(161):
        moving = k * TIME_STEP >= t_go and y < 2 * LANE_WIDTH + 1.5
        points.append((crossing_x + 2.0, y))
        speeds.append(speed if moving else 0.0)
        if moving:
            y += speed * TIME_STEP
    walker = _facing(points, speeds, math.pi / 2)
    pedestrian = vehicle(800, walker, obstacle_type="pedestrian", length=0.6, width=0.6)
    goal = _road_end_goal(road.pose(0, 270.0), road.pose(0, 270.0))
    problem = _problem(1, road.pose(0, start_x), kmh(50), goal, (1, 600))
    return _scenario(
        "pedestrian_crossing",
        b,
        problem,
        [pedestrian],
        ("urban", "oncoming_traffic", "critical", "simulated"),
    )


def unavoidable_obstacle() -> Scenario:
    """A car pulls out of a driveway 20 m ahead of ego: only emergency braking or evading helps."""
    b = MapBuilder()
    road = b.section(RoadPath(Pose(0.0, 0.0, 0.0)).straight(300.0, step=10.0), [0, 1], speed=kmh(50))
    start = road.pose(0, 10.0)
    t_go, duration, x_car = 2.5, 1.2, 65.0
    y0, y1 = -3.0, 1.75
    points, speeds = [], []
    for k in range(151):
        t = k * TIME_STEP
        y = y0 + _smooth_step(t, t_go, duration, y1 - y0)
        points.append((x_car, y))
        moving = t_go < t < t_go + duration
        speeds.append((y1 - y0) / duration if moving else 0.0)
    samples = _facing(points, speeds, math.pi / 2)
    goal = _road_end_goal(road.pose(0, 270.0), road.pose(1, 270.0))
    problem = _problem(1, start, kmh(50), goal, (1, 600))
    return _scenario(
        "unavoidable_obstacle",
        b,
        problem,
        [vehicle(800, samples)],
        ("urban", "multi_lane", "critical", "evasive", "emergency_braking", "simulated"),
    )


def emergency_in_parking() -> Scenario:
    """Ego about to park in a lot while a pedestrian walks across the aisle into its path."""
    b = MapBuilder()
    access = b.section(RoadPath(Pose(0.0, 0.0, 0.0)).straight(60.0), [0], speed=kmh(30))
    spots = _parking_lot(b, access.end)
    goal_spot = spots[7]
    parked = [_parked_car(900 + i, spot) for i, spot in enumerate(spots) if i in (0, 1, 4, 6, 9)]
    aisle = access.end.ahead(0.0, LANE_WIDTH / 2)
    walk_start = aisle.ahead(3.0 + 3.5 * SPOT_PITCH, -7.0)
    points, speeds = [], []
    lateral = 0.0
    for k in range(121):
        moving = k * TIME_STEP >= 1.5 and lateral < 14.0
        points.append(walk_start.ahead(0.0, lateral).point)
        speeds.append(1.2 if moving else 0.0)
        if moving:
            lateral += 1.2 * TIME_STEP
    walker = _facing(points, speeds, aisle.heading + math.pi / 2)
    pedestrian = vehicle(800, walker, obstacle_type="pedestrian", length=0.6, width=0.6)
    start = access.pose(0, 52.0)
    problem = _parking_problem(start, goal_spot, 1200)
    return _scenario(
        "emergency_in_parking",
        b,
        problem,
        [*parked, pedestrian],
        ("urban", "critical", "emergency_braking", "simulated"),
    )


def _crossroads(
    b: MapBuilder, speed: float, signs: dict[str, str] | None
) -> tuple[dict[str, tuple[Section, Section, Section]], float, float]:
    """A four-way crossroads of one-lane arms (``approach`` m each, meeting in a ``box``), ``signs``
    by arm name (east, west, north, south); the arms, the approach length and the box size."""
    box = 2 * LANE_WIDTH
    approach = 100.0
    arms: dict[str, tuple[Section, Section, Section]] = {}
    for name, start in (
        ("east", Pose(0.0, 0.0, 0.0)),
        ("west", Pose(2 * approach + box, 2 * LANE_WIDTH, math.pi)),
        ("north", Pose(approach + box, -approach, math.pi / 2)),
        ("south", Pose(approach, approach + box, -math.pi / 2)),
    ):
        incoming = b.section(RoadPath(start).straight(approach, step=10.0), [0], speed=speed)
        inside = b.section(
            RoadPath(incoming.end).straight(box), [0], ("urban", "intersection"), sign=b.sign_of(incoming[0])
        )
        outgoing = b.section(
            RoadPath(inside.end).straight(approach, step=10.0), [0], sign=b.sign_of(incoming[0])
        )
        b.link(incoming, inside, {0: 0})
        b.link(inside, outgoing, {0: 0})
        if signs is not None:
            b.sign(signs[name], incoming.end.ahead(-3.0, -1.5).point, [incoming[0]])
        arms[name] = (incoming, inside, outgoing)
    for one, other in (("east", "west"), ("north", "south")):
        for k in range(3):
            b.opposite(arms[one][2 - k][0], arms[other][k][0])
    order = ("east", "north", "west", "south")
    b.intersection([{"incoming": [arms[n][0][0]], "straight": [arms[n][1][0]]} for n in order])
    return arms, approach, box


def urban_intersection() -> Scenario:
    """Four-way crossroads: ego on the yield road, a car on the priority road from the right."""
    b = MapBuilder()
    signs = {"east": "205", "west": "205", "north": "306", "south": "306"}
    arms, approach, box = _crossroads(b, kmh(50), signs)
    start = arms["east"][0].pose(0, 20.0)
    crosser = arms["north"][0].pose(0, 25.0)
    traffic = [vehicle(800, _track(crosser, kmh(50), 150, 2 * approach + box - 30.0))]
    problem = _problem(1, start, kmh(50), _lanes_goal([arms["east"][2][0]]), (1, 600))
    return _scenario(
        "urban_intersection",
        b,
        problem,
        traffic,
        ("urban", "intersection", "oncoming_traffic", "critical", "simulated"),
    )


def right_before_left() -> Scenario:
    """A residential crossroads at 30 km/h without signs or lights: a car from the ego's right
    arrives with it and goes first; a slower car from the left arrives after the ego has crossed."""
    b = MapBuilder()
    arms, approach, box = _crossroads(b, kmh(30), None)
    start = arms["east"][0].pose(0, 30.0)
    from_right = arms["north"][0].pose(0, 32.0)
    from_left = arms["south"][0].pose(0, 0.0)
    traffic = [
        vehicle(800, _track(from_right, kmh(30), 300, 2 * approach + box - 40.0)),
        vehicle(801, _track(from_left, kmh(20), 400, 2 * approach + box - 10.0)),
    ]
    problem = _problem(1, start, kmh(30), _lanes_goal([arms["east"][2][0]]), (1, 600))
    return _scenario(
        "right_before_left", b, problem, traffic, ("urban", "intersection", "critical", "simulated")
    )


# --- one situation per behavior ----------------------------------------------------------------------


def _merge_dense(name: str, side: str) -> Scenario:
    """Dense traffic in the lane the route needs: the ego's lane ends, and only one gap of the
    platoon beside it is long enough to merge into, behind the ego (the gap search, then
    ApproachGap, IndicateIntention and MergeIntoGap)."""
    b = MapBuilder()
    ego_lane, target = (1, 0) if side == "right" else (0, 1)
    first = b.section(RoadPath(Pose(0.0, 0.0, 0.0)).straight(350.0, step=10.0), [0, 1], speed=kmh(50))
    last = b.section(RoadPath(first.end).straight(250.0, step=10.0), [target], sign=b.sign_of(first[target]))
    b.link(first, last, {target: target})
    speed, ego_s = 8.0, 100.0
    # The long gap: 95 m of room (the ego plus the gaps safe_gap asks for at 8 m/s need 80.5 m), its
    # middle 30 m behind the ego; the other gaps are 12 m.
    rear = 7.25
    centres = [rear, rear + 95.0 + 4.5] + [rear + 99.5 + 16.5 * k for k in range(1, 9)]
    road = first.path.length + last.path.length
    traffic = [
        vehicle(800 + i, _track(first.pose(target, s), speed, 600, road - s - 5.0))
        for i, s in enumerate(centres)
    ]
    start = first.pose(ego_lane, ego_s)
    goal = _lanes_goal([last[target]])
    problem = _problem(1, start, speed, goal, (1, 600))
    tags = ("urban", "multi_lane", "lane_change", "traffic_jam", "simulated")
    return _scenario(name, b, problem, traffic, tags)


def merge_dense_right() -> Scenario:
    """The ego's left lane ends; the platoon on the right has one long gap behind the ego."""
    return _merge_dense("merge_dense_right", "right")


def merge_dense_left() -> Scenario:
    """The ego's right lane ends; the platoon on the left has one long gap behind the ego."""
    return _merge_dense("merge_dense_left", "left")


def highway_exit_lane() -> Scenario:
    """Two-lane highway, ego in the right lane, an exit lane opening on its right: one change off."""
    b = MapBuilder()
    main = b.section(RoadPath(Pose(0.0, 0.0, 0.0)).straight(300.0), [1, 2], HIGHWAY, speed=kmh(120))
    taper = b.section(
        RoadPath(main.end).straight(200.0),
        [0, 1, 2],
        HIGHWAY,
        sign=b.sign_of(main[1]),
        lane_types={0: ("highway", "exitRamp")},
    )
    b.link(main, taper, {1: 1, 2: 2})
    on = b.section(RoadPath(taper.end).straight(300.0), [1, 2], HIGHWAY, sign=b.sign_of(main[1]))
    b.link(taper, on, {1: 1, 2: 2})
    ramp = b.section(
        RoadPath(taper.end).turn(300.0, -15.0, step=5.0).straight(120.0),
        [0],
        ("highway", "exitRamp"),
        speed=kmh(80),
    )
    b.connect(taper[0], ramp[0])
    road = main.path.length + taper.path.length + on.path.length
    traffic = [
        vehicle(800 + i, _track(main.pose(2, s), 33.0, 300, road - s - 5.0))
        for i, s in enumerate((20.0, 140.0))
    ]
    problem = _problem(1, main.pose(1, 40.0), 28.0, _lanes_goal([ramp[0]]), (1, 400))
    return _scenario(
        "highway_exit_lane",
        b,
        problem,
        traffic,
        ("highway", "multi_lane", "lane_change", "slip_road", "simulated"),
    )


def leave_garage() -> Scenario:
    """The ego stands in a parking lot at the end of a two-way access road; the goal lies at the
    road's far end, reached by leaving the lot onto the outbound lane."""
    b = MapBuilder()
    path = RoadPath(Pose(0.0, 0.0, 0.0)).straight(120.0, step=10.0)
    inbound = b.section(path, [0], speed=kmh(30))
    outbound = b.oncoming(path, 1, b.sign_of(inbound[0]))
    b.opposite(inbound[0], outbound)
    spots = _parking_lot(b, inbound.end)
    parked = [_parked_car(900 + i, spot) for i, spot in enumerate(spots) if i in (0, 2, 4, 6, 8)]
    start = inbound.end.ahead(15.0, 0.5 * LANE_WIDTH + 1.0)  # in the aisle, facing the way out
    start = Pose(start.x, start.y, math.pi)
    far_end = Pose(20.0, 1.5 * LANE_WIDTH, math.pi)
    problem = _problem(1, start, 0.0, _rect_goal(far_end, 20.0, LANE_WIDTH - 1.0), (1, 900))
    return _scenario("leave_garage", b, problem, parked, ("urban", "simulated"))


def evade_stopped_car() -> Scenario:
    """At 70 km/h a car comes into view 19 m ahead, standing with its front 2 m into the ego's lane
    (it waited hidden in a driveway, out of sight until then); the left lane is free: full braking
    (24 m) cannot avoid it, evading can."""
    b = MapBuilder()
    road = b.section(RoadPath(Pose(0.0, 0.0, 0.0)).straight(300.0, step=10.0), [0, 1], speed=kmh(70))
    start = road.pose(0, 10.0)
    seen, x_car = 20, 71.0
    hidden, shown = (x_car, -30.0), (x_car, -0.25)
    points = [hidden if k < seen else shown for k in range(131)]
    car = vehicle(800, _facing(points, [0.0] * len(points), math.pi / 2))
    goal = _road_end_goal(road.pose(0, 270.0), road.pose(1, 270.0))
    problem = _problem(1, start, kmh(70), goal, (1, 600))
    return _scenario(
        "evade_stopped_car", b, problem, [car], ("urban", "multi_lane", "critical", "evasive", "simulated")
    )


def urban_overtake() -> Scenario:
    """A slow vehicle (15 km/h) ahead of ego in the right lane of a two-lane urban road at 50 km/h,
    the left lane free: overtaking pays by URBAN_DRIVING's cost (the route needs no lane change)."""
    b = MapBuilder()
    road = b.section(RoadPath(Pose(0.0, 0.0, 0.0)).straight(500.0, step=10.0), [0, 1], speed=kmh(50))
    slow = vehicle(
        800, _track(road.pose(0, 60.0), kmh(15), 600, 420.0), obstacle_type="truck", length=7.0, width=2.3
    )
    goal = _road_end_goal(road.pose(0, 470.0), road.pose(1, 470.0))
    problem = _problem(1, road.pose(0, 10.0), 10.0, goal, (1, 600))
    return _scenario(
        "urban_overtake", b, problem, [slow], ("urban", "multi_lane", "lane_change", "simulated")
    )


def signalised_junction() -> Scenario:
    """A four-way crossroads with a traffic light on the ego's incoming: red for the first 9 s, then
    green; the ego arrives at 50 km/h, stops at the line and goes on green."""
    b = MapBuilder()
    box, approach = 2 * LANE_WIDTH, 100.0
    incoming = b.section(RoadPath(Pose(0.0, 0.0, 0.0)).straight(approach, step=10.0), [0], speed=kmh(50))
    inside = b.section(
        RoadPath(incoming.end).straight(box), [0], ("urban", "intersection"), sign=b.sign_of(incoming[0])
    )
    outgoing = b.section(RoadPath(inside.end).straight(approach, step=10.0), [0], sign=b.sign_of(incoming[0]))
    b.link(incoming, inside, {0: 0})
    b.link(inside, outgoing, {0: 0})
    cross_in = b.section(
        RoadPath(Pose(approach + box, -approach, math.pi / 2)).straight(approach, step=10.0),
        [0],
        speed=kmh(50),
    )
    cross = b.section(
        RoadPath(cross_in.end).straight(box), [0], ("urban", "intersection"), sign=b.sign_of(cross_in[0])
    )
    b.link(cross_in, cross, {0: 0})
    b.intersection(
        [
            {"incoming": [incoming[0]], "straight": [inside[0]]},
            {"incoming": [cross_in[0]], "straight": [cross[0]]},
        ]
    )
    light_id = b.new_id()
    light = TrafficLight(
        light_id,
        (TrafficLightCycleElement("red", 90), TrafficLightCycleElement("green", 600)),
        position=incoming.end.ahead(-1.0, -1.5).point,
    )
    lanelets, signs, intersections = b.freeze()
    governed = lanelets[incoming[0]]
    lanelets = {**lanelets, incoming[0]: replace(governed, traffic_lights=(light_id,))}
    problem = _problem(1, incoming.pose(0, 30.0), kmh(50), _lanes_goal([outgoing[0]]), (1, 600))
    name = "signalised_junction"
    return Scenario(
        time_step=TIME_STEP,
        benchmark_id=CATALOGUE[name].benchmark_id,
        lanelets=lanelets,
        traffic_signs=signs,
        traffic_lights={light_id: light},
        intersections=intersections,
        obstacles={},
        planning_problems={problem.planning_problem_id: problem},
        location=Location(),
        tags=("urban", "intersection", "simulated"),
        author="arbitration-harness",
        affiliation="arbitration-harness built-in scenario library",
        source="authored by scenario_library.library.build",
        date="2026-01-01",
    )


def lost_route() -> Scenario:
    """The goal lies on a road the ego's one-way road never reaches: no route, so nothing but the
    fallback applies, and SafeStop brings the car to a stop at the road's edge."""
    b = MapBuilder()
    road = b.section(RoadPath(Pose(0.0, 0.0, 0.0)).straight(200.0, step=10.0), [0], speed=kmh(50))
    elsewhere = b.section(RoadPath(Pose(0.0, 40.0, math.pi)).straight(100.0, step=10.0), [0], speed=kmh(50))
    problem = _problem(1, road.pose(0, 20.0), 12.0, _lanes_goal([elsewhere[0]]), (1, 300))
    return _scenario("lost_route", b, problem, [], ("urban", "simulated"))


BUILDERS: dict[str, Callable[[], Scenario]] = {
    "paper_route": paper_route,
    "highway_merge": highway_merge,
    "highway_exit": highway_exit,
    "highway_dense": highway_dense,
    "cut_in": cut_in,
    "pedestrian_crossing": pedestrian_crossing,
    "unavoidable_obstacle": unavoidable_obstacle,
    "emergency_in_parking": emergency_in_parking,
    "urban_intersection": urban_intersection,
    "merge_dense_right": merge_dense_right,
    "merge_dense_left": merge_dense_left,
    "highway_exit_lane": highway_exit_lane,
    "leave_garage": leave_garage,
    "evade_stopped_car": evade_stopped_car,
    "lost_route": lost_route,
    "urban_overtake": urban_overtake,
    "signalised_junction": signalised_junction,
    "right_before_left": right_before_left,
}
"""Every built-in scenario's authoring function, by name."""


def build(name: str) -> Scenario:
    """Author one built-in scenario."""
    return BUILDERS[name]()


def main(argv: list[str] | None = None) -> int:
    """Write every built-in scenario (or those named) to the package directory."""
    from scenario_library.commonroad import write

    names = (argv if argv is not None else sys.argv[1:]) or list(BUILDERS)
    for name in names:
        target = Path(LIBRARY_DIR) / CATALOGUE[name].file_name
        write(build(name), target)
        target.chmod(0o644)  # package data must be readable by every user of an installation
        print(f"wrote {target}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
