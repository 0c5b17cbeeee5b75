"""Facts about the next intersection that CrossIntersection yields to: its traffic lights.

A lanelet refers to the traffic lights that govern it (CommonRoad ``trafficLightRef``); the light of
the ego lane's last lanelet before the intersection decides whether the ego may enter. Red, yellow
and red-yellow mean stop (yellow: the car is still far enough to stop comfortably, since
CrossIntersection takes over `D_INTERSECTION` before the junction).
"""

from __future__ import annotations

from collections.abc import Sequence

from scenario_library.world import World

__all__ = ["STOP_COLOURS", "light_before", "red_light"]

STOP_COLOURS = frozenset({"red", "yellow", "redYellow", "red_yellow", "amber"})
"""Colours at which the ego does not enter."""


def light_before(world: World, ahead: Sequence[tuple[int, float]], inside: frozenset[int]) -> str | None:
    """The colour of the light governing the ego lane's entry into the next intersection ahead, if any.

    ``ahead`` is the ego's lane ahead as ``(lanelet, start distance)``; ``inside`` the lanelets that lie
    inside intersections.
    """
    lights = world.scenario.traffic_lights
    if not lights:
        return None
    previous: int | None = None
    for lanelet_id, start in ahead:
        if lanelet_id in inside and start >= 0.0:
            break
        previous = lanelet_id
    else:
        return None
    if previous is None or previous not in world.network:
        return None
    step = round(world.time / world.scenario.time_step) if world.scenario.time_step > 0 else world.step
    for light_id in world.network.lanelet(previous).traffic_lights:
        light = lights.get(light_id)
        if light is not None and light.active:
            return light.state_at(step)
    return None


def red_light(world: World, ahead: Sequence[tuple[int, float]], inside: frozenset[int]) -> bool:
    """Whether the light before the next intersection shows a colour at which the ego stops."""
    colour = light_before(world, ahead, inside)
    return colour is not None and colour in STOP_COLOURS
