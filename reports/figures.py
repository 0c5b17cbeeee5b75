"""Small deterministic SVG figures for the report: histograms of the per-run safety margins."""

from __future__ import annotations

import math
from collections.abc import Sequence
from xml.sax.saxutils import escape

__all__ = ["histogram"]

_W, _H, _PAD = 360, 180, 34


def histogram(values: Sequence[float], title: str, unit: str, bins: int = 10) -> str:
    """An SVG histogram of ``values`` (e.g. each run's minimum TTC); a note when there are none."""
    finite = sorted(v for v in values if math.isfinite(v))
    centre = f'x="{_W / 2}" text-anchor="middle"'
    head = f'<text {centre} y="14" font-size="12" font-weight="bold">{escape(title)}</text>'
    if not finite:
        body = f'<text {centre} y="{_H / 2}" font-size="11">no finite values</text>'
        return _frame(head + body)
    low, high = finite[0], finite[-1]
    span = high - low or 1.0
    counts = [0] * bins
    for value in finite:
        counts[min(int((value - low) / span * bins), bins - 1)] += 1
    tallest = max(counts)
    plot_w, plot_h = _W - 2 * _PAD, _H - 2 * _PAD
    bar_w = plot_w / bins
    bars = []
    for index, count in enumerate(counts):
        h = plot_h * count / tallest
        x = _PAD + index * bar_w
        bars.append(
            f'<rect x="{x:.1f}" y="{_PAD + plot_h - h:.1f}" width="{bar_w - 2:.1f}" height="{h:.1f}"'
            f' fill="#607d8b"><title>{count} runs</title></rect>'
        )
    axis = (
        f'<line x1="{_PAD}" y1="{_PAD + plot_h}" x2="{_PAD + plot_w}" y2="{_PAD + plot_h}" stroke="#333"/>'
        f'<text x="{_PAD}" y="{_H - 12}" font-size="10">{low:.2f}</text>'
        f'<text x="{_PAD + plot_w}" y="{_H - 12}" font-size="10" text-anchor="end">'
        f"{high:.2f} {escape(unit)}</text>"
        f'<text x="{_PAD - 4}" y="{_PAD + 4}" font-size="10" text-anchor="end">{tallest}</text>'
    )
    return _frame(head + "".join(bars) + axis)


def _frame(content: str) -> str:
    return (
        f'<svg xmlns="http://www.w3.org/2000/svg" width="{_W}" height="{_H}" viewBox="0 0 {_W} {_H}"'
        f' role="img" font-family="sans-serif">{content}</svg>'
    )
