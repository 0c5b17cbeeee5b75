"""Read -> write -> read gives an equal model, and what is written validates against 2020a."""

from __future__ import annotations

from pathlib import Path

import pytest

from scenario_library.commonroad import read, read_bytes, to_bytes
from scenario_library.commonroad.model import PLACEHOLDER_DATE

from .documents import valid_2020a
from .support import assert_round_trip, shared_file_params


@pytest.mark.parametrize("path", shared_file_params())
def test_shared_file_round_trips_and_validates(path: Path, tmp_path: Path) -> None:
    again = assert_round_trip(path, tmp_path)
    assert again == read(path)


@pytest.mark.parametrize("path", shared_file_params())
def test_second_round_trip_writes_identical_bytes(path: Path, tmp_path: Path) -> None:
    first = assert_round_trip(path, tmp_path)
    (tmp_path / "a").mkdir()
    (tmp_path / "b").mkdir()
    second = assert_round_trip(first, tmp_path / "a")
    assert_round_trip(second, tmp_path / "b")
    written = sorted((tmp_path / "a").iterdir())[0].read_bytes()
    rewritten = sorted((tmp_path / "b").iterdir())[0].read_bytes()
    assert written == rewritten


def test_file_without_date_reads_as_the_placeholder_and_round_trips() -> None:
    """The schema requires a date and the writer writes a placeholder for a scenario without one;
    a file without one reads as that placeholder, so that it survives a round trip."""
    data = valid_2020a().replace(b'date="2024-01-01"', b"")
    scenario = read_bytes(data)
    assert scenario.date == PLACEHOLDER_DATE
    assert read_bytes(to_bytes(scenario)) == scenario
