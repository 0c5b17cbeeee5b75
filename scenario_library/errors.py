"""The root of every error the world package raises, so a caller can catch them all at once."""

from __future__ import annotations

__all__ = ["ScenarioLibraryError"]


class ScenarioLibraryError(Exception):
    """A scenario, road network, route, corridor or command that cannot be read, built or used."""
