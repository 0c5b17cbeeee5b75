"""The occupancy raster blocks obstacles with their margin and everything off the drivable area."""

from __future__ import annotations

import math

import numpy as np
import shapely

from behaviors.planning.occupancy import Footprint, OccupancyGrid, box_polygons

AREA = shapely.box(0.0, 0.0, 20.0, 10.0)
OBSTACLE = shapely.box(10.0, 4.0, 12.0, 6.0)


def grid(margin: float = 0.2) -> OccupancyGrid:
    return OccupancyGrid.build(AREA, OBSTACLE, (-1.0, -1.0, 21.0, 11.0), 0.1, margin)


def test_obstacles_grow_by_the_margin_and_the_border_shrinks() -> None:
    g = grid()
    points = np.array(
        [[11.0, 5.0], [9.85, 5.0], [9.5, 5.0], [5.0, 5.0], [5.0, 0.02], [5.0, -0.5], [30.0, 5.0]]
    )
    assert g.blocked_at(points).tolist() == [True, True, False, False, True, True, True]


def test_footprint_check_is_conservative_against_exact_boxes() -> None:
    g = grid()
    fp = Footprint.of(4.5, 1.6, 1.3, 0.1)
    xs = np.linspace(1.0, 18.0, 120)
    for heading in (0.0, 0.7, math.pi / 2):
        ys = np.full_like(xs, 5.0 - 2.0 * math.sin(heading))
        hs = np.full_like(xs, heading)
        free = ~g.collides(fp, xs, ys, hs)
        cx, cy = xs + 1.3 * np.cos(hs), ys + 1.3 * np.sin(hs)
        boxes = box_polygons(cx, cy, hs, 4.5, 1.6)
        exact = shapely.intersects(boxes, OBSTACLE) | ~shapely.within(boxes, AREA)
        assert not np.any(free & exact)
        assert np.any(free)


def test_no_obstacles_leaves_the_area_free() -> None:
    g = OccupancyGrid.build(AREA, shapely.GeometryCollection(), (0.0, 0.0, 20.0, 10.0), 0.2, 0.3)
    assert not g.blocked[10:-10, 10:-10].any()
