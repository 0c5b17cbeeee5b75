"""Pedestrians (and cyclists) without a recorded trajectory: walkers at constant velocity.

A walker may wait before it starts (``delay``), drawn from the simulator's seeded generator, so
that property tests can vary when a pedestrian steps onto the road while a run stays reproducible.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import numpy.typing as npt

__all__ = [
    "Pedestrians",
]

FloatArray = npt.NDArray[np.float64]
IntArray = npt.NDArray[np.int64]


@dataclass(slots=True)
class Pedestrians:
    """State of all walkers; ``step`` advances them in place."""

    ids: IntArray
    obstacle_types: tuple[str, ...]
    x: FloatArray
    y: FloatArray
    heading: FloatArray
    speed: FloatArray
    length: FloatArray
    width: FloatArray
    delay: FloatArray = field(default_factory=lambda: np.zeros(0))

    def __post_init__(self) -> None:
        if len(self.delay) != len(self.ids):
            self.delay = np.zeros(len(self.ids))

    def __len__(self) -> int:
        return len(self.ids)

    def velocity(self, time: float) -> FloatArray:
        """Current speed of each walker (zero while still waiting)."""
        result: FloatArray = np.where(time >= self.delay, self.speed, 0.0)
        return result

    def step(self, dt: float, time: float) -> None:
        """Walk for ``dt`` starting at ``time``; waiting walkers stay where they are."""
        if not len(self.ids):
            return  # most scenarios have none: skip numpy's fixed cost per call
        moving = np.minimum(np.maximum(time + dt - np.maximum(self.delay, time), 0.0), dt)
        self.x = self.x + self.speed * moving * np.cos(self.heading)
        self.y = self.y + self.speed * moving * np.sin(self.heading)
