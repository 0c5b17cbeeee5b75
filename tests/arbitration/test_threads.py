"""Several threads ticking one graph take turns: control still changes hands exactly once per change."""

from __future__ import annotations

import threading
import time
from typing import Any

from arbitration import Behavior, PriorityArbitrator, boolean
from arbitration.errors import ReentrantTickError

WANTS_A = boolean("wants_a")
THREADS = 4
ROUNDS = 150


class ControlLog:
    """Gain/lose hooks that note every break of "once per change of control" (never raise in a tick)."""

    def __init__(self) -> None:
        self.in_control: set[str] = set()
        self.gains = 0
        self.breaks: list[str] = []
        self._guard = threading.Lock()

    def gain(self, name: str) -> None:
        with self._guard:
            if self.in_control:
                self.breaks.append(f"{name} gained while {sorted(self.in_control)} in control")
            self.in_control.add(name)
            self.gains += 1
        time.sleep(0.0002)  # lets another thread interleave between the hooks and the state change

    def lose(self, name: str) -> None:
        with self._guard:
            if name not in self.in_control:
                self.breaks.append(f"{name} lost control it did not have")
            self.in_control.discard(name)
        time.sleep(0.0002)


def slow_command(name: str) -> Any:
    def command(context: Any) -> str:
        time.sleep(0.0002)  # lets another thread's tick interleave between selection and commitment
        return name

    return command


def graph(log: ControlLog) -> PriorityArbitrator:
    root = PriorityArbitrator("ROOT")
    for name, invocation in (("A", WANTS_A), ("B", True)):
        root.add(
            Behavior(
                name,
                invocation=invocation,
                commitment=False,
                command=slow_command(name),
                gain_control=lambda context, name=name: log.gain(name),  # type: ignore[misc]
                lose_control=lambda context, name=name: log.lose(name),  # type: ignore[misc]
            )
        )
    return root


def test_four_threads_ticking_one_graph_keep_gain_and_lose_once_per_change() -> None:
    log = ControlLog()
    root = graph(log)
    barrier = threading.Barrier(THREADS, timeout=30)
    failures: list[BaseException] = []

    def run(offset: int) -> None:
        try:
            for round_ in range(ROUNDS):
                barrier.wait()  # every thread starts its tick of this round at once
                root.tick({"wants_a": (round_ + offset) % 2 == 0})
        except BaseException as error:  # reported by the main thread
            failures.append(error)
            barrier.abort()

    threads = [threading.Thread(target=run, args=(offset,)) for offset in range(THREADS)]
    for thread in threads:
        thread.start()
    for thread in threads:
        thread.join(timeout=60)
    assert not any(thread.is_alive() for thread in threads)
    assert failures == []
    assert log.breaks == []
    assert len(log.in_control) == 1
    assert log.gains > ROUNDS  # control changed hands many times while the threads overlapped


def test_a_graph_ticked_or_reset_from_its_own_tick_is_refused_and_contained() -> None:
    root = PriorityArbitrator("ROOT")
    root.add(Behavior("Inner", invocation=True, command=lambda context: root.tick({})))
    root.add(Behavior("Resets", invocation=True, command=lambda context: root.reset()))
    root.add(Behavior("SafeStop", invocation=True, command=lambda context: "stop"))
    decision = root.tick({})
    assert decision.behavior == "SafeStop"
    for name in ("Inner", "Resets"):
        error = decision.trace.node(name).error
        assert error is not None and error.startswith(ReentrantTickError.__name__)
        assert "from inside its own tick" in error
    root.reset()  # outside a tick: allowed
    assert root.active is None
