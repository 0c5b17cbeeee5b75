"""Hostile XML: entity bombs, external entities and DTDs are refused at once, without expansion,
file access or network access."""

from __future__ import annotations

import socket
import time
from collections.abc import Iterator
from pathlib import Path

import pytest

from scenario_library.commonroad import ScenarioFormatError, read, read_bytes

from .documents import valid_2020a

BOMB = b"""<?xml version="1.0"?>
<!DOCTYPE commonRoad [
  <!ENTITY a "aaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaa">
  <!ENTITY b "&a;&a;&a;&a;&a;&a;&a;&a;&a;&a;&a;&a;&a;&a;&a;&a;">
  <!ENTITY c "&b;&b;&b;&b;&b;&b;&b;&b;&b;&b;&b;&b;&b;&b;&b;&b;">
  <!ENTITY d "&c;&c;&c;&c;&c;&c;&c;&c;&c;&c;&c;&c;&c;&c;&c;&c;">
  <!ENTITY e "&d;&d;&d;&d;&d;&d;&d;&d;&d;&d;&d;&d;&d;&d;&d;&d;">
  <!ENTITY f "&e;&e;&e;&e;&e;&e;&e;&e;&e;&e;&e;&e;&e;&e;&e;&e;">
  <!ENTITY g "&f;&f;&f;&f;&f;&f;&f;&f;&f;&f;&f;&f;&f;&f;&f;&f;">
  <!ENTITY h "&g;&g;&g;&g;&g;&g;&g;&g;&g;&g;&g;&g;&g;&g;&g;&g;">
]>
<commonRoad timeStepSize="0.1" commonRoadVersion="2020a" benchmarkID="&h;"/>
"""

EXTERNAL_FILE = b"""<?xml version="1.0"?>
<!DOCTYPE commonRoad [<!ENTITY secret SYSTEM "file:///etc/passwd">]>
<commonRoad timeStepSize="0.1" commonRoadVersion="2020a" benchmarkID="&secret;"/>
"""

EXTERNAL_URL = b"""<?xml version="1.0"?>
<!DOCTYPE commonRoad [<!ENTITY remote SYSTEM "http://198.51.100.7/x.xml">]>
<commonRoad timeStepSize="0.1" commonRoadVersion="2020a" benchmarkID="&remote;"/>
"""

PARAMETER_ENTITY = b"""<?xml version="1.0"?>
<!DOCTYPE commonRoad [<!ENTITY % remote SYSTEM "http://198.51.100.7/evil.dtd"> %remote;]>
<commonRoad timeStepSize="0.1" commonRoadVersion="2020a" benchmarkID="x"/>
"""

EXTERNAL_DTD = b"""<?xml version="1.0"?>
<!DOCTYPE commonRoad SYSTEM "http://198.51.100.7/commonroad.dtd">
<commonRoad timeStepSize="0.1" commonRoadVersion="2020a" benchmarkID="&undeclared;"/>
"""

HOSTILE = {
    "entity expansion bomb": BOMB,
    "external file entity": EXTERNAL_FILE,
    "external URL entity": EXTERNAL_URL,
    "parameter entity": PARAMETER_ENTITY,
    "external DTD": EXTERNAL_DTD,
    "bomb behind a comment": BOMB.replace(b"<!DOCTYPE", b"<!-- <a> -->\n<!DOCTYPE", 1),
    "UTF-16 bomb": BOMB.decode()
    .replace('version="1.0"?', 'version="1.0" encoding="UTF-16"?')
    .encode("utf-16"),
}


@pytest.fixture
def no_network(monkeypatch: pytest.MonkeyPatch) -> Iterator[None]:
    def refuse(*args: object, **kwargs: object) -> None:
        raise AssertionError("the reader tried to open a network connection")

    monkeypatch.setattr(socket, "socket", refuse)
    monkeypatch.setattr(socket, "create_connection", refuse)
    yield


@pytest.mark.parametrize("name", HOSTILE)
@pytest.mark.usefixtures("no_network")
def test_hostile_document_is_refused_at_once(name: str, tmp_path: Path) -> None:
    path = tmp_path / "hostile.xml"
    path.write_bytes(HOSTILE[name])
    start = time.perf_counter()
    with pytest.raises(ScenarioFormatError) as info:
        read(path)
    assert time.perf_counter() - start < 0.5
    error = info.value
    assert error.path == str(path)
    assert "not allowed" in error.reason
    assert "root:" not in str(error)


@pytest.mark.usefixtures("no_network")
def test_bomb_is_refused_even_when_strict_and_from_memory() -> None:
    with pytest.raises(ScenarioFormatError, match="entity declarations are not allowed"):
        read_bytes(BOMB, strict=True)


def test_bare_doctype_is_harmless_and_accepted() -> None:
    data = valid_2020a().replace(b"?>\n", b"?>\n<!DOCTYPE commonRoad>\n", 1)
    assert read_bytes(data).benchmark_id == "ZAM_Test-1_1_T-1"


def test_undeclared_entity_is_a_format_error() -> None:
    data = valid_2020a().replace(b'author="tests"', b'author="&nobody;"')
    with pytest.raises(ScenarioFormatError, match="not well-formed"):
        read_bytes(data)


def test_deep_nesting_is_a_format_error() -> None:
    data = valid_2020a().replace(b"</commonRoad>", b"<a>" * 100_000 + b"</a>" * 100_000 + b"</commonRoad>")
    with pytest.raises(ScenarioFormatError):
        read_bytes(data)
