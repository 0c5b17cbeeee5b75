"""Writer: exact decimals, atomic replacement, schema-valid output for a model built in code."""

from __future__ import annotations

import math
import os
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from scenario_library.commonroad import (
    Interval,
    Lanelet,
    LaneletSet,
    Obstacle,
    PlanningProblem,
    Rectangle,
    Scenario,
    ScenarioWriteError,
    State,
    read,
    read_bytes,
    to_bytes,
    write,
)
from scenario_library.commonroad import writer as writer_module
from scenario_library.commonroad.model import PLACEHOLDER_DATE
from scenario_library.commonroad.writer import decimal_text

from .support import assert_round_trip, assert_valid_2020a


def _scenario() -> Scenario:
    lanelet = Lanelet(1, [[0.0, 3.5], [50.0, 3.5]], [[0.0, 0.0], [50.0, 0.0]], lanelet_types=("urban",))
    trajectory = tuple(State(t, (5.0 + t, 1.75), orientation=0.0, velocity=10.0) for t in (1, 2))
    car = Obstacle(2, "dynamic", "car", Rectangle(4.5, 1.8), State(0, (5.0, 1.75), 0.0, 10.0), trajectory)
    problem = PlanningProblem(
        3,
        State(0, (0.0, 1.75), orientation=0.0, velocity=8.0, yaw_rate=0.0, slip_angle=0.0),
        (State(Interval(10, 40), LaneletSet((1,)), velocity=Interval(0.0, 14.0)),),
    )
    return Scenario(
        0.1,
        "ZAM_Written-1_1_T-1",
        lanelets={1: lanelet},
        obstacles={2: car},
        planning_problems={3: problem},
        tags=("urban", "single_lane"),
        date="2024-05-01",
    )


@given(st.floats(allow_nan=False, allow_infinity=False))
def test_decimal_text_is_exact_and_has_no_exponent(value: float) -> None:
    text = decimal_text(value)
    assert "e" not in text.lower()
    assert float(text) == value


def test_decimal_text_refuses_non_finite() -> None:
    for value in (math.nan, math.inf):
        with pytest.raises(ScenarioWriteError):
            decimal_text(value)


def test_model_built_in_code_round_trips_and_validates(tmp_path: Path) -> None:
    again = assert_round_trip(_scenario(), tmp_path)
    assert again.date == "2024-05-01"
    dateless = read_bytes(to_bytes(replace(_scenario(), date="")))
    assert dateless.date == PLACEHOLDER_DATE
    path = tmp_path / "direct.xml"
    write(again, path)
    assert_valid_2020a(path, again)
    assert read(path) == again


def test_write_replaces_atomically(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    path = tmp_path / "scenario.xml"
    path.write_bytes(b"old content")

    def interrupted(source: str, target: object) -> None:
        raise OSError("power failure")

    monkeypatch.setattr(writer_module.os, "replace", interrupted)
    with pytest.raises(OSError, match="power failure"):
        write(_scenario(), path)
    assert path.read_bytes() == b"old content"
    assert os.listdir(tmp_path) == ["scenario.xml"]
    monkeypatch.undo()
    write(_scenario(), path)
    assert read(path) == _scenario()
    assert os.listdir(tmp_path) == ["scenario.xml"]


def test_unwritable_model_is_a_write_error() -> None:
    bad = Scenario(0.1, obstacles={1: Obstacle(1, "static", "unknown")})
    with pytest.raises(ScenarioWriteError, match="obstacle 1"):
        to_bytes(bad)
    with pytest.raises(ScenarioWriteError):
        to_bytes(Scenario(math.inf))


def test_written_numbers_are_plain_decimals() -> None:
    lanelet = Lanelet(1, [[1e-7, 1e20], [2.0, 3.0]], [[0.0, 0.0], [1.0, 0.0]])
    data = to_bytes(Scenario(0.1, lanelets={1: lanelet}))
    assert b"<x>0.0000001</x>" in data and b"<y>100000000000000000000.0</y>" in data
    assert np.asarray(lanelet.left_vertices).tolist() == [[1e-7, 1e20], [2.0, 3.0]]
