"""Deformation per couple (eqs. 4-6) and the crumple force (eqs. 7-8).

Per couple ``(i, j)``, top vertex ``t`` and bottom vertex ``b``:

    D = alpha (dT_t - dT_b) + beta (dP_t - dP_b)           (eqs. 4-6)  [rad per step]

``D`` turns the two adjacent couples on either side of a line through the
couple by ``D``, toward the face that received more (the hotter face
shrinks, so the sheet curls toward it). The line is parallel to X or Y,
whichever is closer to the local fire front (the front runs across the
larger gradient of the burnt share of the areas). A rotated vertex ``A``
moves to ``B``; eqs. (7)-(8) turn that into the constant crumple force
``F = m a``, ``|AB| = a dt^2 / 2``, which carries a vertex from rest at ``A``
to ``B`` in one step. We apply exactly that displacement (what the force
does over the step from rest) and not the velocity ``a dt`` it would leave
behind: that velocity would keep turning the couple after the heat stops and
pumps energy into the sheet without bound (measured: sheets flew off). The
couple on the line takes the opposite displacement, mass-weighted, so the
crumple is internal: it bends the sheet and does not move its centre of
mass (the paper is silent on this).
"""

from __future__ import annotations

import numpy as np

#: Largest rotation rate [rad/s]; a couple never turns faster.
MAX_ROTATION_RATE = 3.0


def couple_deformation(heat: np.ndarray, pyrolysis: np.ndarray, alpha: float,
                       beta: float, dt: float) -> np.ndarray:
    """Eqs. (4)-(6): ``D`` (C,) [rad] from per-vertex heat and pyrolysis (2 C,) of a step.

    Vertices are ordered bottom layer then top layer; ``D > 0`` bends toward the
    top. Clipped to ``+-MAX_ROTATION_RATE * dt``.
    """
    heat_top_minus_bottom = heat.reshape(2, -1)[1] - heat.reshape(2, -1)[0]
    pyro_top_minus_bottom = pyrolysis.reshape(2, -1)[1] - pyrolysis.reshape(2, -1)[0]
    rotation = alpha * heat_top_minus_bottom + beta * pyro_top_minus_bottom
    return np.clip(rotation, -MAX_ROTATION_RATE * dt, MAX_ROTATION_RATE * dt)


def axis_along_y(burnt_share: np.ndarray) -> np.ndarray:
    """True where the rotation line is parallel to Y: ``(ny + 1, nx + 1)`` bool.

    ``burnt_share`` (ny + 1, nx + 1) is the ignited share of each couple's area;
    the front runs along Y where it changes faster along X.
    """
    if min(burnt_share.shape) < 2:
        return np.ones(burnt_share.shape, bool)
    along_y, along_x = np.gradient(burnt_share)
    return np.abs(along_x) >= np.abs(along_y)


_DIRECTIONS = ((0, -1), (0, 1), (-1, 0), (1, 0))  # (dj, di): neighbours across the line


def crumple_displacements(lattice: np.ndarray, rotation: np.ndarray, along_y: np.ndarray,
                          mass: np.ndarray) -> np.ndarray:
    """Displacements ``B - A`` ``(2, ny + 1, nx + 1, 3)`` [m] of eqs. (7)-(8).

    ``lattice`` (2, ny + 1, nx + 1, 3) [m] current positions; ``rotation`` D
    (ny + 1, nx + 1) [rad] of this step; ``along_y`` the line direction per
    couple; ``mass`` (2, ny + 1, nx + 1) [kg]. ``sum(m * displacement) = 0``
    unless a couple's reaction had to be capped (see below).
    """
    _, rows, cols, _ = lattice.shape
    mid = 0.5 * (lattice[0] + lattice[1])
    up = lattice[1] - lattice[0]
    up /= np.maximum(np.linalg.norm(up, axis=-1, keepdims=True), 1e-300)
    momentum = np.zeros_like(lattice)
    flat = momentum.reshape(2, rows * cols, 3)
    reaction = np.zeros((2, rows * cols, 3))
    largest = np.zeros((2, rows * cols))
    for dj, di in _DIRECTIONS:
        across = along_y if di != 0 else ~along_y
        use = across & (rotation != 0.0)
        if dj:
            use[0 if dj < 0 else rows - 1, :] = False
        if di:
            use[:, 0 if di < 0 else cols - 1] = False
        j, i = np.nonzero(use)
        if j.size == 0:
            continue
        centre = mid[j, i]
        arm = mid[j + dj, i + di] - centre
        axis = np.cross(arm, up[j, i])
        axis /= np.maximum(np.linalg.norm(axis, axis=-1, keepdims=True), 1e-300)
        angle = rotation[j, i][:, None]
        for layer in (0, 1):
            r = lattice[layer, j + dj, i + di] - centre
            turned = (r * np.cos(angle) + np.cross(axis, r) * np.sin(angle)
                      + axis * np.sum(axis * r, axis=-1, keepdims=True) * (1 - np.cos(angle)))
            push = mass[layer, j + dj, i + di][:, None] * (turned - r)
            np.add.at(flat[layer], (j + dj) * cols + i + di, push)
            np.add.at(reaction[layer], j * cols + i, -push)
            np.add.at(largest[layer], j * cols + i, np.linalg.norm(turned - r, axis=-1))
    moved = momentum / mass[..., None]
    back = reaction.reshape(lattice.shape) / mass[..., None]
    # A light (burnt) couple on the line would be thrown by its heavy neighbours'
    # reaction: it moves at most as far as the neighbours it turns, together.
    size = np.linalg.norm(back, axis=-1, keepdims=True)
    cap = largest.reshape(lattice.shape[:3])[..., None]
    return moved + back * np.minimum(1.0, cap / np.maximum(size, 1e-300))
