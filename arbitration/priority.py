"""Highest-priority-first arbitration (paper II-B)."""

from __future__ import annotations

from arbitration.arbitrator import Arbitrator, Selection, TickState

__all__ = [
    "PriorityArbitrator",
]


class PriorityArbitrator(Arbitrator):
    """Options in priority order; the first applicable one whose command succeeds wins.

    A committed, non-interruptable active option keeps control (it is tried first); an interruptable
    one is preempted by any higher-ranked applicable option.

    Examples
    --------
    >>> from arbitration import Behavior, real
    >>> v = real("ego.velocity", unit="m/s", low=0.0)
    >>> root = PriorityArbitrator("AUTOMATED_DRIVING")
    >>> _ = root.add(Behavior("ParkNearGoal", invocation=v < 1.0, command=lambda c: "park"))
    >>> _ = root.add(Behavior("SafeStop", invocation=True, command=lambda c: "stop"), fallback=True)
    >>> root.tick({"ego.velocity": 5.0}).path
    ('AUTOMATED_DRIVING', 'SafeStop')
    """

    kind = "priority"

    def select(self, tick: TickState) -> Selection | None:
        values = tick.values
        active = self.active_index
        selection, kept = self.try_kept(tick)
        if selection is not None:
            return selection
        for index, option, invocable in self.hot_options():
            if index == kept:
                continue
            if invocable(values) or (index == active and option.committed(values)):
                selection = self.try_option(tick, index)
                if selection is not None:
                    return selection
        return None
