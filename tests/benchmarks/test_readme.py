"""The README renderer: marked sections are rewritten from results files, a missing file leaves its own."""

from __future__ import annotations

import json
from pathlib import Path

from benchmarks import readme

MACHINE = {
    "processor": "Test CPU 9000",
    "cores": 2,
    "python": "3.11.7",
    "platform": "Linux",
    "revision": "abc1234",
    "date": "2026-12-17",
}

TICK = {
    "benchmark": "tick",
    "machine": MACHINE,
    "ticks": 1000,
    "repeats": 3,
    "arbitration_graphs_version": "2.0.1",
    "goal_ratio": 0.5,
    "rows": [
        {
            "key": "a",
            "label": "(a) priority over cost(10) + fallback",
            "checks": "same",
            "like_for_like": True,
            "ours_us": 12.5,
            "ours_with_trace_us": 150.0,
            "theirs_us": 50.0,
            "ratio": 0.25,
        },
        {
            "key": "b_early_exit",
            "label": "(b) early exit",
            "checks": "not the same",
            "like_for_like": False,
            "ours_us": 5.0,
            "ours_with_trace_us": 900.0,
            "theirs_us": 100.0,
            "ratio": 0.05,
        },
    ],
}

README = """# Title

<!-- benchmark:tick -->
old tick table 1.0x
<!-- /benchmark:tick -->

Between the sections.

<!-- benchmark:load -->
old load table 5.3x
<!-- /benchmark:load -->
"""


def _render(tmp_path: Path, readme_text: str = README) -> tuple[str, list[str], list[str]]:
    (tmp_path / "tick.json").write_text(json.dumps(TICK), encoding="utf-8")
    warnings: list[str] = []
    text, rendered = readme.update(readme_text, results=tmp_path, benchmarks=tmp_path, warn=warnings.append)
    return text, rendered, warnings


def test_a_marked_section_is_replaced_by_its_table_and_machine(tmp_path: Path) -> None:
    text, rendered, _ = _render(tmp_path)
    assert rendered == ["tick"]
    assert "old tick table" not in text
    tick = readme.marker("tick").search(text)
    assert tick is not None
    body = tick.group(2)
    assert "| (a) priority over cost(10) + fallback | same | 12.5 | 150 | 50.0 | 0.25x |" in body
    assert "Test CPU 9000, 2 cores, Python 3.11.7, revision abc1234, 2026-12-17" in body
    assert "**holds**" in body
    assert text.startswith("# Title\n\n<!-- benchmark:tick -->\n| graph |")
    assert "\n<!-- /benchmark:tick -->\n\nBetween the sections.\n" in text


def test_a_missing_results_file_leaves_its_section_unchanged_and_warns(tmp_path: Path) -> None:
    text, _, warnings = _render(tmp_path)
    assert "<!-- benchmark:load -->\nold load table 5.3x\n<!-- /benchmark:load -->\n" in text
    assert len(warnings) == 1
    assert "load.json is missing" in warnings[0]


def test_rendering_twice_changes_nothing(tmp_path: Path) -> None:
    once, _, _ = _render(tmp_path)
    twice, _, _ = _render(tmp_path, once)
    assert once == twice


def test_an_unreadable_file_leaves_its_section_unchanged(tmp_path: Path) -> None:
    (tmp_path / "load.json").write_text("{not json", encoding="utf-8")
    text, rendered, warnings = _render(tmp_path)
    assert rendered == ["tick"]
    assert "old load table 5.3x" in text
    assert "unreadable" in warnings[0]


def test_other_benchmarks_render_generically(tmp_path: Path) -> None:
    load = {
        "benchmark": "load",
        "machine": MACHINE,
        "kinds": [{"kind": "lanelet-heavy", "ours_ms": 10.0, "theirs_ms": 55.0, "ratio": 5.5}],
        "overall_ratio": 5.1,
    }
    (tmp_path / "load.json").write_text(json.dumps(load), encoding="utf-8")
    text, rendered, warnings = _render(tmp_path)
    assert rendered == ["tick", "load"]
    assert not warnings
    assert "| lanelet-heavy | 10.0 | 55.0 | 5.50 |" in text
    assert "| overall_ratio | 5.10 |" in text
    assert "old load table" not in text


def test_a_marker_quoted_in_prose_is_not_a_section(tmp_path: Path) -> None:
    quoted = "Tables live between `<!-- benchmark:NAME -->` markers.\n" + README
    text, rendered, warnings = _render(tmp_path, quoted)
    assert rendered == ["tick"]
    assert all("NAME" not in warning for warning in warnings)
    assert text.startswith("Tables live between `<!-- benchmark:NAME -->` markers.\n")


def test_the_readme_is_rendered_from_the_committed_results() -> None:
    text = readme.README.read_text(encoding="utf-8")
    assert {"tick", "verify", "load", "simulate", "shared_scenarios"} <= set(readme.section_names(text))
    rendered, _ = readme.update(text, warn=lambda message: None)
    assert rendered == text, "run `python benchmarks/readme.py` to render the README from benchmarks/results"


def test_a_benchmark_may_render_its_own_section(tmp_path: Path) -> None:
    (tmp_path / "load.py").write_text(
        "def readme_markdown(figures):\n    return f\"custom {figures['ratio']}x\"\n", encoding="utf-8"
    )
    (tmp_path / "load.json").write_text(json.dumps({"benchmark": "load", "ratio": 5.5}), encoding="utf-8")
    text, rendered, _ = _render(tmp_path)
    assert rendered == ["tick", "load"]
    assert "<!-- benchmark:load -->\ncustom 5.5x\n<!-- /benchmark:load -->" in text


def test_the_campaign_table_states_its_goals() -> None:
    render = readme.renderer_for("campaign")
    figures = {
        "benchmark": "campaign",
        "machine": MACHINE,
        "runs": 24,
        "seconds_simulated": 20.0,
        "one_worker": 210.0,
        "two_workers": 300.0,
        "speedup": 300.0 / 210.0,
        "one_worker_cpu": 215.0,
        "two_workers_cpu": 200.0,
        "load_average": [0.5, 0.7],
    }
    text = render(figures)
    assert "| 1 worker | 210 | 215 | 200 | holds |" in text
    assert "| 2-worker speed-up | 1.43x |  | 1.8x | does not hold |" in text
    assert "load average 0.5 before and 0.7 after" in text
