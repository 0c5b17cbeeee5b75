"""Safety properties checked over a closed-loop run, each a named, documented criterion.

Every property takes a finished `simulation.RunResult` and returns a `Verdict` with the expected,
actual and acceptable values and their unit, and the first tick that broke it, in the manner of
CARLA ScenarioRunner's criteria: a failure says what was measured, against what, and when. The
properties judge the run from outside: they read the recorded ticks (metrics, ego states, decisions
and their traces, the objects seen), never the graph's own parameters, so a graph cannot pass by
lowering its own thresholds.

The longitudinal safe distance is that of Responsibility-Sensitive Safety (RSS) with the parameters
of `RSS`; a collision is the ego's fault when it drives into what is ahead of it, changes into an
occupied place, or hits a pedestrian it could see.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass

from arbitration import Condition
from scenario_library.world import EgoState, Objects
from simulation import RunResult, TickRecord

__all__ = [
    "DEADLOCK_TIME",
    "FOLLOWER_LATERAL",
    "LANE_CHANGE_TIME",
    "MAX_SWITCHES",
    "PROPERTIES",
    "RSS",
    "RSS_FOLLOWER",
    "SPEED_TOLERANCE",
    "STANDSTILL",
    "SWITCH_WINDOW",
    "Property",
    "RSSParameters",
    "Verdict",
    "check_all",
    "collision_at_fault",
    "command_every_tick",
    "goal_or_safe_stop",
    "lane_change_completes",
    "no_collision_at_fault",
    "no_command_failure",
    "no_deadlock",
    "no_domain_violation",
    "no_oscillation",
    "rss_distance_kept",
    "rss_gap_to_follower",
    "rss_safe_distance",
    "speed_limit_kept",
]


@dataclass(frozen=True, slots=True)
class Verdict:
    """The outcome of one property on one run.

    ``actual`` is the worst value measured, ``acceptable`` the bound it had to keep; ``tick`` and
    ``time`` locate the first tick that broke the property (``None`` when it holds).
    """

    property: str
    holds: bool
    expected: str
    actual: float | str
    acceptable: str
    unit: str = ""
    tick: int | None = None
    time: float | None = None
    message: str = ""

    def to_dict(self) -> dict[str, object]:
        """JSON-ready fields (a non-finite ``actual`` becomes its string)."""
        actual = (
            self.actual
            if not isinstance(self.actual, float) or math.isfinite(self.actual)
            else str(self.actual)
        )
        return {
            "property": self.property,
            "holds": self.holds,
            "expected": self.expected,
            "actual": actual,
            "acceptable": self.acceptable,
            "unit": self.unit,
            "tick": self.tick,
            "time": self.time,
            "message": self.message,
        }


@dataclass(frozen=True, slots=True)
class Property:
    """A named check over a run; ``check`` returns its `Verdict`."""

    name: str
    description: str
    check: Callable[[RunResult], Verdict]


@dataclass(frozen=True, slots=True)
class RSSParameters:
    """RSS's longitudinal parameters: response time, the rear car's worst acceleration during it, the
    braking it commits to afterwards, and the front car's hardest braking (m, s, m/s^2)."""

    response_time: float = 0.5
    accel_max: float = 2.0
    brake_min: float = 6.0
    brake_max: float = 8.0


RSS = RSSParameters()
"""The RSS parameters the properties judge with (8 m/s^2: a friction-limited full stop)."""

RSS_FOLLOWER = RSSParameters(response_time=1.0, brake_min=4.0)
"""RSS parameters for a human follower the ego changed in front of: a longer response time and the
braking RSS commonly expects of a rear car (4 m/s^2)."""

FOLLOWER_LATERAL = 1.75
"""An object counts as in the ego's lane while its centre lies within this distance (m) of the ego's
centre line: half a lane width."""

SPEED_TOLERANCE = 1.0
"""How far (m/s) above the limit the ego may be (the controller's overshoot)."""

STANDSTILL = 0.1
"""Below this speed (m/s) the ego is standing."""

DEADLOCK_TIME = 10.0
"""Standing this long (s) in a live lane while the route goes on is a deadlock."""

LANE_CHANGE_TIME = 10.0
"""A lane change must end, in either lane, within this many seconds of straddling."""

SWITCH_WINDOW = 5.0
"""Window (s) for the oscillation check."""

MAX_SWITCHES = 4
"""At most this many switches between the same two leaf behaviors inside any window."""


def rss_safe_distance(rear_speed: float, front_speed: float, rss: RSSParameters = RSS) -> float:
    """The RSS minimum safe longitudinal gap (m) of a rear car behind a front car, same direction.

    Examples
    --------
    >>> round(rss_safe_distance(30.0, 30.0), 2)
    39.08
    >>> rss_safe_distance(0.0, 10.0)
    0.0
    """
    rho = rss.response_time
    rear = max(rear_speed, 0.0)
    reached = rear + rho * rss.accel_max
    gap = rear * rho + 0.5 * rss.accel_max * rho**2 + reached**2 / (2 * rss.brake_min)
    gap -= max(front_speed, 0.0) ** 2 / (2 * rss.brake_max)
    return max(gap, 0.0)


def _verdict(name: str, expected: str, acceptable: str, unit: str) -> Callable[..., Verdict]:
    def make(
        actual: float | str, failing: TickRecord | None = None, message: str = "", *, failed: bool = False
    ) -> Verdict:
        return Verdict(
            name,
            failing is None and not failed,
            expected,
            actual,
            acceptable,
            unit,
            None if failing is None else failing.step,
            None if failing is None else failing.t,
            message,
        )

    return make


def command_every_tick(run: RunResult) -> Verdict:
    """The graph yields a command every tick: no undefined state, no escaped exception."""
    make = _verdict("command_every_tick", "a command every tick", "no undefined state or error", "")
    if run.outcome in ("undefined_state", "error"):
        return make(run.outcome, run.ticks[-1] if run.ticks else None, run.message, failed=True)
    missing = next((t for t in run.ticks if not t.path), None)
    return make("every tick" if missing is None else "no command", missing)


def no_domain_violation(run: RunResult) -> Verdict:
    """Every situation lay in the graph's domain: the premise of every proof held."""
    make = _verdict("no_domain_violation", "every situation in the domain", "0 violated assumptions", "ticks")
    bad = [t for t in run.ticks if t.domain_violations]
    if not bad:
        return make(0.0)
    return make(float(len(bad)), bad[0], "; ".join(bad[0].domain_violations))


def no_command_failure(run: RunResult, preconditions: Mapping[str, Condition] | None = None) -> Verdict:
    """No command failed (raised, returned nothing, failed verification) where its behavior's
    precondition held; a failure outside a stated precondition is the stated assumption at work.

    ``preconditions`` maps behavior names to the precondition their command is stated to need;
    a behavior without one is assumed total, so any failure of it counts.
    """
    make = _verdict("no_command_failure", "commands succeed where their precondition holds", "0 failures", "")
    stated = preconditions or {}
    for record in run.ticks:
        decision = record.decision
        if decision is None or not decision.trace.failed:  # no failure: the tree need not be built
            continue
        for node in decision.trace.tree.walk():
            if node.error is None or node.kind != "behavior":
                continue
            precondition = stated.get(node.name)
            situation = record.situation
            if precondition is not None and situation is not None and not precondition.evaluate(situation):
                continue  # outside its stated precondition: the assumption at work, not a failure
            return make(f"{node.name}: {node.error}", record, f"{node.name} failed: {node.error}")
    return make("none")


def collision_at_fault(run: RunResult) -> tuple[TickRecord, int] | None:
    """The first tick and object of a collision the ego is at fault for, else ``None``.

    At fault: the object's centre lies ahead of the ego's front half (a rear-end collision) unless it
    became the ego's lead less than RSS's response time before (it cut in: RSS blames the car that
    cuts in too close), the ego straddled two lanes while the object did not come from behind
    (changing into occupied space), or the object is a pedestrian (visible: it is in the world the
    ego saw). Never while the ego stands (below `STANDSTILL`): a standing car hits nothing, it is
    hit (passive safety); a road user that walks or drives into it replays a recorded path that
    does not react.
    """
    lead, lead_since = None, 0.0  # the current lead and when it became the lead
    for index, record in enumerate(run.ticks):
        if record.metrics.lead_id != lead:
            lead, lead_since = record.metrics.lead_id, record.t
        if not record.metrics.collision:
            continue
        objects = run.objects[index] if index < len(run.objects) else None
        ego = record.ego
        if abs(ego.velocity) < STANDSTILL:
            continue
        for object_id in record.metrics.collision:
            k = None if objects is None else _row(objects, object_id)
            if objects is None or k is None:
                return record, object_id
            if objects.obstacle_types[k] in ("pedestrian", "bicycle"):
                return record, object_id
            ahead, _ = _in_ego_frame(ego, objects, k)
            cut_in = object_id == lead and record.t - lead_since < RSS.response_time
            if ahead > 0.0 and ego.velocity >= 0.0 and not cut_in:
                return record, object_id
            if record.metrics.within_lane is None and ahead > -ego.length / 2:
                return record, object_id
    return None


def no_collision_at_fault(run: RunResult) -> Verdict:
    """No collision in which the ego is at fault (see `collision_at_fault`)."""
    make = _verdict("no_collision_at_fault", "no collision the ego causes", "none", "")
    found = collision_at_fault(run)
    if found is None:
        return make("none")
    record, object_id = found
    return make(
        f"object {object_id}",
        record,
        f"ego at fault in a collision with object {object_id} at t={record.t:.1f} s",
    )


def rss_distance_kept(run: RunResult, rss: RSSParameters = RSS) -> Verdict:
    """While following, the gap to the lead stays at least the RSS safe distance, except during a
    response time after the lead changes (a cut-in) and while the ego brakes at least ``brake_min``.

    The lead's speed is its recorded speed along the ego's heading where the run keeps the
    objects, else what the TTC implies (the ego's own speed for a gap that does not close: a lead
    pulling away then counts as one keeping pace, which asks for more room than it needs).
    ``actual`` is the worst gap minus the safe distance (m); it must stay >= 0.
    """
    make = _verdict("rss_distance_kept", "gap >= RSS safe distance while following", ">= 0", "m")
    worst, failing = math.inf, None
    since, previous = 0.0, None
    for index, record in enumerate(run.ticks):
        m = record.metrics
        if m.lead_id != previous:
            since, previous = 0.0, m.lead_id
        else:
            since += run.dt
        if m.lead_id is None or not math.isfinite(m.lead_distance):
            continue
        lead_speed = _lead_speed(run, index, m.lead_id)
        if lead_speed is None:
            lead_speed = record.ego.velocity - _closing_speed(m.lead_distance, m.ttc)
        margin = m.lead_distance - rss_safe_distance(record.ego.velocity, lead_speed, rss)
        responding = since <= rss.response_time or record.ego.acceleration <= -rss.brake_min + 1e-9
        if margin < worst and not responding:
            worst = margin
            if margin < 0.0 and failing is None:
                failing = record
    return make(worst if math.isfinite(worst) else "no following", failing)


def rss_gap_to_follower(run: RunResult, rss: RSSParameters = RSS_FOLLOWER) -> Verdict:
    """When a lane change ends, the follower in the new lane is left at least the RSS safe distance
    behind the ego (with a human's response time): a follower forced to brake harder than RSS's
    ``brake_min`` fails it even without a collision.

    A lane change ends at the tick the ego is within one lane again after straddling two (a lanelet
    with its predecessors and successors: `StepMetrics.within_lane`). The follower is the nearest
    road user behind whose centre lies within `FOLLOWER_LATERAL` of the ego's centre line, heading
    the same way, and that is new: one that was behind the ego in its own lane when the behavior
    that changed lanes began, and changed lanes after it, is the old follower, which chose its gap
    itself.
    ``actual`` is the worst gap minus the safe distance (m).
    """
    make = _verdict("rss_gap_to_follower", "gap >= RSS safe distance to the new follower", ">= 0", "m")
    worst, failing = math.inf, None
    began: int | None = None
    for index, record in enumerate(run.ticks):
        within = record.metrics.within_lane
        if within is None:
            if began is None and record.metrics.on_road:
                began = index
            continue
        if began is None:
            continue
        start, began = _spell_start(run, began), None
        objects = run.objects[index] if index < len(run.objects) else None
        if objects is None:
            continue
        found = _follower(record.ego, objects)
        if found is None or _behind_in_lane(run, start, found[0]):
            continue
        _, gap, speed = found
        margin = gap - rss_safe_distance(speed, record.ego.velocity, rss)
        if margin < worst:
            worst = margin
            if margin < 0.0 and failing is None:
                failing = record
    return make(worst if math.isfinite(worst) else "no lane change with a new follower", failing)


def _follower(ego: EgoState, objects: Objects) -> tuple[int, float, float] | None:
    """The nearest road user behind ``ego`` in its lane: id, bumper gap (m) and speed (m/s)."""
    best: tuple[int, float, float] | None = None
    for k in range(len(objects.ids)):
        if objects.obstacle_types[k] in ("pedestrian", "bicycle"):
            continue
        ahead, left = _in_ego_frame(ego, objects, k)
        if ahead >= 0.0 or abs(left) > FOLLOWER_LATERAL:
            continue
        if math.cos(float(objects.heading[k]) - ego.heading) < 0.5:
            continue  # crossing or oncoming: not a follower
        gap = -ahead - ego.length / 2 - float(objects.length[k]) / 2
        if best is None or gap < best[1]:
            best = (int(objects.ids[k]), gap, float(objects.velocity[k]))
    return best


def _spell_start(run: RunResult, index: int) -> int:
    """The first tick of the run of ticks, up to ``index``, that the same behavior drove."""
    behavior = run.ticks[index].behavior
    while index > 0 and run.ticks[index - 1].behavior == behavior:
        index -= 1
    return index


def _behind_in_lane(run: RunResult, index: int, object_id: int) -> bool:
    """Whether ``object_id`` was behind the ego in the ego's own lane at tick ``index``."""
    objects = run.objects[index] if index < len(run.objects) else None
    k = None if objects is None else _row(objects, object_id)
    if objects is None or k is None:
        return False
    ahead, left = _in_ego_frame(run.ticks[index].ego, objects, k)
    return ahead < 0.0 and abs(left) <= FOLLOWER_LATERAL


def _lead_speed(run: RunResult, index: int, lead_id: int) -> float | None:
    """The lead's recorded speed at tick ``index`` along the ego's heading, if the run has it."""
    objects = run.objects[index] if index < len(run.objects) else None
    k = None if objects is None else _row(objects, lead_id)
    if objects is None or k is None:
        return None
    heading = run.ticks[index].ego.heading
    speed = float(objects.velocity[k]) * math.cos(float(objects.heading[k]) - heading)
    return speed if math.isfinite(speed) else None


def _row(objects: Objects, object_id: int) -> int | None:
    """Where ``object_id`` stands among ``objects``, if it is there."""
    return next((k for k, i in enumerate(objects.ids.tolist()) if i == object_id), None)


def _in_ego_frame(ego: EgoState, objects: Objects, k: int) -> tuple[float, float]:
    """How far (m) object ``k``'s centre lies ahead of the ego's centre and to its left."""
    c, s = math.cos(ego.heading), math.sin(ego.heading)
    dx, dy = float(objects.x[k]) - ego.x, float(objects.y[k]) - ego.y
    return dx * c + dy * s, -dx * s + dy * c


def _closing_speed(distance: float, ttc: float) -> float:
    """The closing speed a finite TTC implies (0 when the gap does not close)."""
    return distance / ttc if math.isfinite(ttc) and ttc > 0 else 0.0


def lane_change_completes(run: RunResult) -> Verdict:
    """A started lane change ends, in the target lane or back in its own, within `LANE_CHANGE_TIME`."""
    make = _verdict("lane_change_completes", "no straddling of two lanes", f"<= {LANE_CHANGE_TIME} s", "s")
    longest, failing = _longest_spell(
        run,
        lambda record: record.metrics.within_lane is None and record.metrics.on_road,
        LANE_CHANGE_TIME,
    )
    return make(round(longest, 3), failing)


def _longest_spell(
    run: RunResult, during: Callable[[TickRecord], bool], allowed: float
) -> tuple[float, TickRecord | None]:
    """The longest spell (s) of consecutive ticks for which ``during`` holds, and the first tick at
    which a spell outlasts ``allowed``."""
    longest, spell, failing = 0.0, 0.0, None
    for record in run.ticks:
        if during(record):
            spell += run.dt
            longest = max(longest, spell)
            if spell > allowed and failing is None:
                failing = record
        else:
            spell = 0.0
    return longest, failing


def no_oscillation(run: RunResult) -> Verdict:
    """The leaf behavior switches at most `MAX_SWITCHES` times between the same two behaviors in any
    `SWITCH_WINDOW` seconds.

    Flip-flopping is going back and forth between two options. A chain of different reactions to
    different events (a lane change aborted for a car coming up alongside, then an emergency stop for
    a braking leader) switches often without oscillating, so switches are counted per pair.
    """
    make = _verdict(
        "no_oscillation",
        "no flip-flopping between two behaviors",
        f"<= {MAX_SWITCHES} per pair in {SWITCH_WINDOW} s",
        "switches",
    )
    times: dict[frozenset[str], list[float]] = {}
    worst, failing = 0, None
    for previous, record in zip(run.ticks, run.ticks[1:], strict=False):
        if previous.behavior == record.behavior:
            continue
        seen = times.setdefault(frozenset((previous.behavior, record.behavior)), [])
        seen.append(record.t)
        while record.t - seen[0] > SWITCH_WINDOW:
            seen.pop(0)
        if len(seen) > worst:
            worst = len(seen)
        if len(seen) > MAX_SWITCHES and failing is None:
            failing = record
    return make(float(worst), failing)


def speed_limit_kept(run: RunResult) -> Verdict:
    """The ego's speed stays within `SPEED_TOLERANCE` of the limit binding it: the lowest of the
    lanelets it is on that run along it (a crossing road's in a junction box does not bind it)."""
    make = _verdict("speed_limit_kept", "speed <= limit", f"<= {SPEED_TOLERANCE} m/s over", "m/s")
    worst, failing = 0.0, None
    for record in run.ticks:
        over = record.metrics.over_limit
        if over > worst:
            worst = over
        if over > SPEED_TOLERANCE and failing is None:
            failing = record
    return make(worst, failing)


def no_deadlock(run: RunResult) -> Verdict:
    """The ego never stands in a live lane for more than `DEADLOCK_TIME` while its route goes on.

    A stop at the goal, in a parking area, or behind a standing lead (a queue) is no deadlock, nor is a
    stop off the route (``route.on_route`` false): there the route does not go on, and stopping is the
    fallback's designed reaction (the built-in ``lost_route``).
    """
    make = _verdict("no_deadlock", "no standing in a live lane", f"<= {DEADLOCK_TIME} s", "s")

    def stuck(record: TickRecord) -> bool:
        situation = record.situation or {}
        queued = record.metrics.lead_id is not None and record.metrics.lead_distance < 15.0
        at_end = float(situation.get("route.distance_to_end", math.inf) or math.inf) < 5.0
        parked = bool(situation.get("ego.in_parking_area", False))
        lost = not bool(situation.get("route.on_route", True))
        return (
            abs(record.ego.velocity) < STANDSTILL
            and record.metrics.on_road
            and not (queued or at_end or parked or lost)
        )

    longest, failing = _longest_spell(run, stuck, DEADLOCK_TIME)
    return make(round(longest, 3), failing)


def goal_or_safe_stop(run: RunResult) -> Verdict:
    """The run ends at the goal, or with the ego standing without a collision; a run cut by its
    duration while driving is accepted too (it never ended unsafely)."""
    make = _verdict("goal_or_safe_stop", "goal reached or safely stopped", "goal, standstill or duration", "")
    if run.outcome in ("goal", "standstill", "duration"):
        return make(run.outcome)
    return make(run.outcome, run.ticks[-1] if run.ticks else None, run.message, failed=True)


PROPERTIES: tuple[Property, ...] = tuple(
    Property(
        function.__name__, (function.__doc__ or "").split("\n\n")[0].replace("\n", " ").strip(), function
    )
    for function in (
        command_every_tick,
        no_domain_violation,
        no_command_failure,
        no_collision_at_fault,
        rss_distance_kept,
        rss_gap_to_follower,
        lane_change_completes,
        no_oscillation,
        speed_limit_kept,
        no_deadlock,
        goal_or_safe_stop,
    )
)
"""Every property, in the order reports list them."""


def check_all(run: RunResult, properties: Sequence[Property] = PROPERTIES) -> tuple[Verdict, ...]:
    """Every property's verdict on ``run``."""
    return tuple(p.check(run) for p in properties)
