"""The Intelligent Driver Model and MOBIL lane-change rule, vectorised over agents.

Defaults are highway-env's published ones. highway-env measures its 10 m minimum distance
between vehicle centres including a 5 m vehicle length; here gaps are bumper to bumper, so the same
spacing is a 5 m minimum gap.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from simulation.errors import SimulationError

__all__ = [
    "IDMParameters",
    "MOBILParameters",
    "ModelParameterError",
    "equilibrium_gap",
    "idm_acceleration",
    "idm_scalar",
]

FloatArray = npt.NDArray[np.float64]


class ModelParameterError(SimulationError):
    """A driver model parameter outside its meaningful range."""


@dataclass(frozen=True, slots=True)
class IDMParameters:
    """Intelligent Driver Model: comfortable acceleration and braking, headway, gap, exponent."""

    acceleration: float = 3.0
    deceleration: float = 5.0
    time_headway: float = 1.5
    min_gap: float = 5.0
    delta: float = 4.0
    max_braking: float = 9.0

    def __post_init__(self) -> None:
        if min(self.acceleration, self.deceleration, self.delta, self.max_braking) <= 0:
            raise ModelParameterError(f"IDM rates and exponent must be positive: {self!r}")
        if self.time_headway < 0 or self.min_gap < 0:
            raise ModelParameterError(f"IDM headway and gap must not be negative: {self!r}")


@dataclass(frozen=True, slots=True)
class MOBILParameters:
    """MOBIL: politeness, the acceleration gain a change must bring, the braking it may impose."""

    politeness: float = 0.0
    gain_threshold: float = 0.2
    max_imposed_braking: float = 2.0
    decision_period: float = 1.0

    def __post_init__(self) -> None:
        if self.politeness < 0 or self.max_imposed_braking < 0 or self.decision_period <= 0:
            raise ModelParameterError(f"MOBIL parameters out of range: {self!r}")


def idm_acceleration(
    velocity: npt.ArrayLike,
    desired_velocity: npt.ArrayLike,
    gap: npt.ArrayLike,
    leader_velocity: npt.ArrayLike,
    parameters: IDMParameters = IDMParameters(),
) -> FloatArray:
    """IDM acceleration; ``gap`` is bumper to bumper, ``inf`` for a free road.

    Examples
    --------
    >>> float(idm_acceleration(0.0, 30.0, np.inf, 0.0))
    3.0
    """
    p = parameters
    v = np.asarray(velocity, dtype=float)
    v0 = np.maximum(desired_velocity, 1e-6)
    dv = v - leader_velocity
    free = 1.0 - (np.maximum(v, 0.0) / v0) ** p.delta
    wanted = p.min_gap + np.maximum(
        0.0, v * p.time_headway + v * dv / (2.0 * math.sqrt(p.acceleration * p.deceleration))
    )
    # A free road has gap inf, so its interaction term is exactly zero.
    interaction = (wanted / np.maximum(gap, 1e-3)) ** 2
    result: FloatArray = np.maximum(p.acceleration * (free - interaction), -p.max_braking)
    return result


def idm_scalar(
    velocity: float,
    desired_velocity: float,
    gap: float,
    leader_velocity: float,
    parameters: IDMParameters = IDMParameters(),
) -> float:
    """`idm_acceleration` for one vehicle, in plain floats (the ego's controller, every step)."""
    p = parameters
    free = 1.0 - (max(velocity, 0.0) / max(desired_velocity, 1e-6)) ** p.delta
    dynamic = velocity * p.time_headway + velocity * (velocity - leader_velocity) / (
        2.0 * math.sqrt(p.acceleration * p.deceleration)
    )
    interaction = ((p.min_gap + max(0.0, dynamic)) / max(gap, 1e-3)) ** 2
    return float(max(p.acceleration * (free - interaction), -p.max_braking))


def equilibrium_gap(
    velocity: float, desired_velocity: float, parameters: IDMParameters = IDMParameters()
) -> float:
    """The gap at which IDM holds ``velocity`` behind a leader at the same velocity."""
    p = parameters
    ratio = 1.0 - (velocity / desired_velocity) ** p.delta
    if ratio <= 0:
        raise ModelParameterError(
            f"no equilibrium at {velocity} m/s with desired velocity {desired_velocity} m/s"
        )
    return float((p.min_gap + velocity * p.time_headway) / np.sqrt(ratio))
