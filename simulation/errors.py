"""The root of every error the closed loop raises, so a caller can catch them all at once."""

from __future__ import annotations

__all__ = ["SimulationError"]


class SimulationError(ValueError):
    """A scenario the simulator cannot start: no ego initial state, unusable time step.

    It is a `ValueError` (every simulation error is a bad input value); the replay and traffic-model
    errors derive from it.
    """
