"""Random arbitration: reproducible by seed, following its weights."""

from __future__ import annotations

import math
from collections import Counter

from arbitration import RandomArbitrator
from tests.arbitration.dummies import Dummy, situation


def build(seed: int) -> tuple[RandomArbitrator, Dummy, Dummy, Dummy]:
    a, b, c = Dummy("A"), Dummy("B"), Dummy("C")
    arbitrator = RandomArbitrator("RANDOM", seed=seed)
    arbitrator.add(a, weight=1.0).add(b, weight=3.0).add(c, weight=6.0)
    return arbitrator, a, b, c


def run(seed: int, ticks: int) -> list[str]:
    arbitrator, a, b, c = build(seed)
    tick = situation(a, b, c, invocable=("A", "B", "C"))
    return [arbitrator.tick(tick).path[-1] for _ in range(ticks)]


def test_same_seed_gives_the_same_choices() -> None:
    assert run(7, 200) == run(7, 200)
    assert run(7, 200) != run(8, 200)


def test_reset_replays_the_same_choices() -> None:
    arbitrator, a, b, c = build(3)
    tick = situation(a, b, c, invocable=("A", "B", "C"))
    first = [arbitrator.tick(tick).path[-1] for _ in range(50)]
    arbitrator.reset()
    assert [arbitrator.tick(tick).path[-1] for _ in range(50)] == first


def test_choices_follow_the_weights() -> None:
    ticks = 6000
    counts = Counter(run(11, ticks))
    expected = {"A": 0.1, "B": 0.3, "C": 0.6}
    # Chi-square goodness of fit, 2 degrees of freedom: 13.8 is the 0.1% critical value.
    chi2 = sum((counts[name] - ticks * p) ** 2 / (ticks * p) for name, p in expected.items())
    assert chi2 < 13.8, (counts, chi2)
    for name, p in expected.items():
        assert math.isclose(counts[name] / ticks, p, abs_tol=0.03)


def test_only_applicable_options_are_drawn() -> None:
    arbitrator, a, b, c = build(5)
    tick = situation(a, b, c, invocable=("A", "C"))
    assert {arbitrator.tick(tick).path[-1] for _ in range(200)} == {"A", "C"}


def test_failing_option_is_redrawn_among_the_rest() -> None:
    arbitrator, a, b, c = build(5)
    c.fail = True
    tick = situation(a, b, c, invocable=("A", "B", "C"))
    assert {arbitrator.tick(tick).path[-1] for _ in range(200)} == {"A", "B"}


def test_committed_non_interruptable_option_keeps_control() -> None:
    arbitrator, a, b, c = build(5)
    first = arbitrator.tick(situation(a, b, c, invocable=("A", "B", "C"))).path[-1]
    tick = situation(a, b, c, invocable=("A", "B", "C"), committed=(first,))
    assert {arbitrator.tick(tick).path[-1] for _ in range(50)} == {first}
