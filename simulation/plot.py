"""Plots of a run: the behavior chosen over time (paper Fig. 3) and a top-down view of the run.

Drawn on a bare matplotlib ``Figure`` with the Agg canvas, so plotting never touches a display or
pyplot's global state.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import IO

import numpy as np
from matplotlib.axes import Axes
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.collections import LineCollection, PolyCollection
from matplotlib.figure import Figure

from scenario_library.boxes import box_corners
from scenario_library.commonroad.model import Scenario
from simulation.closed_loop import RunResult

__all__ = [
    "behavior_timeline",
    "plot_behaviors",
    "plot_formats",
    "plot_run",
    "plot_top_down",
    "save_run_plot",
]


def behavior_timeline(result: RunResult) -> list[tuple[str, float, float]]:
    """Spans ``(behavior, start, end)`` during which one behavior stayed in control."""
    spans: list[tuple[str, float, float]] = []
    for record in result.ticks:
        name = record.behavior or "(none)"
        end = record.t + result.dt
        if spans and spans[-1][0] == name:
            spans[-1] = (name, spans[-1][1], end)
        else:
            spans.append((name, record.t, end))
    return spans


def _colors(names: Sequence[str]) -> dict[str, tuple[float, float, float, float]]:
    from matplotlib import colormaps

    palette = colormaps["tab10"]
    return {name: palette(i % 10) for i, name in enumerate(names)}


def _behavior_names(result: RunResult) -> list[str]:
    names: list[str] = []
    for name, _, _ in behavior_timeline(result):
        if name not in names:
            names.append(name)
    return names


def plot_behaviors(result: RunResult, ax: Axes) -> None:
    """Fig. 3 style: one row per behavior, a bar wherever it was in control."""
    names = _behavior_names(result)
    colors = _colors(names)
    rows = {name: i for i, name in enumerate(names)}
    for name, start, end in behavior_timeline(result):
        ax.broken_barh([(start, end - start)], (rows[name] - 0.3, 0.6), color=colors[name])
    ax.set_yticks(range(len(names)), names)
    ax.set_ylim(-0.6, len(names) - 0.4)
    ax.set_xlim(0.0, max(result.duration + result.dt, result.dt))
    ax.invert_yaxis()
    ax.set_xlabel("time [s]")
    ax.set_title(f"behavior selection: {result.scenario_id} ({result.outcome})")
    ax.grid(axis="x", alpha=0.3)


def plot_top_down(result: RunResult, scenario: Scenario, ax: Axes) -> None:
    """Lanelets, the other road users' tracks and the ego's path coloured by behavior."""
    polygons = [
        np.concatenate([lanelet.left_vertices, lanelet.right_vertices[::-1]])
        for lanelet in scenario.lanelets.values()
    ]
    ax.add_collection(PolyCollection(polygons, facecolors="0.92", edgecolors="0.6", linewidths=0.4))
    tracks: dict[int, list[tuple[float, float]]] = {}
    for objects in result.objects:
        for i, oid in enumerate(objects.ids.tolist()):
            tracks.setdefault(oid, []).append((float(objects.x[i]), float(objects.y[i])))
    lines = [np.array(track) for track in tracks.values() if len(track) > 1]
    if lines:
        ax.add_collection(LineCollection(lines, colors="0.45", linewidths=0.6, alpha=0.7))
    if result.objects:
        last = result.objects[-1]
        boxes = box_corners(last.x, last.y, last.heading, last.length, last.width)
        ax.add_collection(PolyCollection(list(boxes), facecolors="0.55", edgecolors="0.3"))
    names = _behavior_names(result)
    colors = _colors(names)
    xy = np.array([(r.ego.x, r.ego.y) for r in result.ticks]).reshape(-1, 2)
    if len(xy) > 1:
        segments = np.stack([xy[:-1], xy[1:]], axis=1)
        seg_colors = [colors[r.behavior or "(none)"] for r in result.ticks[:-1]]
        ax.add_collection(LineCollection(list(segments), colors=seg_colors, linewidths=2.0))
    if result.ticks:
        ego = result.ticks[-1].ego
        corners = box_corners(ego.x, ego.y, ego.heading, ego.length, ego.width)
        ax.add_collection(PolyCollection([corners], facecolors="tab:red", edgecolors="k"))
        hits = [r for r in result.ticks if r.metrics.collided]
        if hits:
            ax.plot([r.ego.x for r in hits], [r.ego.y for r in hits], "kx", markersize=8)
    for name in names:
        ax.plot([], [], color=colors[name], linewidth=2.0, label=name)
    if names:
        ax.legend(loc="best", fontsize="small")
    seen = [xy, *lines] if lines else [xy]
    extent = np.concatenate(seen) if any(len(a) for a in seen) else np.zeros((1, 2))
    low, high = extent.min(axis=0) - 15.0, extent.max(axis=0) + 15.0
    ax.set_xlim(low[0], high[0])
    ax.set_ylim(low[1], high[1])
    span = high - low
    # Equal scales unless the run is a long thin strip (a highway), which would vanish.
    if max(span) / max(min(span), 1e-6) < 6.0:
        ax.set_aspect("equal", adjustable="box")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_title("top-down view")


def plot_run(result: RunResult, scenario: Scenario) -> Figure:
    """A figure with the behavior timeline above the top-down view."""
    figure = Figure(figsize=(11.0, 9.0), layout="constrained")
    FigureCanvasAgg(figure)
    top, bottom = figure.subplots(2, 1, height_ratios=(1, 3))
    plot_behaviors(result, top)
    plot_top_down(result, scenario, bottom)
    return figure


def save_run_plot(
    result: RunResult, scenario: Scenario, target: str | Path | IO[bytes], *, format: str | None = None
) -> str | Path | IO[bytes]:
    """Write `plot_run` to ``target``, a path or a binary stream; returns ``target``.

    The format is ``format``, else the path's suffix (PNG, SVG, PDF, ...), else PNG. A path is
    written in place, as the shell's ``>`` would (a FIFO stays a FIFO, a symlink is followed, a
    file keeps its mode); the command line writes atomically through `arbiter.output` instead.
    """
    figure = plot_run(result, scenario)
    if format is None:
        suffix = Path(target).suffix.lower() if isinstance(target, str | Path) else ""
        format = suffix[1:] if suffix else "png"
    figure.savefig(target, dpi=110, format=format)
    return target


def plot_formats() -> frozenset[str]:
    """The file suffixes (``.png``, ``.svg``, ...) `save_run_plot` can write."""
    return frozenset(f".{name}" for name in FigureCanvasAgg(Figure()).get_supported_filetypes())
