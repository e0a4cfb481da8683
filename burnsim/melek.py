"""The Melek-style global deformation baseline (paper §4.3, Fig. 6; DESIGN.md §2).

How we read the paper: Melek & Keyser use the deformation ``D`` of a control
vertex "to estimate the position of all the other control vertexes affected
by it". We take *affected* as everything on the far side of the vertex's
rotation line: for a couple ``(i, j)`` whose line runs along Y, every couple
with ``i' > i`` turns rigidly by ``D`` about that line toward the hotter face,
and every couple with ``i' < i`` turns the mirrored way (so both sides fold
toward the same face, like ours); along X likewise in ``j``. The turns of all
couples are composed (to first order: their displacements add up, each
computed from the same current positions, so no order among the couples is
picked), and nothing relaxes the result: no springs, no gravity, no
integrator. A far corner is turned by every line between it and the fire,
about X and Y, which is what overstretches the corners (Fig. 6(a)).

Cost: couples-with-D x vertices per step (dense arrays, no loop over vertices).
"""

from __future__ import annotations

import numpy as np


def far_side_displacements(lattice: np.ndarray, rotation: np.ndarray,
                           along_y: np.ndarray) -> np.ndarray:
    """Summed rigid-turn displacements ``(2, ny + 1, nx + 1, 3)`` [m] of every couple's D.

    ``lattice`` (2, ny + 1, nx + 1, 3) [m]; ``rotation`` (ny + 1, nx + 1) [rad];
    ``along_y`` (ny + 1, nx + 1) bool, the line direction per couple.
    """
    _, rows, cols, _ = lattice.shape
    mid = 0.5 * (lattice[0] + lattice[1])
    up = lattice[1] - lattice[0]
    up /= np.maximum(np.linalg.norm(up, axis=-1, keepdims=True), 1e-300)
    j, i = np.nonzero(rotation)
    total = np.zeros_like(lattice)
    if j.size == 0:
        return total
    jj, ii = np.mgrid[0:rows, 0:cols]
    points = lattice.reshape(2, 1, rows * cols, 3)
    centre = mid[j, i][None, :, None, :]
    normal = up[j, i]
    line_y = along_y[j, i]
    # Side of each couple relative to each line: +1 beyond, -1 before, 0 on it.
    offset = np.where(line_y[:, None], ii.ravel()[None, :] - i[:, None],
                      jj.ravel()[None, :] - j[:, None])
    side = np.sign(offset)[None, :, :, None]
    # The line is parallel to X or Y (the paper's); the side in +x (+y) turns about
    # arm x normal toward the face, the other side the mirrored way.
    arm = np.where(line_y[:, None], np.array([1.0, 0.0, 0.0]), np.array([0.0, 1.0, 0.0]))
    axis = np.cross(arm, normal)
    axis /= np.maximum(np.linalg.norm(axis, axis=-1, keepdims=True), 1e-300)
    angle = (rotation[j, i][None, :, None, None]) * side
    k = axis[None, :, None, :]
    r = points - centre
    turned = (r * np.cos(angle) + np.cross(k, r) * np.sin(angle)
              + k * np.sum(k * r, axis=-1, keepdims=True) * (1 - np.cos(angle)))
    total = np.sum(turned - r, axis=1)
    return total.reshape(lattice.shape)
