"""Random arbitration (paper II-B): weighted choice among applicable options, reproducible by seed."""

from __future__ import annotations

import random

from arbitration.arbitrator import Arbitrator, Selection, TickState, Verifier

__all__ = [
    "RandomArbitrator",
]


class RandomArbitrator(Arbitrator):
    """Chooses among applicable options at random with probability proportional to their weights.

    The generator is seeded, so the same seed, state and situations give the same decisions. A committed,
    non-interruptable active option keeps control. An option whose command fails is dropped and the
    choice is drawn again among the rest.
    """

    kind = "random"

    def __init__(self, name: str, seed: int = 0, verifier: Verifier | None = None, **kwargs: object) -> None:
        super().__init__(name, verifier=verifier, **kwargs)  # type: ignore[arg-type]
        self.seed = seed
        self._random = random.Random(seed)

    def select(self, tick: TickState) -> Selection | None:
        selection, kept = self.try_kept(tick)
        if selection is not None:
            return selection
        pool = self.applicable_indices(tick.values, kept)
        while pool:
            weights = [self._placements[index].weight for index in pool]
            draw = self._random.random() * sum(weights)
            position = len(pool) - 1
            for candidate, weight in enumerate(weights):
                draw -= weight
                if draw < 0:
                    position = candidate
                    break
            selection = self.try_option(tick, pool[position])
            if selection is not None:
                return selection
            del pool[position]
        return None

    def reset(self, context: object = None) -> None:
        """Release control and reseed, so a reset graph replays the same choices."""
        super().reset(context)
        self._random = random.Random(self.seed)
