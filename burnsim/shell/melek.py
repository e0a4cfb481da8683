"""The Melek-style global deformation baseline (paper §4.3, Fig. 6; DESIGN.md §2).

Melek and Keyser (2003, 2006, 2007) drive an FFD lattice from the burning
process: as Liu et al. describe them, "the amount of deformation D of each
control vertex [is used] to estimate the position of all the other control
vertexes affected by it". We read that as a kinematic model and follow it:

- Each couple's total turn is the turn of our model (:mod:`burnsim.shell.deformation`)
  accumulated on the baseline's own sheet: the same ``alpha`` and ``beta``, the
  heat and pyrolysis computed on its own geometry, under flames on its own
  burning cells. The fold angle at a couple is its rest curvature times the
  lattice spacing, about a line through it parallel to X or Y (the paper's).
- Each step the lattice is rebuilt from its rest state by exact rotations
  along a chain outward from the fire's origin: first every fold line parallel
  to Y turns the couples on its far side (along X) once, then every fold line
  parallel to X (along Y) does the same on the sheet that the first pass bent.
  A turn is a rigid rotation (Rodrigues' formula) of both layers about the
  line through the fold couple's mid-point, so along each chain every length
  is kept exactly, and the turns of one chain compound onto the next.
- Nothing relaxes the result: no springs, no integrator. Rows turned by
  different amounts pull apart, and a corner, turned by folds about both X
  and Y, is stretched most: the overstretch of Fig. 6(a).
- Gravity and a table act only as a kinematic model allows: the chain's
  origin stays where it lies at rest, and where a table is set the whole
  lattice is lifted, rigidly, until no vertex is below it. Material that burns
  away takes nothing with it (no springs carry it).

What is left out of Melek and Keyser: their fluid-driven flames and their
temperature-driven bending of the FFD blocks; the fire here is ours, the
same fire for both models.

Cost: one vectorised rotation per lattice line outward from the origin (a
loop over the ``nx + ny`` fold lines, each a whole column or row at once).
"""

from __future__ import annotations

import numpy as np


def rotate(points: np.ndarray, pivot: np.ndarray, axis: np.ndarray,
           angle: np.ndarray) -> np.ndarray:
    """Rotate ``points`` (..., K, 3) about lines through ``pivot`` (K, 3) along unit
    ``axis`` (K, 3) by ``angle`` (K,) [rad] (Rodrigues' formula)."""
    r = points - pivot
    cos, sin = np.cos(angle)[:, None], np.sin(angle)[:, None]
    along = np.sum(axis * r, axis=-1, keepdims=True)
    return pivot + r * cos + np.cross(axis, r) * sin + axis * along * (1.0 - cos)


def fold_columns(lattice: np.ndarray, angles: np.ndarray, origin: int) -> np.ndarray:
    """Fold a lattice ``(2, R, C, 3)`` [m] along its column index, outward from column
    ``origin``: the fold at column ``c`` turns every column beyond it (away from the
    origin) by ``angles[:, c]`` (R, C) [rad] toward the top face. Returns a new array."""
    folded = lattice.copy()
    columns = lattice.shape[2]
    for step in (1, -1):
        c = origin + step
        while 0 <= c < columns:
            fold = c - step  # the couple whose line turns column c and beyond
            mid = 0.5 * (folded[0, :, fold] + folded[1, :, fold])
            up = folded[1, :, fold] - folded[0, :, fold]
            arm = 0.5 * (folded[0, :, c] + folded[1, :, c]) - mid
            axis = np.cross(arm, up)
            axis /= np.maximum(np.linalg.norm(axis, axis=-1, keepdims=True), 1e-300)
            beyond = slice(c, None) if step > 0 else slice(0, c + 1)
            part = np.moveaxis(folded[:, :, beyond], 2, 0)  # (beyond, 2, R, 3)
            folded[:, :, beyond] = np.moveaxis(rotate(part, mid, axis, angles[:, fold]), 0, 2)
            c += step
    return folded


def chain_lattice(rest: np.ndarray, curvature: np.ndarray, spacing: tuple[float, float],
                  origin: tuple[int, int], ground: float | None) -> np.ndarray:
    """The baseline's lattice ``(2, ny + 1, nx + 1, 3)`` [m] rebuilt from ``rest`` (same
    shape) by the folds of ``curvature`` ``(ny + 1, nx + 1, 2)`` [1/m] (see the module
    docstring); ``origin`` is the couple ``(j, i)`` the chains start from."""
    fold_x = curvature[..., 0] * spacing[0]  # fold angles about lines parallel to Y
    fold_y = curvature[..., 1] * spacing[1]
    folded = fold_columns(rest, fold_x, origin[1])
    folded = np.swapaxes(fold_columns(np.swapaxes(folded, 1, 2), fold_y.T, origin[0]), 1, 2)
    if ground is not None:
        folded[..., 2] += max(0.0, ground - float(folded[..., 2].min()))
    return folded


def source_point(source, spacing: float) -> np.ndarray:
    """Where an ignition source (:class:`burnsim.fire.ignition.Source`) lies: ``(x, y)`` [m],
    the middle of a point or segment, or the centroid of a mask's cells (size ``spacing``)."""
    if source.mask is None:
        return source.segment.mean(axis=0)
    rows, cols = np.nonzero(source.mask)
    return (np.array([cols.mean(), rows.mean()]) + 0.5) * spacing


def chain_origin(point: np.ndarray, nx: int, ny: int, side: float) -> tuple[int, int]:
    """The couple ``(j, i)`` nearest a sheet point ``(x, y)`` [m]: where the chains start."""
    i = int(np.clip(np.rint(point[0] / side * nx), 0, nx))
    j = int(np.clip(np.rint(point[1] / side * ny), 0, ny))
    return j, i
