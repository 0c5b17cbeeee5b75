"""Highest-priority-first arbitration (paper II-B)."""

from __future__ import annotations

from collections.abc import Callable, Mapping

from arbitration.arbitrator import Arbitrator, Selection, TickState, describe_exception, new_selection
from arbitration.conditions import Value
from arbitration.option import STRUCTURE, Option

__all__ = [
    "PriorityArbitrator",
]

_HotEntry = tuple[int, Option, Callable[[Mapping[str, Value]], bool], bool]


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
    _priority_hot: tuple[int, tuple[_HotEntry, ...]] | None = None

    def select(self, tick: TickState) -> Selection | None:
        """The fast path of a tick (no verifier); :meth:`_select_reference` otherwise.

        Same choice, trace facts and exceptions as the reference (agreement test: test_fast_paths.py):
        ``try_option`` and ``command_of`` are inlined, and a nested arbitrator's invocation
        is its compiled condition, called without the per-call cache check.
        """
        if self.verifier is not None:
            return self._select_reference(tick)
        values = tick.values
        active = self.active_index
        selection, kept = self.try_kept(tick)
        if selection is not None:
            return selection
        hot = self._priority_hot
        if hot is None or hot[0] != STRUCTURE["version"]:
            hot = self._refresh_priority_hot()
        for index, option, invocable, nested in hot[1]:
            if index == kept:
                continue
            if invocable(values) or (index == active and option.committed(values)):
                tick.tried.append(id(option))  # try_option and command_of, inlined
                if nested:
                    below = option.select(tick)  # type: ignore[attr-defined]
                    if below is not None:
                        return new_selection(Selection, (self, index, below[2], below))
                    record = tick.attempt(option)
                    if record.error is None:
                        record.error = "no option yielded a command"
                    continue
                try:
                    command = option.run_command(tick.context)  # type: ignore[attr-defined]
                except Exception as error:
                    tick.attempt(option).error = describe_exception(error)
                    continue
                return new_selection(Selection, (self, index, command, None))
        return None

    def _refresh_priority_hot(self) -> tuple[int, tuple[_HotEntry, ...]]:
        """Per placement ``(index, option, invocation, is an arbitrator)``, per structure version.

        An arbitrator's invocation is taken compiled when it keeps the inherited ``invocable`` (which
        only checks the structure version before calling it); any other is called as is.
        """
        entries: list[_HotEntry] = []
        for index, option, invocable in self.hot_options():
            if (
                isinstance(option, Arbitrator)
                and type(option).invocable is Arbitrator.invocable
                and "invocable" not in vars(option)
            ):
                invocable = option._compiled_invocation()[1]
            entries.append((index, option, invocable, option.is_arbitrator))
        hot = self._priority_hot = (STRUCTURE["version"], tuple(entries))
        return hot

    def _select_reference(self, tick: TickState) -> Selection | None:
        """The plain policy, for every configuration (the fast path :meth:`select` agrees with it)."""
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
