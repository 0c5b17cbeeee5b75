"""Occupancy raster of a parking area and a vectorised footprint check against it.

The planner checks thousands of candidate poses per plan; a boolean raster with the obstacles
grown by a safety margin and the area's border shrunk by half a cell turns each check into array
indexing. A cell is blocked when its centre is too close to an obstacle or outside the drivable
area, and the footprint is sampled more densely than the cells, so a free answer is conservative.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt
import shapely
from shapely.geometry.base import BaseGeometry

FloatArray = npt.NDArray[np.float64]
BoolArray = npt.NDArray[np.bool_]

__all__ = ["Footprint", "OccupancyGrid", "box_polygons"]


@dataclass(frozen=True, slots=True, eq=False)
class Footprint:
    """Points on the outline and the long axis of the vehicle box, in the rear-axle frame.

    ``offset`` is how far the box centre lies ahead of the rear axle.
    """

    length: float
    width: float
    offset: float
    points: FloatArray

    @staticmethod
    def of(length: float, width: float, offset: float, spacing: float) -> Footprint:
        """The box sampled every at most ``spacing`` metres along its outline and long axis."""
        hl, hw = 0.5 * length, 0.5 * width
        nx = max(2, math.ceil(length / spacing) + 1)
        ny = max(2, math.ceil(width / spacing) + 1)
        xs = np.linspace(-hl, hl, nx)
        ys = np.linspace(-hw, hw, ny)
        pts = np.concatenate(
            [
                np.column_stack([xs, np.full(nx, -hw)]),
                np.column_stack([xs, np.full(nx, hw)]),
                np.column_stack([np.full(ny, -hl), ys]),
                np.column_stack([np.full(ny, hl), ys]),
                np.column_stack([xs, np.zeros(nx)]),
            ]
        )
        pts[:, 0] += offset
        return Footprint(length, width, offset, pts)

    def world_points(self, x: FloatArray, y: FloatArray, heading: FloatArray) -> FloatArray:
        """Footprint points of every pose, shape ``(n, m, 2)``."""
        c, s = np.cos(heading)[:, None], np.sin(heading)[:, None]
        px, py = self.points[None, :, 0], self.points[None, :, 1]
        return np.stack([x[:, None] + c * px - s * py, y[:, None] + s * px + c * py], axis=-1)


@dataclass(frozen=True, slots=True, eq=False)
class OccupancyGrid:
    """Blocked cells (``blocked[row, col]``, row along y) of a window; outside the window is blocked."""

    x0: float
    y0: float
    resolution: float
    blocked: BoolArray

    @staticmethod
    def build(
        drivable: BaseGeometry,
        obstacles: BaseGeometry,
        bounds: tuple[float, float, float, float],
        resolution: float,
        margin: float,
    ) -> OccupancyGrid:
        """Raster of ``bounds`` (min x, min y, max x, max y): blocked within ``margin`` of an
        obstacle or outside ``drivable``, both widened by the half cell diagonal."""
        min_x, min_y, max_x, max_y = bounds
        nx = max(1, math.ceil((max_x - min_x) / resolution))
        ny = max(1, math.ceil((max_y - min_y) / resolution))
        cx = min_x + (np.arange(nx) + 0.5) * resolution
        cy = min_y + (np.arange(ny) + 0.5) * resolution
        gx, gy = np.meshgrid(cx, cy)
        half_diagonal = resolution * math.sqrt(0.5)
        inner = drivable.buffer(-half_diagonal)
        shapely.prepare(inner)
        free = np.asarray(shapely.contains_xy(inner, gx.ravel(), gy.ravel()), dtype=bool)
        if not obstacles.is_empty:
            grown = obstacles.buffer(margin + half_diagonal)
            shapely.prepare(grown)
            free &= ~np.asarray(shapely.intersects_xy(grown, gx.ravel(), gy.ravel()), dtype=bool)
        return OccupancyGrid(min_x, min_y, resolution, ~free.reshape(ny, nx))

    def blocked_at(self, points: FloatArray) -> BoolArray:
        """Whether each point (``(..., 2)``) lies in a blocked cell or outside the window."""
        col = np.floor((points[..., 0] - self.x0) / self.resolution).astype(np.int64)
        row = np.floor((points[..., 1] - self.y0) / self.resolution).astype(np.int64)
        ny, nx = self.blocked.shape
        inside = (col >= 0) & (col < nx) & (row >= 0) & (row < ny)
        result = np.ones(col.shape, dtype=bool)
        result[inside] = self.blocked[row[inside], col[inside]]
        return result

    def collides(self, footprint: Footprint, x: FloatArray, y: FloatArray, heading: FloatArray) -> BoolArray:
        """Per pose (rear axle), whether the vehicle touches a blocked cell."""
        if len(x) == 0:
            return np.zeros(0, dtype=bool)
        hit = self.blocked_at(footprint.world_points(x, y, heading)).any(axis=1)
        return np.asarray(hit, dtype=bool)


def box_polygons(
    x: npt.ArrayLike, y: npt.ArrayLike, heading: npt.ArrayLike, length: float, width: float
) -> npt.NDArray[np.object_]:
    """Shapely oriented boxes centred at the given poses (for exact checks)."""
    xa, ya, ha = (np.atleast_1d(np.asarray(v, dtype=np.float64)) for v in (x, y, heading))
    hl, hw = 0.5 * length, 0.5 * width
    local = np.array([(hl, hw), (-hl, hw), (-hl, -hw), (hl, -hw)])
    c, s = np.cos(ha)[:, None], np.sin(ha)[:, None]
    rings = np.stack(
        [xa[:, None] + c * local[:, 0] - s * local[:, 1], ya[:, None] + s * local[:, 0] + c * local[:, 1]],
        axis=-1,
    )
    return np.asarray(shapely.polygons(rings), dtype=object)
