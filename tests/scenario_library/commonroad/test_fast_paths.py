"""The bulk readers (all bounds at once, column-wise trajectories) give exactly what the element by
element reader gives, and they are the ones used on regular files."""

from __future__ import annotations

from pathlib import Path

import pytest

from scenario_library.commonroad import read
from scenario_library.commonroad import reader as reader_module

from .support import SCENARIO_DIR, shared_file_params


def _element_by_element(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(reader_module._Reader, "regular_trajectory", lambda self, element: None)
    monkeypatch.setattr(reader_module, "read_uniform_trajectory", lambda element: None)
    monkeypatch.setattr(reader_module._Reader, "coordinates", lambda self: None)
    monkeypatch.setattr(
        reader_module._Reader,
        "polygon",
        lambda self, element: reader_module.Polygon(self.points(element, 3)),
    )


@pytest.mark.parametrize("path", shared_file_params())
def test_bulk_and_element_by_element_reading_agree(path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    bulk = read(path)
    _element_by_element(monkeypatch)
    slow = read(path)
    assert slow == bulk
    assert [str(w) for w in slow.warnings] == [str(w) for w in bulk.warnings]


@pytest.mark.parametrize(
    "name", ["USA_US101-3_3_T-1.xml", "DEU_A9-3_1_T-1.xml", "ZAM_Tjunction-1_18_T-1.xml"]
)
def test_regular_files_take_the_bulk_way(name: str, monkeypatch: pytest.MonkeyPatch) -> None:
    path = SCENARIO_DIR / name
    if not path.is_file():
        pytest.skip(f"{path} not available")
    slow_calls: list[str] = []
    original_trajectory = reader_module._Reader.irregular_trajectory
    original_bound = reader_module._Reader.slow_bound

    def trajectory(self: reader_module._Reader, element: object) -> object:
        slow_calls.append("trajectory")
        return original_trajectory(self, element)  # type: ignore[arg-type]

    def bound(self: reader_module._Reader, element: object) -> object:
        slow_calls.append("bound")
        return original_bound(self, element)  # type: ignore[arg-type]

    monkeypatch.setattr(reader_module._Reader, "irregular_trajectory", trajectory)
    monkeypatch.setattr(reader_module._Reader, "slow_bound", bound)
    scenario = read(path)
    assert any(o.trajectory for o in scenario.obstacles.values())
    assert slow_calls == []
