"""Polyline geometry: arc length, projection, cutting and exact lateral offsets."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from scenario_library.geometry import (
    GeometryError,
    arc,
    arc_lengths,
    as_polyline,
    concatenate,
    cut,
    headings_at,
    interpolate,
    offset,
    project,
    straight,
)

L_SHAPE = np.array([[0.0, 0.0], [10.0, 0.0], [10.0, 10.0]])


def test_arc_lengths_and_interpolation() -> None:
    assert arc_lengths(L_SHAPE).tolist() == [0.0, 10.0, 20.0]
    assert interpolate(L_SHAPE, [5.0, 15.0, 99.0]).tolist() == [[5.0, 0.0], [10.0, 5.0], [10.0, 10.0]]
    assert headings_at(L_SHAPE, [1.0, 11.0]).tolist() == pytest.approx([0.0, math.pi / 2])


def test_projection_gives_arc_length_and_signed_offset() -> None:
    p = project(L_SHAPE, [[5.0, 1.0], [11.0, 5.0], [-2.0, -0.5], [10.0, 12.0]])
    assert p.s.tolist() == pytest.approx([5.0, 15.0, -2.0, 22.0])
    assert p.d.tolist() == pytest.approx([1.0, -1.0, -0.5, 0.0])


@given(
    s=st.floats(0.0, 20.0),
    d=st.floats(-3.0, 3.0),
)
def test_projection_inverts_interpolation_on_a_curve(s: float, d: float) -> None:
    curve = arc([0.0, 0.0], 0.0, 20.0, math.pi / 2, step=0.5)
    length = float(arc_lengths(curve)[-1])
    s = min(s, length)
    point = interpolate(curve, s)
    heading = float(headings_at(curve, s))
    shifted = point + d * np.array([-math.sin(heading), math.cos(heading)])
    p = project(curve, shifted)
    assert p.s[0] == pytest.approx(s, abs=0.1)  # d times the 0.025 rad step between segments
    assert p.d[0] == pytest.approx(d, abs=0.05)


def test_cut_keeps_exact_ends_and_length() -> None:
    piece = cut(L_SHAPE, 5.0, 15.0)
    assert piece.tolist() == [[5.0, 0.0], [10.0, 0.0], [10.0, 5.0]]
    assert arc_lengths(piece)[-1] == pytest.approx(10.0)
    with pytest.raises(GeometryError, match="empty range"):
        cut(L_SHAPE, 7.0, 7.0)


def test_offset_of_an_arc_is_concentric() -> None:
    curve = arc([0.0, 20.0], -math.pi / 2, 20.0, math.pi / 2, step=0.25)
    center = np.array([20.0, 20.0])
    inner = offset(curve, 3.5)
    radii = np.hypot(*(inner - center).T)
    assert radii == pytest.approx(np.full(len(inner), 16.5), abs=1e-3)


def test_straight_and_arc_pieces() -> None:
    assert np.allclose(straight([1.0, 1.0], math.pi / 2, 10.0, step=5.0), [[1, 1], [1, 6], [1, 11]])
    right_turn = arc([0.0, 0.0], 0.0, 15.0, -math.pi / 2, count=30)
    assert len(right_turn) == 31
    assert np.allclose(right_turn[-1], [15.0, -15.0])


def test_bad_polylines_are_named() -> None:
    with pytest.raises(GeometryError, match="needs at least two distinct points"):
        as_polyline([[1.0, 1.0], [1.0, 1.0]], "left bound")
    with pytest.raises(GeometryError, match="non-finite"):
        as_polyline([[0.0, 0.0], [math.nan, 1.0]])
    assert concatenate([L_SHAPE[:2], L_SHAPE[1:]]).shape == (3, 2)
