"""The situation boundary: numpy scalars enter as the Python values they equal."""

from __future__ import annotations

import doctest

import numpy as np
import pytest

import arbitration.situation
from arbitration import Behavior, PriorityArbitrator, Situation, VariableTypeError, boolean, integer, real
from arbitration.conditions import check_value

FLAG, COUNT, SPEED = boolean("flag"), integer("count"), real("speed")


def test_doctests() -> None:
    assert doctest.testmod(arbitration.situation).failed == 0


def test_numpy_comparison_results_and_scalars_become_python_values() -> None:
    speeds = np.array([3.5, 12.0])
    values = {
        "flag": speeds[1] > speeds[0],  # numpy 2: np.True_ of type numpy.bool
        "count": np.int64(7),
        "speed": np.float32(0.1),
    }
    assert type(values["flag"]).__name__ in ("bool", "bool_") and not isinstance(values["flag"], bool)
    situation = Situation.plain(values)
    assert [type(situation[name]) for name in ("flag", "count", "speed")] == [bool, int, float]
    assert situation["speed"] == float(np.float32(0.1))  # widened exactly, not re-rounded
    assert situation["count"] == 7 and situation["flag"] is True


def test_a_graph_ticks_on_numpy_values() -> None:
    root = PriorityArbitrator("ROOT")
    root.add(Behavior("Fast", invocation=FLAG & (SPEED * 2 >= 0.2) & (COUNT > 3), command=lambda c: "f"))
    root.add(Behavior("SafeStop", invocation=True, command=lambda c: "s"), fallback=True)
    gaps = np.array([1.0, 2.0])
    situation = Situation({"flag": gaps[1] > gaps[0], "speed": np.float64(0.1), "count": np.uint8(4)})
    decision = root.tick(situation)
    # The tick's check converted what the graph reads, in place: later reads see Python values.
    assert [type(situation[name]) for name in ("flag", "speed", "count")] == [bool, float, int]
    assert decision.path == ("ROOT", "Fast")
    # float32 0.1 is 0.100000001490116..., above the double 0.1; float16 0.1 is 0.0999755859375, below.
    decision = root.tick(Situation({"flag": np.bool_(True), "speed": np.float32(0.1), "count": np.int16(4)}))
    assert decision.path == ("ROOT", "Fast")
    decision = root.tick(Situation({"flag": np.bool_(True), "speed": np.float16(0.1), "count": np.int16(4)}))
    assert decision.path == ("ROOT", "SafeStop")


def test_the_type_check_accepts_numpy_booleans_of_either_naming() -> None:
    check_value(FLAG, np.True_)
    numpy_one_bool = type("bool_", (), {"__module__": "numpy", "item": lambda self: True})
    check_value(FLAG, numpy_one_bool())
    assert FLAG.evaluate({"flag": numpy_one_bool()}) is True
    wrong: object
    for wrong in (np.float64(1.0), np.int64(1), 1.0):
        with pytest.raises(VariableTypeError, match="flag"):
            check_value(FLAG, wrong)
    for wrong in (np.True_, numpy_one_bool()):
        with pytest.raises(VariableTypeError, match="speed"):
            check_value(SPEED, wrong)
        with pytest.raises(VariableTypeError, match="count"):
            check_value(COUNT, wrong)
    check_value(COUNT, np.int8(-3))
    check_value(SPEED, np.float16(0.5))
