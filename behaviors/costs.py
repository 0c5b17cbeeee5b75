"""The cost estimators of the paper's cost arbitrators (III-D, IV-B).

URBAN_DRIVING and HIGHWAY_DRIVING: ``J = -v_hat + n_LCNeeded * J_LCNeeded (+ J_LCManeuver for lane
changes)`` with ``v_hat`` estimated from the maneuver corridor's length and speed limits, capped by a
slower vehicle ahead in the maneuver's lane, so overtaking pays. The last-resort
arbitrator costs its options by their expected damage.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from arbitration import Candidate
from behaviors import parameters as p
from behaviors.maneuvers import lane_changes_after, situation_of
from behaviors.situation import collision_assessment
from scenario_library.commands import CorridorCommand
from scenario_library.world import World

__all__ = [
    "LEADER_HORIZON",
    "MERGE_PREPARATION",
    "CostInputs",
    "ManeuverCost",
    "expected_damage",
    "expected_velocity",
    "highway_cost",
    "lane_changes_needed_after",
    "maneuver_cost",
    "merge_preparation_side",
    "stops_for_route",
    "traffic_inputs",
    "urban_cost",
    "urban_inputs",
]

LEADER_HORIZON = 120.0
"""A slower vehicle this close (m) ahead in the maneuver's lane caps the highway ``v_hat``."""


def expected_velocity(command: CorridorCommand, *, stop_at_end: bool | None = None) -> float:
    """``v_hat`` (m/s): mean speed along the corridor at its velocity objectives, stopping at its end
    unless it is open (or ``stop_at_end`` says otherwise)."""
    stations = command.stations
    velocities = np.maximum(command.velocities, 1e-3)
    time = float(np.sum(np.diff(stations) / velocities[:-1]))
    if (not command.open_end) if stop_at_end is None else stop_at_end:
        time += float(velocities[-1]) / (2.0 * p.STOP_DECELERATION)
    return command.length / time if time > 0 else 0.0


def stops_for_route(command: CorridorCommand, lane_changes_due: int) -> bool:
    """Whether ``v_hat`` charges a stop at the corridor's end: where the command stops there, and where
    a lane change is due by its end (the car must stop there to keep to the route if it cannot change).

    A lane-change corridor whose lane and route go on is open (the car never halts in a live lane
    there) and is charged no stop; one that ends where the next change is due is charged the stop,
    as FollowEgoLane's corridor at point E is.
    """
    if not command.open_end:
        return True
    return lane_changes_due > 0 and command.length < p.CORRIDOR_HORIZON - 1.0


def lane_changes_needed_after(command: CorridorCommand, world: World) -> int:
    """Lane changes the route still needs within the corridor's length after this maneuver."""
    return lane_changes_after(world, command.reference, command.lanelet_ids, command.length)


def maneuver_cost(v_hat: float, lane_changes_needed: int, lane_change: bool) -> float:
    """``J = -v_hat + n_LCNeeded * J_LCNeeded (+ J_LCManeuver)`` in m/s.

    Examples
    --------
    >>> kmh = 1 / 3.6
    >>> round(maneuver_cost(25.0 * kmh, 1, False) / kmh, 6)
    -15.0
    >>> round(maneuver_cost(33.4 * kmh, 0, True) / kmh, 6)
    -28.4
    """
    return -v_hat + lane_changes_needed * p.J_LC_NEEDED + (p.J_LC_MANEUVER if lane_change else 0.0)


@dataclass(frozen=True, slots=True)
class CostInputs:
    """What the cost of one maneuver depends on."""

    v_hat: float
    lane_changes_needed: int
    lane_change: bool


_INPUTS: dict[tuple[int, int, int], tuple[object, object, object, CostInputs]] = {}
"""Cost inputs by corridor: a behavior keeps its corridor over many ticks, refreshing only objects."""


def urban_inputs(command: object, world: World) -> CostInputs | None:
    """The cost inputs of a corridor command: ``v_hat`` and ``n_LCNeeded`` off its corridor."""
    if not isinstance(command, CorridorCommand):
        return None
    key = (id(command.reference), id(command.velocities), id(world.route))
    found = _INPUTS.get(key)
    if (
        found is not None
        and found[0] is command.reference
        and found[1] is command.velocities
        and found[2] is world.route
    ):
        return found[3]
    side = merge_preparation_side(command)
    if side is not None:
        inputs = _prepared_lane_change(command, world, side)
    else:
        needed = lane_changes_needed_after(command, world)
        inputs = CostInputs(
            expected_velocity(command, stop_at_end=stops_for_route(command, needed)),
            needed,
            command.variant.is_lane_change,
        )
    if len(_INPUTS) > 512:
        _INPUTS.clear()
    _INPUTS[key] = (command.reference, command.velocities, world.route, inputs)
    return inputs


MERGE_PREPARATION = ("approach_gap_", "indicate_")
"""Variants of MERGE_INTO_LANE's first two phases: they prepare the lane change its last phase drives."""


def merge_preparation_side(command: CorridorCommand) -> str | None:
    """The side (``left``/``right``) of the lane change a merge-preparation command prepares, if it is one."""
    name = command.variant.name
    for prefix in MERGE_PREPARATION:
        if name.startswith(prefix):
            return name[len(prefix) :]
    return None


def _prepared_lane_change(command: CorridorCommand, world: World, side: str) -> CostInputs:
    """A merge-preparation command is costed as the lane change it prepares: ``v_hat`` the target lane's
    speed limit (its speed adaptation is a means, not the maneuver's outcome), ``n_LCNeeded`` after the
    change, plus ``J_LCManeuver``. Costed as a lane follower instead, the sequence would never pay:
    it follows the ego lane more slowly than FollowEgoLane does."""
    network = world.network
    targets = tuple(
        t for lid in command.lanelet_ids if lid in network and (t := network.neighbour(lid, side)) is not None
    )
    limits = [network.speed_limit(t) for t in targets]
    known = [v for v in limits if v is not None]
    v_hat = min(known) if known else float(np.max(command.velocities))
    return CostInputs(v_hat, lane_changes_after(world, command.reference, targets, command.length), True)


def traffic_inputs(command: object, world: World) -> CostInputs | None:
    """As :func:`urban_inputs`, with ``v_hat`` capped by a slower leader in the maneuver's lane."""
    inputs = urban_inputs(command, world)
    if inputs is None or not isinstance(command, CorridorCommand):
        return inputs
    leader = _leader_velocity(command, world)
    return CostInputs(min(inputs.v_hat, leader), inputs.lane_changes_needed, inputs.lane_change)


@dataclass(frozen=True, slots=True)
class ManeuverCost:
    """A batch estimator costing every candidate by :func:`maneuver_cost` of its inputs."""

    inputs: Callable[[object, World], CostInputs | None]

    def __call__(self, candidates: Sequence[Candidate], context: Any) -> list[float]:
        costs: list[float] = []
        for candidate in candidates:
            found = self.inputs(candidate.command, context)
            costs.append(
                0.0
                if found is None
                else maneuver_cost(found.v_hat, found.lane_changes_needed, found.lane_change)
            )
        return costs


urban_cost = ManeuverCost(traffic_inputs)
"""URBAN_DRIVING's estimator: a slower leader in a maneuver's lane caps its ``v_hat`` in town too, so
that overtaking a slow leader on a multi-lane road pays when the cost says so."""


def _leader_velocity(command: CorridorCommand, world: World) -> float:
    situation = situation_of(world)
    if situation is None or merge_preparation_side(command) is not None:
        return math.inf
    name = command.variant.name
    if name == "change_left":
        gap, velocity = situation["left.gap_ahead"], situation["left.velocity_ahead"]
    elif name == "change_right":
        gap, velocity = situation["right.gap_ahead"], situation["right.velocity_ahead"]
    else:
        gap, velocity = situation["lead.distance"], situation["lead.velocity"]
    return float(velocity) if float(gap) < LEADER_HORIZON else math.inf


highway_cost = ManeuverCost(traffic_inputs)
"""HIGHWAY_DRIVING's estimator."""


def expected_damage(candidates: Sequence[Candidate], context: Any) -> list[float]:
    """Expected damage of each last-resort maneuver, from the tick's collision assessment."""
    assessment = collision_assessment(context) if isinstance(context, World) else None
    costs: list[float] = []
    for candidate in candidates:
        if assessment is None:
            costs.append(0.0)
        elif candidate.option.name.startswith("Evade"):
            costs.append(float(assessment.damage_evade))
        else:
            costs.append(float(assessment.damage_stop))
    return costs
