"""Example graphs where each property holds or fails in a known way, and synthetic graphs for benchmarks.

Every builder returns a fresh :class:`Example` (graphs carry state). ``expect`` names the status each
standard property should have, so tests, the benchmark and ``arbiter verify`` share one source.
"""

from __future__ import annotations

import random
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any

from arbitration import (
    TRUE,
    Arbitrator,
    Behavior,
    CostArbitrator,
    Domain,
    PriorityArbitrator,
    RandomArbitrator,
    SequenceArbitrator,
    boolean,
    real,
)
from arbitration.conditions import Condition, all_of
from verification.claims import selected
from verification.invariants import Invariant, invariant
from verification.result import Status

__all__ = [
    "EXAMPLES",
    "Example",
    "blocking_parking",
    "damped_cost",
    "evadable",
    "gap",
    "imminent",
    "lane_cost",
    "left_cost",
    "missing_fallback",
    "oscillating_cost",
    "parking_distance",
    "partial_fallback",
    "safe_driving",
    "shadowed_behavior",
    "synthetic",
    "velocity",
]


@dataclass(frozen=True, slots=True)
class Example:
    """A graph, its domain, per-tick change bounds for bounded properties, claims and expected statuses."""

    name: str
    root: Arbitrator
    domain: Domain
    steps: Mapping[str, float] = field(default_factory=dict)
    invariants: tuple[Invariant, ...] = ()
    expect: Mapping[str, Status] = field(default_factory=dict)
    description: str = ""


def _command(name: str) -> Callable[[Any], str]:
    def command(context: Any) -> str:
        return name

    return command


def _behavior(
    name: str, invocation: Condition | bool, commitment: Condition | bool | None = None
) -> Behavior:
    return Behavior(name, invocation, commitment, command=_command(name))


velocity = real("ego.velocity", unit="m/s", low=0.0, high=60.0)
imminent = boolean("collision.imminent")
evadable = boolean("collision.evadable")
parking_distance = real("parking.distance", unit="m", low=0.0, high=500.0)
gap = real("left.gap", unit="m", low=0.0, high=200.0)
lane_cost = real("ego_lane.cost", unit="", low=0.0, high=10.0)
left_cost = real("left_lane.cost", unit="", low=0.0, high=10.0)

_EMERGENCY_CLAIM = invariant(
    "emergency_first", imminent.implies(selected("EmergencyStop") | selected("EvadeObject"))
)


def _driving(parking_interruptable: bool) -> PriorityArbitrator:
    root = PriorityArbitrator("AUTOMATED_DRIVING")
    emergency = PriorityArbitrator("AVOID_COLLISION_IN_LAST_RESORT")
    emergency.add(_behavior("EvadeObject", imminent & evadable))
    emergency.add(_behavior("EmergencyStop", imminent))
    parking = PriorityArbitrator("PARKING")
    parking.add(
        _behavior(
            "ParkNearGoal",
            (velocity < 2.0) & (parking_distance < 30.0),
            commitment=parking_distance < 40.0,
        )
    )
    root.add(emergency)
    root.add(parking, interruptable=parking_interruptable)
    root.add(_behavior("ChangeLane", (velocity > 5.0) & (gap > 30.0)), interruptable=True)
    root.add(_behavior("FollowEgoLane", velocity > 1.0), interruptable=True)
    root.add(_behavior("SafeStop", TRUE), interruptable=True, fallback=True)
    return root


def _driving_domain() -> Domain:
    return Domain([velocity, imminent, evadable, parking_distance, gap])


def safe_driving() -> Example:
    """Emergency branch first, interruptable parking, a true fallback: every property holds."""
    root = PriorityArbitrator("AUTOMATED_DRIVING")
    emergency = PriorityArbitrator("AVOID_COLLISION_IN_LAST_RESORT")
    emergency.add(_behavior("EvadeObject", imminent & evadable))
    emergency.add(_behavior("EmergencyStop", imminent))
    parking = PriorityArbitrator("PARKING")
    parking.add(
        _behavior(
            "ParkNearGoal", (velocity < 2.0) & (parking_distance < 30.0), commitment=parking_distance < 40.0
        )
    )
    root.add(emergency)
    root.add(parking, interruptable=True)
    root.add(_behavior("ChangeLane", (velocity > 5.0) & (gap > 30.0)), interruptable=True)
    root.add(_behavior("FollowEgoLane", velocity > 1.0), interruptable=True)
    root.add(_behavior("SafeStop", TRUE), interruptable=True, fallback=True)
    return Example(
        "safe_driving",
        root,
        _driving_domain(),
        steps={"ego.velocity": 1.0},
        invariants=(_EMERGENCY_CLAIM,),
        expect={
            "no_undefined_state": "proved",
            "no_undefined_state (robust)": "proved",
            "fallback_reachable": "proved",
            "no_dead_behavior": "proved",
            "invariant emergency_first": "proved",
        },
        description="all properties hold",
    )


def missing_fallback() -> Example:
    """No fallback: between 1 and 2 m/s far from parking nothing applies (undefined state)."""
    root = PriorityArbitrator("AUTOMATED_DRIVING")
    root.add(_behavior("FollowEgoLane", velocity > 2.0))
    root.add(_behavior("ParkNearGoal", velocity < 1.0))
    return Example(
        "missing_fallback",
        root,
        Domain([velocity]),
        expect={"no_undefined_state": "counterexample", "fallback_reachable": "counterexample"},
        description="no fallback: a speed gap where no option applies",
    )


def partial_fallback() -> Example:
    """A fallback whose invocation is not always true: above 50 m/s SafeStop does not apply."""
    root = PriorityArbitrator("AUTOMATED_DRIVING")
    root.add(_behavior("ParkNearGoal", velocity < 1.0))
    root.add(_behavior("SafeStop", velocity <= 50.0), fallback=True)
    return Example(
        "partial_fallback",
        root,
        Domain([velocity]),
        expect={"no_undefined_state": "counterexample", "fallback_reachable": "counterexample"},
        description="fallback invocation ego.velocity <= 50.0 is not valid on [0, 60] m/s",
    )


def shadowed_behavior() -> Example:
    """ChangeLane needs more than FollowEgoLane, which ranks above it: ChangeLane is dead."""
    root = PriorityArbitrator("AUTOMATED_DRIVING")
    root.add(_behavior("FollowEgoLane", velocity > 1.0))
    root.add(_behavior("ChangeLane", (velocity > 5.0) & (gap > 30.0)))
    root.add(_behavior("SafeStop", TRUE), interruptable=True, fallback=True)
    return Example(
        "shadowed_behavior",
        root,
        Domain([velocity, gap]),
        expect={"no_dead_behavior": "counterexample", "no_undefined_state": "proved"},
        description="ChangeLane is shadowed by the higher-priority FollowEgoLane",
    )


def blocking_parking() -> Example:
    """A non-interruptable parking branch keeps control while committed, blocking the emergency branch."""
    return Example(
        "blocking_parking",
        _driving(parking_interruptable=False),
        _driving_domain(),
        invariants=(_EMERGENCY_CLAIM,),
        expect={"invariant emergency_first": "counterexample", "no_undefined_state": "proved"},
        description="PARKING is not interruptable: committed ParkNearGoal wins over EmergencyStop",
    )


def _lane_choice(hysteresis: float) -> PriorityArbitrator:
    root = PriorityArbitrator("AUTOMATED_DRIVING")
    urban = CostArbitrator("URBAN_DRIVING", hysteresis=hysteresis)
    urban.add(
        _behavior("FollowEgoLane", lane_cost < 9.0, commitment=TRUE), cost=lane_cost, interruptable=True
    )
    urban.add(
        _behavior("ChangeLaneLeft", left_cost < 9.0, commitment=TRUE), cost=left_cost, interruptable=True
    )
    root.add(urban)
    root.add(_behavior("SafeStop", TRUE), interruptable=True, fallback=True)
    return root


def oscillating_cost() -> Example:
    """Two lanes whose costs drift by up to 0.25 per tick, no hysteresis: the choice flips back and forth."""
    return Example(
        "oscillating_cost",
        _lane_choice(0.0),
        Domain([lane_cost, left_cost]),
        steps={"ego_lane.cost": 0.25, "left_lane.cost": 0.25},
        expect={"bounded no_oscillation": "counterexample", "no_undefined_state": "proved"},
        description="cost arbitrator URBAN_DRIVING without hysteresis oscillates",
    )


def damped_cost() -> Example:
    """The same lanes with a hysteresis of 1.0: no oscillation for any number of ticks (k-induction)."""
    return Example(
        "damped_cost",
        _lane_choice(1.0),
        Domain([lane_cost, left_cost]),
        steps={"ego_lane.cost": 0.25, "left_lane.cost": 0.25},
        expect={"bounded no_oscillation": "proved", "no_undefined_state": "proved"},
        description="hysteresis 1.0 > twice the per-tick cost drift prevents oscillation",
    )


EXAMPLES: dict[str, Callable[[], Example]] = {
    "safe_driving": safe_driving,
    "missing_fallback": missing_fallback,
    "partial_fallback": partial_fallback,
    "shadowed_behavior": shadowed_behavior,
    "blocking_parking": blocking_parking,
    "oscillating_cost": oscillating_cost,
    "damped_cost": damped_cost,
}


# -------------------------------------------------------------------------------------------------
# Synthetic graphs


def synthetic(
    leaves: int,
    *,
    variables: int = 10,
    depth: int = 3,
    seed: int = 0,
    interruptable_top: bool = True,
    atoms: tuple[int, int] = (3, 5),
) -> tuple[Arbitrator, Domain]:
    """A random graph of ``leaves`` behaviors with ``atoms`` (fewest, most) linear atoms per invocation
    over ``variables`` bounded reals (fewer atoms: broader invocations, more shadowing, harder liveness).

    Arbitrators nest ``depth`` levels below the root, mixing priority, cost (symbolic costs), random and
    sequence policies; the root ends with a ``SafeStop`` fallback so the standard properties are
    non-trivial but decidable. ``interruptable_top=False`` places the root's options interruptable only
    at random, so commitment has something to honour.
    """
    rng = random.Random(seed)
    xs = [real(f"x{i}", low=-10.0, high=10.0) for i in range(variables)]
    counter = {"leaf": 0, "arb": 0}

    def atom() -> Condition:
        a, b = rng.sample(xs, 2)
        coefficient = rng.choice([1, 2, -1, 0.5])
        bound = float(rng.randint(0, 8))
        term = a + b * coefficient if rng.random() < 0.5 else a
        return term < -bound if rng.random() < 0.5 else term >= bound

    def leaf() -> Behavior:
        counter["leaf"] += 1
        name = f"B{counter['leaf']}"
        invocation = all_of(*(atom() for _ in range(rng.randint(*atoms))))
        commitment = all_of(*(atom() for _ in range(rng.randint(1, 2))))
        return _behavior(name, invocation, commitment)

    def arbitrator(level: int, budget: int) -> Arbitrator:
        counter["arb"] += 1
        label = f"A{counter['arb']}"
        kind = rng.choice(["priority", "priority", "cost", "random", "sequence"])
        node: Arbitrator
        if kind == "cost":
            node = CostArbitrator(label, hysteresis=rng.choice([0.0, 0.5]))
        elif kind == "random":
            node = RandomArbitrator(label, seed=rng.randint(0, 99))
        elif kind == "sequence":
            node = SequenceArbitrator(label)
        else:
            node = PriorityArbitrator(label)
        fanout = budget if level >= depth else max(1, min(budget, rng.randint(4, 10)))
        for share in _split(budget, fanout, rng):
            child: Behavior | Arbitrator
            child = arbitrator(level + 1, share) if share > 1 else leaf()
            cost = (rng.choice(xs) + float(rng.randint(0, 5))) if isinstance(node, CostArbitrator) else None
            node.add(child, interruptable=rng.random() < 0.5, cost=cost)
        return node

    root = PriorityArbitrator("ROOT")
    remaining = leaves - 1
    top = max(1, min(remaining, rng.randint(3, 6)))
    for share in _split(remaining, top, rng):
        top = interruptable_top or rng.random() < 0.5
        root.add(arbitrator(2, share) if share > 1 else leaf(), interruptable=top)
    root.add(_behavior("SafeStop", TRUE), interruptable=True, fallback=True)
    return root, Domain(xs)


def _split(total: int, parts: int, rng: random.Random) -> list[int]:
    """``total`` leaves over ``parts`` children, each at least one."""
    parts = max(1, min(parts, total))
    cuts = sorted(rng.sample(range(1, total), parts - 1)) if parts > 1 else []
    bounds = [0, *cuts, total]
    return [bounds[i + 1] - bounds[i] for i in range(parts)]
