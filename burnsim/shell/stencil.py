"""The springs' forces as a stencil: the layout the symplectic substeps use.

A lattice's springs join vertices a fixed index offset apart (a structural spring
along x joins ``v`` and ``v + 1``, one across the faces ``v`` and ``v + (nx + 1)(ny +
1)``), so grouped by that offset ``o`` a group's springs are ``(v, v + o)`` for runs
of ``v``. With positions stored by coordinate, (3, V), a pass over a group reads two
contiguous runs and writes two: the compiler turns it into vector instructions (four
springs at once with AVX2), where a loop over a list of springs gathers and scatters
one spring at a time. Every group spans all ``V - o`` starts; a start with no spring
is a slot of zero stiffness (unit rest length), which adds no force.

The forces are Hooke's springs of :func:`burnsim.shell.forces.add_spring_forces` (eq.
10's ``F_spring = k (l - l0) e``), to round-off.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numba import njit


@dataclass(frozen=True)
class SpringStencil:
    """Springs (S of them) grouped by the offset between their vertex indices.

    Attributes:
        offsets: (G,) int64, each group's offset ``b - a`` (``a < b``).
        group: (S,) int64, the group of each spring.
        start: (S,) int64, its lower vertex index ``a``.
        vertices: V, the vertex count.
    """

    offsets: np.ndarray
    group: np.ndarray
    start: np.ndarray
    vertices: int

    def slots(self, values: np.ndarray, empty: float) -> np.ndarray:
        """Per-spring ``values`` (S,) laid out as the groups' slots (G, V) float64, ``empty``
        in the slots with no spring."""
        laid = np.full((len(self.offsets), self.vertices), empty)
        laid[self.group, self.start] = values
        return laid


def spring_stencil(springs: np.ndarray, vertices: int) -> SpringStencil:
    """The stencil of ``springs`` (S, 2) int64 among ``vertices`` vertices. Springs that
    share their lower vertex and their offset (none in a lattice) go to separate groups
    of that offset, so no slot holds two."""
    low, high = springs.min(axis=1), springs.max(axis=1)
    offset = high - low
    key = offset * vertices + low
    order = np.argsort(key, kind="stable")
    ranked = key[order]
    first = np.flatnonzero(np.r_[True, ranked[1:] != ranked[:-1]])
    rank = np.empty(len(springs), np.int64)
    rank[order] = np.arange(len(springs)) - np.repeat(first, np.diff(np.r_[first, len(order)]))
    pairs, group = np.unique(np.stack([offset, rank], axis=1), axis=0, return_inverse=True)
    return SpringStencil(offsets=pairs[:, 0].astype(np.int64),
                         group=group.ravel().astype(np.int64), start=low.astype(np.int64),
                         vertices=int(vertices))


@njit(cache=True, error_model="numpy", fastmath=True)
def add_stencil_forces(x, offsets, stiffness, rest_length, force, pull):
    """Add the springs' forces to ``force`` (3, V) [N] in place, from positions ``x`` (3, V)
    [m] and the groups' slots of ``stiffness`` [N/m] and ``rest_length`` [m] (G, V);
    ``pull`` (3, V) is scratch. A compiled pass over each group's contiguous runs."""
    count = x.shape[1]
    for g in range(offsets.shape[0]):
        o = offsets[g]
        n = count - o
        for v in range(n):  # the springs' first ends take their pull at once
            dx = x[0, v + o] - x[0, v]
            dy = x[1, v + o] - x[1, v]
            dz = x[2, v + o] - x[2, v]
            length = math.sqrt(dx * dx + dy * dy + dz * dz)
            tension = stiffness[g, v] * (1.0 - rest_length[g, v] / max(length, 1e-300))
            pull_x, pull_y, pull_z = tension * dx, tension * dy, tension * dz
            pull[0, v], pull[1, v], pull[2, v] = pull_x, pull_y, pull_z
            force[0, v] += pull_x
            force[1, v] += pull_y
            force[2, v] += pull_z
        for v in range(n):  # the second ends, o further on, in a loop of their own
            force[0, v + o] -= pull[0, v]
            force[1, v + o] -= pull[1, v]
            force[2, v + o] -= pull[2, v]
