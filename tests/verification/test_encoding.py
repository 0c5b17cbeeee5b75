"""The tick model against the runtime, tick by tick: with the situation and active state pinned, the model
admits the path the runtime chooses, and (without free draws or estimated costs) no other.

The cost arbitrator's encoding is linear (the lowest cost is a fresh real pinned by constraints); this
checks it chooses exactly as the runtime's scan does, ties and hysteresis included.
"""

from __future__ import annotations

import random
from typing import Any

from hypothesis import given, settings
from hypothesis import strategies as st

from arbitration import Arbitrator, CostArbitrator, PriorityArbitrator, RandomArbitrator, iter_options, real
from arbitration.behavior import Behavior
from arbitration.domain import Domain
from arbitration.errors import UndefinedStateError
from arbitration.situation import Situation
from tests.verification.graphs import domain, graphs, random_situation, random_state
from verification.compile import substitution
from verification.counterexample import Tick
from verification.replay import set_active, staged
from verification.session import Budget, Session, open_session


def _pins(session: Session, situation: dict[str, Any], state: dict[str, str]) -> list[Any]:
    tick = session.tick
    pins = substitution(session.compiler, situation)
    neg = session.logic.neg
    for name, slot in tick.slots.items():
        on = state.get(slot.arbitrator.name) == name
        pins.append(tick.active[name] if on else neg(tick.active[name]))
    return pins


def _runtime(root: Arbitrator, situation: dict[str, Any], state: dict[str, str]) -> tuple[str, ...] | None:
    with staged(root) as stage:
        stage.tick, stage.values = Tick(situation, state, None), situation
        set_active(root, state)
        try:
            return root.tick(Situation(situation)).path
        except UndefinedStateError:
            return None


def _agree(root: Arbitrator, dom: Domain, samples: list[tuple[dict[str, Any], dict[str, str]]]) -> None:
    session = open_session(root, dom, Budget(30))
    tick = session.tick
    conj, neg = session.logic.conj, session.logic.neg
    free = any(
        isinstance(o, RandomArbitrator) or (isinstance(o, CostArbitrator) and o.estimator is not None)
        for o in iter_options(root)
    )
    for situation, state in samples:
        path = _runtime(root, situation, state)
        pins = _pins(session, situation, state)
        on = set(path or ())
        outcome = conj(
            [
                tick.yields[root.name] if path else neg(tick.yields[root.name]),
                *(tick.selected[n] if n in on else neg(tick.selected[n]) for n in tick.slots),
            ]
        )
        assert session.ask(conj([*pins, outcome])) == "sat", (situation, state, path)
        if not free:
            assert session.ask(conj([*pins, neg(outcome)])) == "unsat", (situation, state, path)


@settings(max_examples=60, deadline=None)
@given(graphs(), st.integers(0, 2**32 - 1))
def test_the_model_chooses_as_the_runtime(root: Arbitrator, seed: int) -> None:
    rng = random.Random(seed)
    samples = [(random_situation(rng), random_state(root, rng)) for _ in range(8)]
    _agree(root, domain(), samples)


xv = real("x", low=-2.0, high=2.0)
yv = real("y", low=-2.0, high=2.0)


@given(st.sampled_from([0.0, 0.5, 1.0]), st.integers(0, 2**32 - 1))
def test_cost_ties_and_hysteresis_as_the_runtime(hysteresis: float, seed: int) -> None:
    """Many options on the half-unit grid: equal lowest costs (the first wins) and hysteresis edges."""
    rng = random.Random(seed)
    arbitrator = CostArbitrator("ARB", hysteresis=hysteresis)
    for index in range(6):
        term = rng.choice([xv, yv, xv + yv, xv - yv]) + float(rng.randint(0, 2))
        threshold = rng.choice([-2.0, -1.0, 0.0, 1.0])
        arbitrator.add(
            Behavior(f"B{index}", xv >= threshold, commitment=yv < 1.0, command=lambda c: 1),
            interruptable=rng.random() < 0.5,
            cost=term,
        )
    root = PriorityArbitrator("ROOT")
    root.add(arbitrator)
    root.add(Behavior("SafeStop", True, command=lambda c: 0), fallback=True)
    grid = [v / 2 for v in range(-4, 5)]
    samples = []
    for _ in range(12):
        state: dict[str, str] = {}
        if rng.random() < 0.7:
            leaf = rng.choice([p.option for p in arbitrator.options])
            assert isinstance(leaf, Behavior)
            state = {"ROOT": "ARB", "ARB": leaf.name}
        samples.append(({"x": rng.choice(grid), "y": rng.choice(grid)}, state))
    _agree(root, Domain([xv, yv]), samples)
