"""A planar pose and angle arithmetic shared by the planners."""

from __future__ import annotations

import math
from dataclasses import dataclass

__all__ = ["Pose", "wrap_angle"]


def wrap_angle(angle: float) -> float:
    """``angle`` mapped to ``[-pi, pi)``, so that heading differences compare directly."""
    return (angle + math.pi) % (2.0 * math.pi) - math.pi


@dataclass(frozen=True, slots=True)
class Pose:
    """Position (m) and heading (rad, counter-clockwise from the x axis).

    Examples
    --------
    >>> Pose(1.0, 2.0, 0.0).ahead(2.0)
    Pose(x=3.0, y=2.0, heading=0.0)
    """

    x: float
    y: float
    heading: float

    def ahead(self, distance: float) -> Pose:
        """The pose ``distance`` metres along the heading (behind if negative)."""
        return Pose(
            self.x + distance * math.cos(self.heading),
            self.y + distance * math.sin(self.heading),
            self.heading,
        )

    def distance_to(self, other: Pose) -> float:
        """Euclidean distance between the positions."""
        return math.hypot(other.x - self.x, other.y - self.y)

    def heading_error(self, other: Pose) -> float:
        """Absolute heading difference in ``[0, pi]``."""
        return abs(wrap_angle(other.heading - self.heading))
