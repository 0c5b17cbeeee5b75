"""One resolver for ``MODULE:ATTR``: every failure is a `UsageError` naming the option and the spec."""

from __future__ import annotations

import sys
from pathlib import Path

import pytest

from arbiter.errors import UsageError
from arbiter.resolve import call_factory, resolve


def test_dotted_attributes_resolve() -> None:
    assert resolve("os:path.join") is __import__("os").path.join


@pytest.mark.parametrize(
    ("spec", "message"),
    [
        ("behaviors.graphs", "needs MODULE:ATTR"),
        (":automated_driving", "needs MODULE:ATTR"),
        ("no_such_module_here:x", "cannot import 'no_such_module_here'"),
        ("behaviors.graphs:no_such_graph", "has no attribute 'no_such_graph'"),
    ],
)
def test_bad_specs_name_the_option_and_the_spec(spec: str, message: str) -> None:
    with pytest.raises(UsageError, match=message) as raised:
        resolve(spec, option="--baseline")
    assert str(raised.value).startswith("--baseline")


def test_a_module_with_a_syntax_error_is_a_usage_error(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    (tmp_path / "broken_graph_module.py").write_text("def graph(:\n")
    monkeypatch.syspath_prepend(str(tmp_path))
    with pytest.raises(UsageError, match=r"module 'broken_graph_module' has a syntax error: .*line 1"):
        resolve("broken_graph_module:graph")
    sys.modules.pop("broken_graph_module", None)


def test_a_factory_that_raises_or_needs_arguments_is_a_usage_error() -> None:
    def factory() -> None:
        raise RuntimeError("no map")

    def needy(size: int) -> None:
        raise AssertionError("never called")

    with pytest.raises(UsageError, match=r"--graph 'm:factory': building it raised RuntimeError: no map"):
        call_factory(factory, "m:factory")
    with pytest.raises(UsageError, match=r"--domain 'm:needy': a factory must take no arguments"):
        call_factory(needy, "m:needy", "--domain")
