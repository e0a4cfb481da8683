"""Ignition sources: points, segments and mask images, each with a start time.

A source becomes active when the simulation time reaches its start; it then
gives the front exact start times near itself (see
:meth:`burnsim.fire.spread.Front.add_seeds`): ``start + d / V`` with ``d`` the
straight 3D distance from the cell centre to the nearest point of the source
on the current sheet, for cells within ``radius`` cells of it and the cells it
touches. With ``radius = 0`` (the paper's rules) only the cells the source
touches start, at ``start``: the cell that holds a point, or for a point on an
edge or a corner every cell that shares it.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import ndimage

from burnsim.fire.grid import Grid


@dataclass(frozen=True)
class Source:
    """One ignition source in sheet coordinates.

    Attributes:
        start: time it catches fire [s].
        segment: (2, 2) float64 [m] — end points (x, y) of a point (both equal)
            or a line; None for a mask.
        mask: (N, M) bool cells of a mask image; None for points and lines.
    """

    start: float
    segment: np.ndarray | None = None
    mask: np.ndarray | None = None


@dataclass(frozen=True)
class Factor:
    """A source's travel time on a uniform sheet, ``T0 = start + slowness * d`` [s]
    with ``d`` the straight distance to its current position (a point, or a segment
    between two points), which the eikonal update factors out (``T = T0 + tau``, and
    the stencil differences ``tau``): for a uniform speed ``tau = 0`` and the front is
    exact at any resolution, and near a source, where ``T`` has a kink the upwind
    differences cannot follow, ``tau`` stays smooth.

    Attributes:
        cells: (2, 4) int64 — padded indices of the 4 cells around each end point.
        weights: (2, 4) float64 — their bilinear weights: an end point's current 3D
            position is ``sum_k weights[k] * centres[cells[k]]``.
        start: the source's start time [s].
        slowness: ``1 / V`` at the source when it starts [s/m].
    """

    cells: np.ndarray
    weights: np.ndarray
    start: float
    slowness: float


def bilinear(rows: int, cols: int, spacing: float,
             points: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The 4 cells around each of ``points`` ``(K, 2)`` [m] (sheet coordinates) and their
    bilinear weights: ``(rows (K, 4), cols (K, 4), weights (K, 4))``, extrapolated
    linearly within half a cell of the edge (exact for an affine sheet)."""
    fx = points[:, 0] / spacing - 0.5
    fy = points[:, 1] / spacing - 0.5
    ix = np.clip(np.floor(fx).astype(int), 0, cols - 2)
    iy = np.clip(np.floor(fy).astype(int), 0, rows - 2)
    wx, wy = fx - ix, fy - iy
    corner_rows = np.stack([iy, iy, iy + 1, iy + 1], axis=-1)
    corner_cols = np.stack([ix, ix + 1, ix, ix + 1], axis=-1)
    weights = np.stack([(1 - wy) * (1 - wx), (1 - wy) * wx, wy * (1 - wx), wy * wx], axis=-1)
    return corner_rows, corner_cols, weights


def surface_point(centres: np.ndarray, spacing: float, points: np.ndarray) -> np.ndarray:
    """3D positions ``(K, 3)`` [m] of sheet coordinates ``points`` ``(K, 2)`` [m]:
    the cell centres ``(N, M, 3)`` interpolated by :func:`bilinear`."""
    rows, cols, weights = bilinear(centres.shape[0], centres.shape[1], spacing, points)
    return np.einsum("kc,kcx->kx", weights, centres[rows, cols])


def segment_factor(grid: Grid, slowness: np.ndarray, segment: np.ndarray,
                   start: float) -> Factor | None:
    """The :class:`Factor` of a point or segment ``(2, 2)`` [m] that starts at ``start``
    [s], with the slowness interpolated at its first end; None where the sheet
    there does not burn (infinite slowness)."""
    rows, cols, weights = bilinear(grid.rows, grid.cols, grid.spacing, segment)
    cells = grid.to_padded_index(rows, cols)
    at_start = float(weights[0] @ slowness[cells[0]])
    if not np.isfinite(at_start):
        return None
    return Factor(cells.astype(np.int64), weights, float(start), at_start)


def touched_cells(grid: Grid, segment: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``(rows, cols)`` of the cells whose closed square the point or segment ``(2, 2)``
    [m] touches: a point on an edge or a corner touches every cell that shares it."""
    h = grid.spacing
    a, b = segment
    count = int(np.ceil(np.linalg.norm(b - a) / (0.25 * h))) + 1
    samples = a + np.linspace(0.0, 1.0, count)[:, None] * (b - a)
    nudge = 1e-9 * h
    found = []
    for dx in (-nudge, nudge):
        for dy in (-nudge, nudge):
            cols = np.floor((samples[:, 0] + dx) / h).astype(int)
            rows = np.floor((samples[:, 1] + dy) / h).astype(int)
            inside = (cols >= 0) & (cols < grid.cols) & (rows >= 0) & (rows < grid.rows)
            found.append(rows[inside] * grid.cols + cols[inside])
    flat = np.unique(np.concatenate(found))
    return np.divmod(flat, grid.cols)


def segment_seeds(grid: Grid, centres: np.ndarray, slowness: np.ndarray,
                  segment: np.ndarray, start: float,
                  radius: float) -> tuple[np.ndarray, np.ndarray]:
    """Start cells and times of a point or segment ``(2, 2)`` [m] (see the module doc).

    The cells are those the segment touches (:func:`touched_cells`) and those whose
    rest centre lies within ``radius`` cells of it; each is timed by the 3D
    distance to the segment's nearest point (nearest in sheet coordinates) on the
    current sheet. Returns padded indices and times [s].
    """
    h = grid.spacing
    reach = radius * h
    low = np.floor((segment.min(axis=0) - reach) / h).astype(int)
    high = np.ceil((segment.max(axis=0) + reach) / h).astype(int)
    cols = np.arange(max(low[0], 0), min(high[0] + 1, grid.cols))
    rows = np.arange(max(low[1], 0), min(high[1] + 1, grid.rows))
    rr, cc = np.meshgrid(rows, cols, indexing="ij")
    a, b = segment
    span = b - a
    length2 = float(span @ span)

    def nearest_point(rest: np.ndarray) -> np.ndarray:
        along = np.clip((rest - a) @ span / length2, 0.0, 1.0) if length2 > 0 else 0.0
        return a + np.outer(np.broadcast_to(along, rest.shape[:1]), span)

    rest = np.stack([(cc.ravel() + 0.5) * h, (rr.ravel() + 0.5) * h], axis=-1)
    near = np.linalg.norm(rest - nearest_point(rest), axis=-1) <= reach + 1e-12 * h
    touched_rows, touched_cols = touched_cells(grid, segment)
    flat = np.union1d(rr.ravel()[near] * grid.cols + cc.ravel()[near],
                      touched_rows * grid.cols + touched_cols)
    rows_k, cols_k = np.divmod(flat, grid.cols)
    index = grid.to_padded_index(rows_k, cols_k)
    if radius <= 0.0:
        return index, np.full(index.size, float(start))
    rest_k = np.stack([(cols_k + 0.5) * h, (rows_k + 0.5) * h], axis=-1)
    centres_2d = grid.unpad(centres)
    gap = np.linalg.norm(centres_2d[rows_k, cols_k]
                         - surface_point(centres_2d, h, nearest_point(rest_k)), axis=-1)
    with np.errstate(invalid="ignore"):
        times = start + np.where(gap > 0.0, gap * slowness[index], 0.0)
    return index, times


def mask_seeds(grid: Grid, centres: np.ndarray, slowness: np.ndarray, mask: np.ndarray,
               start: float, radius: float) -> tuple[np.ndarray, np.ndarray]:
    """Exact start times near the cells of ``mask`` ``(N, M)`` bool.

    Cells within ``radius`` cells of a masked cell get ``start + |x_c - x_s| / V_c``
    (``x_s`` the nearest masked cell, 3D distance); the masked cells ``start``.
    Returns padded indices and times [s].
    """
    if not mask.any():
        return np.empty(0, np.int64), np.empty(0)
    if radius <= 0.0:
        rows, cols = np.nonzero(mask)
        return grid.to_padded_index(rows, cols), np.full(rows.size, float(start))
    distance, (near_r, near_c) = ndimage.distance_transform_edt(~mask, return_indices=True)
    rows, cols = np.nonzero(distance <= radius)
    centres_2d = grid.unpad(centres)
    gap = np.linalg.norm(centres_2d[rows, cols] - centres_2d[near_r[rows, cols],
                                                            near_c[rows, cols]], axis=-1)
    index = grid.to_padded_index(rows, cols)
    with np.errstate(invalid="ignore"):
        times = start + np.where(gap > 0.0, gap * slowness[index], 0.0)
    return index, times


def source_seeds(source: Source, grid: Grid, centres: np.ndarray, slowness: np.ndarray,
                 radius: float) -> tuple[np.ndarray, np.ndarray, Factor | None]:
    """Start cells and times of any source (padded indices, seconds), and the factor
    of a point or segment (None for a mask)."""
    if source.mask is not None:
        return (*mask_seeds(grid, centres, slowness, source.mask, source.start, radius), None)
    index, times = segment_seeds(grid, centres, slowness, source.segment, source.start, radius)
    return index, times, segment_factor(grid, slowness, source.segment, source.start)
