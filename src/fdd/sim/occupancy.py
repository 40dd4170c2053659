"""The occupancy grid rasterised from the room layout, shared by AMCL and the planner."""

from __future__ import annotations

import base64
import zlib
from dataclasses import dataclass

import numpy as np
from scipy import ndimage

from fdd.sim.layout import RoomLayout

OCCUPIED = 100
FREE = 0


@dataclass(frozen=True, eq=False)
class OccupancyGrid:
    """A ROS-style map: ``data[row, col]`` is 0 (free) or 100 (occupied).

    Row ``i`` spans y in ``[origin_y + i*res, origin_y + (i+1)*res)``, column ``j`` likewise in
    x. The map frame is the world frame.
    """

    data: np.ndarray  # (H, W) uint8
    origin: tuple[float, float]  # m, world position of the lower-left corner of cell (0, 0)
    resolution: float  # m per cell

    @property
    def shape(self) -> tuple[int, int]:
        return self.data.shape

    @property
    def occupied(self) -> np.ndarray:
        return self.data == OCCUPIED

    def world_to_cell(self, xy: np.ndarray) -> np.ndarray:
        """Cell indices (N, 2) as (row, col) of world points (N, 2) in m; may be off the map."""
        xy = np.asarray(xy, dtype=float)
        col = np.floor((xy[..., 0] - self.origin[0]) / self.resolution).astype(np.int64)
        row = np.floor((xy[..., 1] - self.origin[1]) / self.resolution).astype(np.int64)
        return np.stack([row, col], axis=-1)

    def cell_to_world(self, rc: np.ndarray) -> np.ndarray:
        """World positions (N, 2) in m of the centres of cells (N, 2) given as (row, col)."""
        rc = np.asarray(rc)
        x = self.origin[0] + (rc[..., 1] + 0.5) * self.resolution
        y = self.origin[1] + (rc[..., 0] + 0.5) * self.resolution
        return np.stack([x, y], axis=-1)

    def in_bounds(self, rc: np.ndarray) -> np.ndarray:
        rc = np.asarray(rc)
        h, w = self.shape
        return (rc[..., 0] >= 0) & (rc[..., 0] < h) & (rc[..., 1] >= 0) & (rc[..., 1] < w)


def grid_record(grid: OccupancyGrid) -> dict:
    """The grid as JSON-safe values (cells zlib-compressed), for a run file's metadata."""
    h, w = grid.shape
    cells = base64.b64encode(zlib.compress(np.ascontiguousarray(grid.data, np.uint8).tobytes()))
    return {"shape": [h, w], "origin": [float(v) for v in grid.origin],
            "resolution": float(grid.resolution), "cells": cells.decode("ascii")}  # fmt: skip


def grid_from_record(record: dict) -> OccupancyGrid:
    """The grid ``grid_record`` wrote."""
    h, w = record["shape"]
    data = np.frombuffer(zlib.decompress(base64.b64decode(record["cells"])), np.uint8)
    origin = tuple(float(v) for v in record["origin"])
    return OccupancyGrid(data.reshape(h, w).copy(), origin, float(record["resolution"]))


def distance_field(grid: OccupancyGrid, max_dist: float = np.inf) -> np.ndarray:
    """Distance (H, W) in m from each cell centre to the nearest occupied cell's, capped."""
    occupied = grid.occupied
    if not occupied.any():
        return np.full(grid.shape, max_dist, dtype=float)
    dist = ndimage.distance_transform_edt(~occupied) * grid.resolution
    return np.minimum(dist, max_dist)


def rasterize(layout: RoomLayout, resolution: float) -> OccupancyGrid:
    """Mark every cell that a wall or obstacle footprint overlaps (touching does not count)."""
    xmin, ymin, xmax, ymax = layout.bounds
    w = int(np.ceil((xmax - xmin) / resolution - 1e-9))
    h = int(np.ceil((ymax - ymin) / resolution - 1e-9))
    rows, cols = np.mgrid[0:h, 0:w]
    grid = OccupancyGrid(np.zeros((h, w), dtype=np.uint8), (xmin, ymin), resolution)
    centers = grid.cell_to_world(np.stack([rows.ravel(), cols.ravel()], axis=-1))
    occupied = np.zeros(len(centers), dtype=bool)
    for shape in layout.shapes:
        occupied |= shape.overlaps_squares(centers, resolution / 2)
    grid.data[:] = np.where(occupied, OCCUPIED, FREE).reshape(h, w)
    return grid
