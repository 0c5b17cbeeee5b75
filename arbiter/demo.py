"""``arbiter demo``: build the paper's experiment graph (Fig. 5) over symbolic conditions, tick it through a
scripted drive and print each decision with its trace.

The costs are the paper's urban cost, written as symbolic terms so the same graph can be proven:
``J = -v_hat + n_LCNeeded * J_LCNeeded (+ J_LCManeuver for lane changes)``.
"""

from __future__ import annotations

import argparse
from typing import Any

from arbitration import (
    TRUE,
    Behavior,
    CostArbitrator,
    Domain,
    PriorityArbitrator,
    Situation,
    boolean,
    integer,
    real,
    to_dot,
)

__all__ = [
    "DOMAIN",
    "GAP_OK",
    "J_LC_MANEUVER",
    "J_LC_NEEDED",
    "KMH",
    "LANES",
    "NEEDED",
    "ON_ROUTE",
    "PARKED",
    "PARKING_DISTANCE",
    "R_MAX_PARKING",
    "SCRIPT",
    "VELOCITY",
    "V_HAT",
    "V_MAX_PARKING",
    "experiment_graph",
    "register",
    "run",
]

KMH = 1.0 / 3.6
J_LC_NEEDED = 10.0 * KMH
J_LC_MANEUVER = 5.0 * KMH
V_MAX_PARKING = 1.0
R_MAX_PARKING = 30.0

VELOCITY = real("ego.velocity", unit="m/s", low=0.0, high=40.0, description="ego speed")
ON_ROUTE = boolean("route.on_route", description="ego pose matches a lanelet of the route")
PARKING_DISTANCE = real("parking.distance", unit="m", low=0.0, high=1e4, description="to the parking lot")
PARKED = boolean("parking.reached", description="parking position reached within r_min")
LANES = ("follow", "left", "right")
V_HAT = {lane: real(f"{lane}.v_hat", unit="m/s", low=0.0, high=40.0) for lane in LANES}
NEEDED = {lane: integer(f"{lane}.lane_changes_needed", low=0, high=5) for lane in LANES}
GAP_OK = {lane: boolean(f"{lane}.gap_ok", description="safe gap in the target lane") for lane in LANES[1:]}

DOMAIN = Domain(
    [VELOCITY, ON_ROUTE, PARKING_DISTANCE, PARKED, *V_HAT.values(), *NEEDED.values(), *GAP_OK.values()]
)


def _command(name: str) -> Any:
    return lambda context: f"{name} corridor"


def experiment_graph() -> PriorityArbitrator:
    """The arbitration graph of the paper's experiment (Fig. 5), with symbolic conditions and costs."""
    urban = CostArbitrator("URBAN_DRIVING", hysteresis=1.0 * KMH)
    urban.add(
        Behavior("FollowEgoLane", invocation=ON_ROUTE, command=_command("FollowEgoLane")),
        interruptable=True,
        cost=NEEDED["follow"] * J_LC_NEEDED - V_HAT["follow"],
    )
    for lane in ("left", "right"):
        name = f"ChangeLane{lane.capitalize()}"
        urban.add(
            Behavior(name, invocation=ON_ROUTE & GAP_OK[lane], command=_command(name)),
            interruptable=True,
            cost=NEEDED[lane] * J_LC_NEEDED + J_LC_MANEUVER - V_HAT[lane],
        )
    root = PriorityArbitrator("AUTOMATED_DRIVING", domain=DOMAIN)
    park = Behavior(
        "ParkNearGoal",
        invocation=(VELOCITY < V_MAX_PARKING) & (PARKING_DISTANCE < R_MAX_PARKING) & ~PARKED,
        commitment=~PARKED,
        command=_command("ParkNearGoal"),
    )
    root.add(park)
    # Interruptable, so that ParkNearGoal takes over once the car has stopped at the end of the route.
    root.add(urban, interruptable=True)
    root.add(
        Behavior("SafeStop", invocation=TRUE, command=lambda context: "stop"),
        interruptable=True,
        fallback=True,
    )
    return root


def _situation(**changes: Any) -> Situation:
    values: dict[str, Any] = {
        "ego.velocity": 13.0,
        "route.on_route": True,
        "parking.distance": 900.0,
        "parking.reached": False,
    }
    for lane in LANES:
        values[f"{lane}.v_hat"] = 50.0 * KMH
        values[f"{lane}.lane_changes_needed"] = 0
    for lane in ("left", "right"):
        values[f"{lane}.gap_ok"] = False
    values.update({key.replace("__", "."): value for key, value in changes.items()})
    return Situation(values)


SCRIPT: tuple[tuple[str, Situation], ...] = (
    ("leaving the campus", _situation()),
    (
        "point E: the route turns right from the rightmost lane",
        _situation(
            follow__v_hat=25.0 * KMH,
            follow__lane_changes_needed=1,
            right__v_hat=33.4 * KMH,
            right__gap_ok=True,
        ),
    ),
    ("lane change done", _situation()),
    ("stopped at the end of the route", _situation(ego__velocity=0.0, parking__distance=12.0)),
    (
        "parking",
        _situation(ego__velocity=0.8, route__on_route=False, parking__distance=4.0),
    ),
    (
        "parked",
        _situation(ego__velocity=0.0, route__on_route=False, parking__distance=0.2, parking__reached=True),
    ),
)


def register(subparsers: Any) -> None:
    parser = subparsers.add_parser("demo", help="tick the paper's experiment graph through a scripted drive")
    parser.add_argument("--dot", action="store_true", help="also print the graph as Graphviz DOT")
    parser.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    root = experiment_graph()
    for label, situation in SCRIPT:
        decision = root.tick(situation)
        print(f"== {label}: {' -> '.join(decision.path)}")
        print(decision.trace.text())
        print()
    if args.dot:
        print(to_dot(root))
    return 0
