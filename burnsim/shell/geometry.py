"""The mid-surface: its normals, as a triangle mesh, and where it passes through itself.

A sheet must never pass through itself: a draping cloth can fold onto itself, and a
curling flap can roll into its own sheet. The mid-surface of the lattice (the couples'
midpoints) is split into two triangles per lattice cell; it passes through itself where
an edge of the mesh crosses a triangle that shares no vertex with it (two triangles
that cut each other always have such an edge). The crossing is Moller and Trumbore's
segment-triangle test, vectorised over every pair.
"""

from __future__ import annotations

import numpy as np


def _live_tangent(mid: np.ndarray, live: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The tangent along the columns of ``mid`` (R, C, 3) [m] by differences over the
    ``live`` (R, C) neighbours only: central where both are, one-sided where one is, and
    whether any is (R, C) bool. Spans are left undivided: a tangent's length does not turn
    a normal."""
    ahead, behind = np.zeros_like(live), np.zeros_like(live)
    ahead[:, :-1], behind[:, 1:] = live[:, 1:], live[:, :-1]
    following, preceding = mid.copy(), mid.copy()
    following[:, :-1], preceding[:, 1:] = mid[:, 1:], mid[:, :-1]
    tangent = (np.where(ahead[..., None], following, mid)
               - np.where(behind[..., None], preceding, mid))
    return tangent, ahead | behind


def sheet_normals(mid: np.ndarray, live: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Unit normals (R, C, 3) of the mid-surface through the couples' midpoints ``mid``
    (R, C, 3) [m], ``d/dx x d/dy`` by differences over the couples with material ``live``
    (R, C) bool: central inside the sheet, one-sided at its edges and on the rim of a burnt
    hole (the ash beyond is not sheet), and where each is defined (R, C) bool: a couple
    with no live neighbour along x or along y has none."""
    along_x, has_x = _live_tangent(mid, live)
    along_y, has_y = _live_tangent(mid.transpose(1, 0, 2), live.T)
    normal = np.cross(along_x, along_y.transpose(1, 0, 2))
    size = np.linalg.norm(normal, axis=-1, keepdims=True)
    return normal / np.maximum(size, 1e-300), has_x & has_y.T & (size[..., 0] > 0)


def mid_triangles(nx: int, ny: int) -> np.ndarray:
    """Triangles (2 nx ny, 3) int64 of the ``(ny + 1, nx + 1)`` grid of couples."""
    index = np.arange((nx + 1) * (ny + 1)).reshape(ny + 1, nx + 1)
    a, b = index[:-1, :-1].ravel(), index[:-1, 1:].ravel()
    c, d = index[1:, :-1].ravel(), index[1:, 1:].ravel()
    return np.concatenate([np.stack([a, b, d], 1), np.stack([a, d, c], 1)])


def mesh_edges(triangles: np.ndarray) -> np.ndarray:
    """The distinct edges (E, 2) int64 of ``triangles``."""
    edges = np.sort(np.concatenate([triangles[:, [0, 1]], triangles[:, [1, 2]],
                                    triangles[:, [2, 0]]]), axis=1)
    return np.unique(edges, axis=0)


def crossings(points: np.ndarray, triangles: np.ndarray, edges: np.ndarray,
              chunk: int = 256) -> np.ndarray:
    """Pairs (K, 2) of (edge, triangle) indices where an edge of the mesh crosses a
    triangle that shares no vertex with it; ``points`` (P, 3) [m]."""
    corner = points[triangles]                      # (T, 3, 3)
    side1, side2 = corner[:, 1] - corner[:, 0], corner[:, 2] - corner[:, 0]
    low, high = corner.min(axis=1), corner.max(axis=1)
    found = []
    for first in range(0, len(edges), chunk):
        pair = edges[first:first + chunk]
        start, end = points[pair[:, 0]], points[pair[:, 1]]
        # bounding boxes first: an edge can only cross a triangle whose box it meets
        near = ((np.minimum(start, end)[:, None, :] <= high[None])
                & (np.maximum(start, end)[:, None, :] >= low[None])).all(axis=2)
        e, t = np.nonzero(near)
        apart = ~(pair[e][:, :, None] == triangles[t][:, None, :]).any(axis=(1, 2))
        e, t = e[apart], t[apart]
        if e.size == 0:
            continue
        direction = end[e] - start[e]
        normal_part = np.cross(direction, side2[t])
        determinant = np.einsum("ij,ij->i", side1[t], normal_part)
        ok = np.abs(determinant) > 1e-18
        inverse = np.where(ok, 1.0 / np.where(ok, determinant, 1.0), 0.0)
        offset = start[e] - corner[t, 0]
        u = np.einsum("ij,ij->i", offset, normal_part) * inverse
        q = np.cross(offset, side1[t])
        v = np.einsum("ij,ij->i", direction, q) * inverse
        s = np.einsum("ij,ij->i", side2[t], q) * inverse
        hit = ok & (u >= 0) & (v >= 0) & (u + v <= 1) & (s >= 0) & (s <= 1)
        found.append(np.stack([e[hit] + first, t[hit]], axis=1))
    return np.concatenate(found) if found else np.zeros((0, 2), np.int64)
