"""Behavior timelines like the paper's Fig. 3: which behavior was in control over time, one row each.

Drawn from a run's run-length encoded decision sequence (`reports.runs.encode`), so the bundle
alone draws it. A row per behavior the run selected, in the graph's order (the paper's rows), and a
row ``(no decision)`` for ticks where the graph yielded none.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any
from xml.sax.saxutils import escape

from reports.figures import frame

__all__ = ["NO_DECISION", "time_step", "timeline"]

NO_DECISION = "(no decision)"
_W, _LEFT, _RIGHT, _TOP, _ROW = 660, 170, 16, 24, 15


def time_step(span: float) -> float:
    """A round tick spacing giving at most about eight ticks over ``span`` seconds.

    Examples
    --------
    >>> time_step(112.0), time_step(20.0), time_step(3.0)
    (20.0, 5.0, 0.5)
    """
    if span <= 0:
        return 1.0
    raw = span / 8
    scale = 10.0 ** math.floor(math.log10(raw))
    return next(k * scale for k in (1, 2, 5, 10) if k * scale >= raw)


def timeline(runs: Sequence[Sequence[Any]], dt: float, order: Sequence[str], title: str) -> str:
    """The SVG timeline of one run.

    ``runs`` is ``[[leaf, ticks], ...]``; ``order`` the graph's behaviors in placement order (rows
    follow it; a behavior not in it comes last). Tick ``k`` covers ``[k dt, (k + 1) dt)``.
    """
    used = {str(leaf) for leaf, _ in runs}
    rows = [name for name in order if name in used]
    rows += sorted(used - set(order) - {""})
    if "" in used:
        rows.append(NO_DECISION)
    total = sum(int(ticks) for _, ticks in runs)
    span = total * dt
    plot_w = _W - _LEFT - _RIGHT
    height = _TOP + _ROW * max(len(rows), 1) + 34
    parts = [
        f'<text x="{_W / 2}" y="14" font-size="12" font-weight="bold" text-anchor="middle">'
        f"{escape(title)}</text>"
    ]
    for index, name in enumerate(rows):
        y = _TOP + index * _ROW
        if index % 2 == 0:
            parts.append(f'<rect x="{_LEFT}" y="{y}" width="{plot_w}" height="{_ROW}" fill="#f5f5f5"/>')
        parts.append(
            f'<text x="{_LEFT - 6}" y="{y + _ROW - 4}" font-size="10" text-anchor="end">{escape(name)}</text>'
        )
    scale = plot_w / span if span > 0 else 0.0
    start = 0
    for leaf, ticks in runs:
        row = rows.index(NO_DECISION if leaf == "" else str(leaf))
        x, w = _LEFT + start * dt * scale, max(int(ticks) * dt * scale, 0.5)
        colour = "#c62828" if leaf == "" else "#2e7d32"
        begin, end = start * dt, (start + int(ticks)) * dt
        parts.append(
            f'<rect class="active" x="{x:.2f}" y="{_TOP + row * _ROW + 2}" width="{w:.2f}"'
            f' height="{_ROW - 4}" fill="{colour}"><title>{escape(str(leaf) or NO_DECISION)}:'
            f" {begin:.1f}-{end:.1f} s</title></rect>"
        )
        start += int(ticks)
    axis_y = _TOP + _ROW * max(len(rows), 1)
    parts.append(f'<line x1="{_LEFT}" y1="{axis_y}" x2="{_LEFT + plot_w}" y2="{axis_y}" stroke="#333"/>')
    step = time_step(span)
    mark = 0.0
    while mark <= span + 1e-9:
        x = _LEFT + mark * scale
        parts.append(
            f'<line x1="{x:.2f}" y1="{axis_y}" x2="{x:.2f}" y2="{axis_y + 4}" stroke="#333"/>'
            f'<text x="{x:.2f}" y="{axis_y + 15}" font-size="10" text-anchor="middle">{mark:g}</text>'
        )
        mark = round(mark + step, 9)
    parts.append(
        f'<text x="{_LEFT + plot_w / 2}" y="{axis_y + 29}" font-size="10" text-anchor="middle">'
        "time [s]</text>"
    )
    return frame(_W, height, "".join(parts), title)
