"""Regenerate the README's performance tables and shared-files table from ``benchmarks/results/*.json``.

Run ``python benchmarks/readme.py`` to re-render the tables from the figures last written, or
``python benchmarks/readme.py --run`` to re-run the benchmarks first, each as a subprocess with modest
repeats (``--only tick simulate`` for some of them). Each table lives between ``<!-- benchmark:NAME -->``
and ``<!-- /benchmark:NAME -->`` in the README and names the machine its figures were measured on, so no
figure there is typed by hand. A missing or unreadable results file leaves its section as it is and
prints a warning.

``tick``, ``simulate`` and ``shared_scenarios`` have renderers here. Any other benchmark renders through
``readme_markdown(figures) -> str`` when its module defines one, else generically: each list of records
in its file becomes a table and its remaining scalar figures a ``figure | value`` table.
"""

from __future__ import annotations

import argparse
import importlib.util
import json
import math
import os
import re
import subprocess
import sys
import time
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import Any

REPO = Path(__file__).resolve().parents[1]
BENCHMARKS = REPO / "benchmarks"
RESULTS = BENCHMARKS / "results"
README = REPO / "README.md"

RUNS: dict[str, tuple[str, ...]] = {
    "tick": ("--ticks", "1000", "--repeats", "7"),
    "verify": (),
    "load": ("--repeat", "5"),
    "simulate": ("--seconds", "20", "--repeat", "5", "--parts"),
    "shared_scenarios": (),
}
"""The benchmarks ``--run`` re-runs, in this order, with their arguments: modest repeats, minutes in all."""

RUN_TIMEOUT_S = 900.0
"""A benchmark still running after this long is stopped; its previous figures stay."""

Figures = Mapping[str, Any]
Renderer = Callable[[Figures], str]


# -------------------------------------------------------------------------------------------------
# Formatting


def number(value: Any, digits: int = 3) -> str:
    """A figure with ``digits`` significant digits (at least the units), ``-`` for none."""
    if value is None:
        return "-"
    if isinstance(value, bool):
        return "yes" if value else "no"
    if isinstance(value, int):
        return f"{value:,}"
    if isinstance(value, float):
        if not math.isfinite(value):
            return str(value)
        if value == 0.0:
            return "0"
        decimals = max(0, digits - 1 - math.floor(math.log10(abs(value))))
        return f"{value:,.{decimals}f}"
    return str(value)


def times(value: Any) -> str:
    """A ratio as ``2.6x`` (``-`` for none)."""
    return "-" if value is None else f"{value:.2f}x" if value < 1.0 else f"{value:.1f}x"


def table(header: Sequence[str], rows: Sequence[Sequence[Any]], right: Sequence[bool] | None = None) -> str:
    """A Markdown table; ``right`` marks the columns aligned right (numbers)."""
    align = right if right is not None else [False] * len(header)
    lines = [
        "| " + " | ".join(header) + " |",
        "| " + " | ".join("---:" if flag else "---" for flag in align) + " |",
    ]
    lines.extend("| " + " | ".join(str(cell) for cell in row) + " |" for row in rows)
    return "\n".join(lines)


def machine_line(figures: Figures) -> str:
    """Where and when the figures were measured: processor, cores, Python, revision, date."""
    machine = figures.get("machine") or {}
    parts = [
        str(machine.get("processor") or "unknown processor"),
        f"{machine.get('cores', '?')} cores",
        f"Python {machine.get('python', '?')}",
        f"revision {machine.get('revision') or '?'}",
        str(machine.get("date", "?")),
    ]
    load = figures.get("load_average")
    if isinstance(load, list) and len(load) == 2:
        parts.append(f"load average {load[0]:.1f} before and {load[1]:.1f} after the run")
    return f"*Measured on {', '.join(parts)}.*"


# -------------------------------------------------------------------------------------------------
# Renderers


def render_tick(figures: Figures) -> str:
    """Median microseconds per tick, ours beside arbitration-graphs, with the goal on like-for-like rows."""
    version = figures.get("arbitration_graphs_version") or "?"
    goal = float(figures.get("goal_ratio", 0.5))
    rows = []
    verdicts = []
    for row in figures["rows"]:
        ratio = row.get("ratio")
        rows.append(
            [
                row["label"],
                row.get("checks", "same" if row["like_for_like"] else "not the same"),
                number(row["ours_us"]),
                number(row["ours_with_trace_us"]),
                number(row.get("theirs_us")),
                times(ratio),
            ]
        )
        if row["like_for_like"] and ratio is not None:
            verdicts.append(ratio <= goal)
    body = table(
        ["graph", "checks", "ours µs", "with trace µs", f"arbitration-graphs {version} µs", "ours / theirs"],
        rows,
        [False, False, True, True, True, True],
    )
    lines = [body, ""]
    if verdicts:
        held = "holds" if all(verdicts) else "does not hold"
        lines.append(
            f"Goal, ours at most {goal:g}x arbitration-graphs' time on the rows with the same checks: "
            f"**{held}**. Median of {figures.get('repeats', '?')} interleaved runs of "
            f"{number(figures.get('ticks'))} ticks."
        )
        lines.append("")
    lines.append(machine_line(figures))
    return "\n".join(lines)


def render_simulate(figures: Figures) -> str:
    """Simulated seconds per wall (and CPU) second on both sides, the speed-ups, the goal, the breakdown."""
    vehicles = figures.get("vehicles", "?")
    wall, cpu = figures["wall"], figures["cpu"]
    step = float(figures.get("step", 0.1))
    ours = f"{step:g} s step, decides every step"
    version = figures.get("highway_env_version", "?")
    sides = [
        ("lane_keeping", "arbitration-harness, lane-keeping graph", ours),
        ("full", "arbitration-harness, full `automated_driving()`", ours),
        (
            "highway_env",
            f"highway-env {version} `highway-fast-v0`, like for like",
            figures.get("highway_env_rates"),
        ),
        (
            "highway_env_default",
            f"highway-env {version} `highway-fast-v0`, its default rates (not like for like)",
            figures.get("highway_env_default_rates"),
        ),
    ]
    rows = [[label, rates, number(wall[key]), number(cpu[key])] for key, label, rates in sides if key in wall]
    lines = [
        table(
            [f"`highway_dense`, {vehicles} vehicles", "rates", "simulated s per wall s", "per CPU s"],
            rows,
            [False, False, True, True],
        ),
        "",
    ]
    speed_up = figures.get("speed_up")
    if speed_up:
        lines.append(
            table(
                [
                    "speed-up over highway-env",
                    "like for like",
                    "per CPU s",
                    "against its default rates (not like for like)",
                    "per CPU s",
                ],
                [
                    [
                        label,
                        (
                            f"**{times(speed_up[f'{key}/highway_env/wall'])}**"
                            if key == "full"
                            else times(speed_up[f"{key}/highway_env/wall"])
                        ),
                        times(speed_up[f"{key}/highway_env/cpu"]),
                        times(speed_up[f"{key}/highway_env_default/wall"]),
                        times(speed_up[f"{key}/highway_env_default/cpu"]),
                    ]
                    for key, label in (("full", "full graph"), ("lane_keeping", "lane-keeping graph"))
                ],
                [False, True, True, True, True],
            )
        )
        lines.append("")
        goal = float(figures.get("goal_speed_up", 10.0))
        held = "holds" if speed_up["full/highway_env/wall"] >= goal else "does not hold"
        lines.append(
            f"Goal, full graph at least {goal:g}x highway-env like for like (per wall second): **{held}**. "
            f"Median of {figures.get('repeat', '?')} interleaved trials of {figures.get('seconds', '?'):g} "
            "simulated seconds each."
        )
        lines.append("")
    else:
        lines.append("highway-env was not installed: no comparison.")
        lines.append("")
    breakdown = figures.get("parts")
    if breakdown:
        lines.append(
            table(
                ["where a full-graph step goes (timing wrappers)", "ms per step"],
                [[part["part"].strip(), number(part["ms"])] for part in breakdown],
                [False, True],
            )
        )
        lines.append("")
    lines.append(machine_line(figures))
    return "\n".join(lines)


def shared_scenarios_table(rows: Sequence[Figures]) -> str:
    """The runs on the shared files as a Markdown table (also what the benchmark prints)."""
    cells: list[list[Any]] = []
    for row in rows:
        if "unreadable" in row:
            cells.append([row["file"], f"unreadable: {row['unreadable']}", "", "", "", "", ""])
            continue
        collision = row["collision_at"]
        ttc = row["min_ttc"]
        cells.append(
            [
                row["file"],
                row["outcome"],
                "yes" if row["goal_reached"] else "no",
                "no" if collision is None else f"at {collision:.1f} s",
                "-" if ttc is None else f"{ttc:.2f}",
                ", ".join(row["behaviors"]),
                f"{row['wall']:.1f}",
            ]
        )
    return table(
        ["file", "outcome", "goal reached", "collision", "min TTC (s)", "behaviors", "wall (s)"],
        cells,
        [False, False, False, False, True, False, True],
    )


def render_shared_scenarios(figures: Figures) -> str:
    return shared_scenarios_table(figures["rows"]) + "\n\n" + machine_line(figures)


def render_generic(figures: Figures) -> str:
    """Any results file: each list of records becomes a table, the other scalar figures one more."""
    lines: list[str] = []
    scalars: list[list[str]] = []

    def walk(prefix: str, value: Any) -> None:
        if isinstance(value, Mapping):
            for key, item in value.items():
                walk(f"{prefix}.{key}" if prefix else str(key), item)
        elif isinstance(value, list) and value and all(isinstance(item, Mapping) for item in value):
            columns: list[str] = []
            for item in value:
                columns.extend(key for key in item if key not in columns)
            records = [[_cell(item.get(column)) for column in columns] for item in value]
            numeric = [all(_is_number(item.get(column)) for item in value) for column in columns]
            lines.extend([f"{prefix}:", "", table(columns, records, numeric), ""])
        elif value is None or isinstance(value, str | int | float | bool):
            scalars.append([prefix, _cell(value)])
        elif isinstance(value, list):
            scalars.append([prefix, ", ".join(_cell(item) for item in value)])

    walk("", {key: item for key, item in figures.items() if key not in ("benchmark", "machine")})
    if scalars:
        lines.extend([table(["figure", "value"], scalars, [False, True]), ""])
    if not lines:
        raise ValueError("no figures to show")
    lines.append(machine_line(figures))
    return "\n".join(lines)


def _is_number(value: Any) -> bool:
    return value is None or (isinstance(value, int | float) and not isinstance(value, bool))


def _cell(value: Any) -> str:
    if isinstance(value, list):
        return ", ".join(_cell(item) for item in value)
    if isinstance(value, Mapping):
        return ", ".join(f"{key} {_cell(item)}" for key, item in value.items())
    return number(value)


RENDERERS: dict[str, Renderer] = {
    "tick": render_tick,
    "simulate": render_simulate,
    "shared_scenarios": render_shared_scenarios,
}


def renderer_for(name: str, benchmarks: Path = BENCHMARKS) -> Renderer:
    """This module's renderer for ``name``, else the benchmark's own ``readme_markdown``, else generic."""
    if name in RENDERERS:
        return RENDERERS[name]
    source = benchmarks / f"{name}.py"
    if source.is_file() and "def readme_markdown(" in source.read_text(encoding="utf-8"):
        spec = importlib.util.spec_from_file_location(f"benchmarks.{name}", source)
        if spec is not None and spec.loader is not None:
            module = importlib.util.module_from_spec(spec)
            spec.loader.exec_module(module)
            own: Renderer = module.readme_markdown
            return own
    return render_generic


# -------------------------------------------------------------------------------------------------
# The README


def marker(name: str) -> re.Pattern[str]:
    """The section of ``name``: its opening marker, the rendered text, its closing marker."""
    return re.compile(
        rf"^(<!-- benchmark:{re.escape(name)} -->\n)(.*?)^(<!-- /benchmark:{re.escape(name)} -->)$",
        re.S | re.M,
    )


def section_names(text: str) -> list[str]:
    """The benchmark sections the text has markers for (each on a line of its own), in order."""
    return re.findall(r"^<!-- benchmark:([\w-]+) -->$", text, re.M)


def update(
    text: str,
    results: Path = RESULTS,
    benchmarks: Path = BENCHMARKS,
    warn: Callable[[str], None] | None = None,
) -> tuple[str, list[str]]:
    """``text`` with every marked section rendered from ``results/NAME.json``; also the names rendered.

    A section whose file is missing, unreadable or cannot be rendered is left as it is, with a warning.
    """
    say = warn if warn is not None else (lambda message: print(f"warning: {message}", file=sys.stderr))
    rendered: list[str] = []
    for name in section_names(text):
        path = results / f"{name}.json"
        try:
            figures = json.loads(path.read_text(encoding="utf-8"))
        except FileNotFoundError:
            say(f"{path} is missing: the README's {name} section is left as it is")
            continue
        except (OSError, json.JSONDecodeError) as error:
            say(f"{path} is unreadable ({error}): the README's {name} section is left as it is")
            continue
        try:
            body = renderer_for(name, benchmarks)(figures)
        except (KeyError, TypeError, ValueError, AttributeError) as error:
            say(f"{path} cannot be rendered ({type(error).__name__}: {error}): {name} left as it is")
            continue
        text = marker(name).sub(_replacement(body), text)
        rendered.append(name)
    return text, rendered


def _replacement(body: str) -> Callable[[re.Match[str]], str]:
    """The section's markers kept around the new body (a function, so backslashes in it stay literal)."""
    return lambda match: match.group(1) + body.rstrip("\n") + "\n" + match.group(3)


def run(names: Sequence[str]) -> None:
    """Re-run the benchmarks as subprocesses, their output shown; a failing one keeps its earlier figures."""
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join(filter(None, [str(REPO), env.get("PYTHONPATH", "")]))
    for name in names:
        command = [sys.executable, str(BENCHMARKS / f"{name}.py"), *RUNS.get(name, ())]
        print(f"== {' '.join(command[1:])}", flush=True)
        written = _written(name)
        started = time.perf_counter()
        try:
            code = subprocess.run(command, cwd=REPO, env=env, timeout=RUN_TIMEOUT_S, check=False).returncode
        except subprocess.TimeoutExpired:
            print(f"warning: {name} ran past {RUN_TIMEOUT_S:g} s and was stopped", file=sys.stderr)
            continue
        if code != 0:
            print(f"warning: {name} exited with {code}", file=sys.stderr)
        if _written(name) == written:
            print(
                f"warning: {name} wrote no results/{name}.json: its section keeps earlier figures",
                file=sys.stderr,
            )
        print(f"== {name}: {time.perf_counter() - started:.0f} s", flush=True)


def _written(name: str) -> int | None:
    """When ``results/NAME.json`` was last written (``None``: never)."""
    try:
        return (RESULTS / f"{name}.json").stat().st_mtime_ns
    except FileNotFoundError:
        return None


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--run", action="store_true", help="re-run the benchmarks before rendering")
    parser.add_argument("--only", nargs="+", choices=sorted(RUNS), help="re-run only these benchmarks")
    parser.add_argument("--readme", type=Path, default=README)
    args = parser.parse_args(argv)
    if args.run:
        run(args.only if args.only else list(RUNS))
    text = args.readme.read_text(encoding="utf-8")
    new, rendered = update(text)
    if new != text:
        args.readme.write_text(new, encoding="utf-8")
    print(f"{args.readme.name}: rendered {', '.join(rendered) if rendered else 'nothing'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
