"""Sequence arbitration (paper II-B): run options in a fixed order, e.g. MERGE_INTO_LANE."""

from __future__ import annotations

from collections.abc import Mapping

from arbitration.arbitrator import ActiveIndex, Arbitrator, Selection, TickState, live_index
from arbitration.conditions import FALSE, Condition, Value

__all__ = [
    "SequenceArbitrator",
]


class SequenceArbitrator(Arbitrator):
    """Runs its options in order.

    It is invocable when its first option is. While running option *i* it stays on *i* as long as *i*
    is committed; when *i*'s commitment ends it moves to *i+1*, provided *i+1* is invocable (otherwise it
    yields no command this tick and waits). It is committed while it has an option left to run. After the
    last option's commitment ends the sequence has finished and can start again from its first option.
    """

    kind = "sequence"

    def _invocation_condition(self) -> Condition:
        return self._placements[0].option.invocation if self._placements else FALSE

    def committed(self, values: Mapping[str, Value]) -> bool:
        return self.committed_in(values, live_index)

    def committed_in(self, values: Mapping[str, Value], active_of: ActiveIndex) -> bool:
        index = active_of(self)
        if index is None:
            return False
        if index < len(self._placements) - 1:
            return True
        option = self._placements[index].option
        if option.is_arbitrator:
            return option.committed_in(values, active_of)  # type: ignore[attr-defined, no-any-return]
        return option.committed(values)

    def select(self, tick: TickState) -> Selection | None:
        values = tick.values
        active = self.active_index
        if active is not None:
            current = self._placements[active].option
            if current.committed(values):
                return self.try_option(tick, active)
            following = active + 1
            if following < len(self._placements):
                if self._placements[following].option.invocable(values):
                    return self.try_option(tick, following)
                tick.attempt(
                    self
                ).error = f"waiting: {self._placements[following].option.name!r} is not invocable"
                return None
        if self._placements and self._placements[0].option.invocable(values):
            return self.try_option(tick, 0)
        return None
