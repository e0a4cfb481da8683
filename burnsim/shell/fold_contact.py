"""Folds within a cell or two: the mid-surface's faces and edges do not pass through each
other where they lie near each other on the sheet.

The couples' point contact (:mod:`burnsim.shell.contact`) leaves out the couples closer than
``REST_APART * d`` at rest, which the springs hold apart. The springs hold their lengths, not
the sheet's side: a free edge flapping in a strong wind can fold a cell over its neighbour
and through it, a pass between couples that keep their lengths and never come within ``d``
of a couple the point contact takes. Here the mid-surface mesh (the couples' midpoints, two
triangles a cell: :func:`burnsim.shell.geometry.mid_triangles`) keeps a gap ``g`` [m] between
its elements near each other at rest, those the point contact leaves out: each couple from
each triangle it is not a corner of, and each edge from each edge it shares no couple with
(the proximity impulses of Bridson, Fedkiw and Anderson 2002, *Robust treatment of
collisions, contact and friction for cloth animation*), where some corner of one lies within
``REST_APART * d`` of some corner of the other at rest. ``g = GAP * spacing``.

Each such pair closer than ``g`` gets, in every midsurface substep, the least speed apart of
:func:`burnsim.shell.contact.parting_speed` at the pair's closest points, along the line
between them: an impulse shared over the corners by their weights in the closest points
and their inverse masses, so momentum is kept (the weights on each side sum to one). The
pairs that may come within ``g`` in a step are found at its start: those closer than
``REACH * g`` and as much farther as ``SWEEP`` times their closest points move apart in the
step at their velocities now (the distance between two elements changes no faster than
that while the velocities hold; a part of the sheet that turns as one moves its near
elements apart only by its turn times their distance). In the substeps each is looked at
again only once it could have closed to ``g`` (:func:`part`), and the pairs due are
gathered every ``sqrt(pairs)`` substeps, so a substep looks over those due alone. Char
burnt through (less than ``LIVE_SPRING`` of a couple's material left) is left out, as the
crossings the metrics count leave it out: ash may fall through the sheet. The symplectic
scheme has the couples' point contact alone.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numba import njit
from scipy.spatial import cKDTree

from burnsim.shell.contact import REACH, REST_APART, SWEEP, parting_speed
from burnsim.shell.geometry import mesh_edges, mid_triangles
from burnsim.shell.lattice import LatticeModel

#: The gap [lattice spacings] the mesh's near elements keep. The nearest two that share no
#: couple lie 1/sqrt(2) spacing apart at rest (a cell's corner and its diagonal, two cells'
#: parallel diagonals); they come within a tenth of a spacing only where a cell shears past
#: 168 degrees or shrinks to a seventh of its size, so the gap keeps clear of the sheet's own
#: shape and still stops a fold well within the spacing.
GAP = 0.1


@dataclass
class FoldPairs:
    """The mesh's elements near each other at rest, which may fold onto each other.

    Attributes:
        faces: (F, 4) int64 a couple and the three corners of a triangle it is not a corner of.
        edges: (E, 4) int64 two edges' end couples, the edges sharing none.
        gap: the distance they keep [m].
    """

    faces: np.ndarray
    edges: np.ndarray
    gap: float

    @classmethod
    def of_lattice(cls, lattice: LatticeModel) -> FoldPairs | None:
        """The pairs of ``lattice``'s mid-surface, None without self-contact."""
        distance = lattice.physics.contact_distance
        if distance is None:
            return None
        return cls.build(mid_triangles(lattice.nx, lattice.ny),
                         lattice.rest.reshape(2, lattice.couples, 3).mean(axis=0), distance,
                         min(lattice.spacing))

    @classmethod
    def build(cls, triangles: np.ndarray, rest_mid: np.ndarray, distance: float,
              spacing: float) -> FoldPairs:
        """The pairs of ``triangles`` (T, 3) over the couples at rest ``rest_mid`` (C, 3) [m]
        that have corners closer than ``REST_APART * distance`` [m] (the point contact's
        ``d``) at rest; the gap ``GAP * spacing`` [m]."""
        near = cKDTree(rest_mid).query_pairs(REST_APART * distance, output_type="ndarray")
        faces = _pairs(near, triangles, len(rest_mid), point=True)
        edge_pairs = _pairs(near, mesh_edges(triangles), len(rest_mid), point=False)
        return cls(faces, edge_pairs, GAP * spacing)

    def within_step(self, x: np.ndarray, v: np.ndarray, live: np.ndarray,
                    dt: float) -> tuple[np.ndarray, np.ndarray]:
        """The faces and edges of live couples (``live`` (C,) bool) that may come within the
        gap in a step ``dt`` [s] from positions ``x`` (C, 3) [m] at velocities ``v`` (C, 3)
        [m/s] (module docstring)."""
        reach, sweep = REACH * self.gap, SWEEP * dt
        xt, vt = np.ascontiguousarray(x.T), np.ascontiguousarray(v.T)
        return (self.faces[_within(xt, vt, live, self.faces, True, reach, sweep)],
                self.edges[_within(xt, vt, live, self.edges, False, reach, sweep)])


def _pairs(near: np.ndarray, elements: np.ndarray, couples: int, point: bool) -> np.ndarray:
    """Rows (K, 4) of an element at one couple of each ``near`` pair (M, 2) (a point: the
    couple itself, either way round) and an element of ``elements`` (N, 2 or 3) at the
    other, the two sharing no couple, each pair once (the lower edge first), in
    lexicographic order. Each pair is found as one int64 key, so a lattice's candidates
    (36 a near pair for two edges) take 8 bytes each while they are sorted out."""
    incident = _incidence(elements, couples)
    count = len(elements)
    if point:
        near = np.concatenate([near, near[:, ::-1]])
        other = incident[near[:, 1]]
        keys = np.unique((near[:, :1] * count + other)[other >= 0])
        rows = np.concatenate([(keys // count)[:, None], elements[keys % count]], axis=1)
        shared = (rows[:, :1] == rows[:, 1:]).any(axis=1)
    else:
        one, other = incident[near[:, 0]][:, :, None], incident[near[:, 1]][:, None, :]
        valid = (one >= 0) & (other >= 0) & (one != other)
        low, high = np.minimum(one, other), np.maximum(one, other)
        keys = np.unique((low * count + high)[valid])
        rows = np.concatenate([elements[keys // count], elements[keys % count]], axis=1)
        shared = (rows[:, :2, None] == rows[:, None, 2:]).any(axis=(1, 2))
    rows = rows[~shared]
    return rows[np.lexsort(rows.T[::-1])].astype(np.int64)


def _incidence(elements: np.ndarray, couples: int) -> np.ndarray:
    """(C, D) int64 the elements at each couple, padded with -1."""
    couple = elements.ravel()
    element = np.repeat(np.arange(len(elements)), elements.shape[1])
    order = np.argsort(couple, kind="stable")
    couple, element = couple[order], element[order]
    counts = np.bincount(couple, minlength=couples)
    slot = np.arange(len(couple)) - np.repeat(np.cumsum(counts) - counts, counts)
    table = np.full((couples, max(1, counts.max())), -1, np.int64)
    table[couple, slot] = element
    return table


@njit(cache=True, error_model="numpy", inline="always")
def _dot(ax, ay, az, bx, by, bz):
    return ax * bx + ay * by + az * bz


@njit(cache=True, error_model="numpy", inline="always")
def _on_triangle(x, p, a, b, c):
    """The weights of the corners ``a``, ``b``, ``c`` in the triangle's point closest to
    ``p``, columns of ``x`` (3, N) [m] (Ericson 2005, *Real-Time Collision Detection*,
    5.1.5)."""
    abx, aby, abz = x[0, b] - x[0, a], x[1, b] - x[1, a], x[2, b] - x[2, a]
    acx, acy, acz = x[0, c] - x[0, a], x[1, c] - x[1, a], x[2, c] - x[2, a]
    apx, apy, apz = x[0, p] - x[0, a], x[1, p] - x[1, a], x[2, p] - x[2, a]
    d1 = _dot(abx, aby, abz, apx, apy, apz)
    d2 = _dot(acx, acy, acz, apx, apy, apz)
    if d1 <= 0.0 and d2 <= 0.0:
        return 1.0, 0.0, 0.0
    bpx, bpy, bpz = x[0, p] - x[0, b], x[1, p] - x[1, b], x[2, p] - x[2, b]
    d3 = _dot(abx, aby, abz, bpx, bpy, bpz)
    d4 = _dot(acx, acy, acz, bpx, bpy, bpz)
    if d3 >= 0.0 and d4 <= d3:
        return 0.0, 1.0, 0.0
    vc = d1 * d4 - d3 * d2
    if vc <= 0.0 and d1 >= 0.0 and d3 <= 0.0:
        t = d1 / (d1 - d3)
        return 1.0 - t, t, 0.0
    cpx, cpy, cpz = x[0, p] - x[0, c], x[1, p] - x[1, c], x[2, p] - x[2, c]
    d5 = _dot(abx, aby, abz, cpx, cpy, cpz)
    d6 = _dot(acx, acy, acz, cpx, cpy, cpz)
    if d6 >= 0.0 and d5 <= d6:
        return 0.0, 0.0, 1.0
    vb = d5 * d2 - d1 * d6
    if vb <= 0.0 and d2 >= 0.0 and d6 <= 0.0:
        t = d2 / (d2 - d6)
        return 1.0 - t, 0.0, t
    va = d3 * d6 - d5 * d4
    if va <= 0.0 and d4 - d3 >= 0.0 and d5 - d6 >= 0.0:
        t = (d4 - d3) / ((d4 - d3) + (d5 - d6))
        return 0.0, 1.0 - t, t
    total = va + vb + vc
    if total <= 0.0:  # a triangle with no area: its first corner
        return 1.0, 0.0, 0.0
    return va / total, vb / total, vc / total


@njit(cache=True, error_model="numpy", inline="always")
def _between_segments(x, p1, q1, p2, q2):
    """The parameters ``(s, t)`` in [0, 1] of the closest points ``p1 + s (q1 - p1)`` and
    ``p2 + t (q2 - p2)`` of two segments between columns of ``x`` (3, N) [m] (Ericson
    2005, 5.1.9); ``s = 0`` where they are parallel."""
    d1x, d1y, d1z = x[0, q1] - x[0, p1], x[1, q1] - x[1, p1], x[2, q1] - x[2, p1]
    d2x, d2y, d2z = x[0, q2] - x[0, p2], x[1, q2] - x[1, p2], x[2, q2] - x[2, p2]
    rx, ry, rz = x[0, p1] - x[0, p2], x[1, p1] - x[1, p2], x[2, p1] - x[2, p2]
    a, e = _dot(d1x, d1y, d1z, d1x, d1y, d1z), _dot(d2x, d2y, d2z, d2x, d2y, d2z)
    f, c = _dot(d2x, d2y, d2z, rx, ry, rz), _dot(d1x, d1y, d1z, rx, ry, rz)
    if a <= 0.0 or e <= 0.0:  # an edge of no length: its one point
        s = 0.0 if a <= 0.0 else min(max(-c / a, 0.0), 1.0)
        t = 0.0 if e <= 0.0 else min(max((f + _dot(d1x, d1y, d1z, d2x, d2y, d2z) * s) / e,
                                         0.0), 1.0)
        return s, t
    b = _dot(d1x, d1y, d1z, d2x, d2y, d2z)
    denominator = a * e - b * b
    s = min(max((b * f - c * e) / denominator, 0.0), 1.0) if denominator > 0.0 else 0.0
    t = (b * s + f) / e
    if t < 0.0:
        return min(max(-c / a, 0.0), 1.0), 0.0
    if t > 1.0:
        return min(max((b - c) / a, 0.0), 1.0), 1.0
    return s, t


@njit(cache=True, error_model="numpy", inline="always")
def _weights(x, row, face):
    """The weights of a pair's corners ``row`` (4,) in the line between its closest points,
    from the first element's to the second's (a couple minus its triangle's point where
    ``face``, else the second edge's point minus the first's), at positions ``x`` (3, N)
    [m]."""
    if face:
        u, v, w = _on_triangle(x, row[0], row[1], row[2], row[3])
        return 1.0, -u, -v, -w
    s, t = _between_segments(x, row[0], row[1], row[2], row[3])
    return s - 1.0, -s, 1.0 - t, t


@njit(cache=True, error_model="numpy", inline="always")
def _time_to_close(distance, speed, acceleration):
    """The least time [s] in which a pair ``distance`` [m] apart closes it at ``SWEEP``
    times its ``speed`` [m/s] and ``acceleration`` [m/s^2] now: the root of
    ``SWEEP (speed t + acceleration t^2 / 2) = distance``."""
    fast, pushed = SWEEP * speed, SWEEP * acceleration
    root = fast + math.sqrt(fast * fast + 2.0 * pushed * distance)
    return 2.0 * distance / root if root > 0.0 else np.inf


def fresh_memory(count: int) -> np.ndarray:
    """What :func:`part` keeps of ``count`` pairs over a step, none looked at yet: (K, 5)
    float64, the time each is due [s] (0: at once), when it was last looked at [s] (-1:
    never) and its closest points' velocity apart then (3) [m/s]."""
    memory = np.zeros((count, 5))
    memory[:, 1] = -1.0
    return memory


@njit(cache=True, error_model="numpy")
def due_by(memory, horizon, due):
    """Into ``due`` (K,): the indices of the pairs whose time due in ``memory`` (K, 5)
    (:func:`fresh_memory`) comes by ``horizon`` [s], first; returns how many. Only these
    can need a look before then."""
    count = 0
    for p in range(memory.shape[0]):
        if memory[p, 0] <= horizon:
            due[count] = p
            count += 1
    return count


@njit(cache=True, error_model="numpy")
def part(x, v, force, inverse_mass, pairs, face, gap, restitution, rate, memory, now, due):
    """One Gauss-Seidel pass over the ``pairs`` (K, 4) (faces where ``face``, else edges)
    of the indices ``due`` (:func:`due_by`), in place on the velocities ``v`` (3, N) [m/s]
    at positions ``x`` (3, N) [m], inverse masses (N,) [1/kg], at ``now`` [s] into the
    step: each pair closer than ``gap`` [m] gets at least the speed apart
    :func:`burnsim.shell.contact.parting_speed` (``restitution`` [1], ``rate`` [1/s]).

    A pair farther apart is due again once it could have closed to the gap at ``SWEEP``
    times its closest points' speed apart now and their acceleration apart: the mean since
    it was last looked at, or at its first look in the step the forces' now (``force`` (3,
    N) [N]). A mean, not the forces now: a stiff sheet's highest modes ring at kHz with
    accelerations a hundred times their mean over a few of their periods, and move its
    elements by microns. ``memory`` (K, 5) (:func:`fresh_memory`) keeps it."""
    for p in due:
        if memory[p, 0] > now:
            continue
        row = pairs[p]
        weight = _weights(x, row, face)
        gx = gy = gz = mx = my = mz = ax = ay = az = mass = 0.0
        for k in range(4):
            i, w = row[k], weight[k]
            gx, gy, gz = gx + w * x[0, i], gy + w * x[1, i], gz + w * x[2, i]
            mx, my, mz = mx + w * v[0, i], my + w * v[1, i], mz + w * v[2, i]
            w *= inverse_mass[i]
            ax, ay, az = ax + w * force[0, i], ay + w * force[1, i], az + w * force[2, i]
            mass += w * weight[k]
        length = math.sqrt(gx * gx + gy * gy + gz * gz)
        if memory[p, 1] >= 0.0:
            since = now - memory[p, 1]
            ax, ay, az = ((mx - memory[p, 2]) / since, (my - memory[p, 3]) / since,
                          (mz - memory[p, 4]) / since)
        memory[p, 1], memory[p, 2], memory[p, 3], memory[p, 4] = now, mx, my, mz
        if length >= gap:
            memory[p, 0] = now + _time_to_close(
                length - gap, math.sqrt(mx * mx + my * my + mz * mz),
                math.sqrt(ax * ax + ay * ay + az * az))
            continue
        if length == 0.0 or mass == 0.0:
            continue
        nx, ny, nz = gx / length, gy / length, gz / length
        parting = nx * mx + ny * my + nz * mz
        wanted = parting_speed(parting, length, gap, restitution, rate)
        if parting >= wanted:
            continue
        impulse = (wanted - parting) / mass
        for k in range(4):
            kick = weight[k] * inverse_mass[row[k]] * impulse
            v[0, row[k]] += kick * nx
            v[1, row[k]] += kick * ny
            v[2, row[k]] += kick * nz


@njit(cache=True, error_model="numpy")
def _within(x, v, live, pairs, face, reach, sweep):
    """Which ``pairs`` (K, 4) (faces where ``face``, else edges) of ``live`` (N,) couples
    alone are closer than ``reach`` [m] plus ``sweep`` [s] times the speed of their closest
    points apart, at positions ``x`` (3, N) [m] and velocities ``v`` (3, N) [m/s]."""
    keep = np.zeros(pairs.shape[0], np.bool_)
    for p in range(pairs.shape[0]):
        row = pairs[p]
        if not (live[row[0]] and live[row[1]] and live[row[2]] and live[row[3]]):
            continue
        weight = _weights(x, row, face)
        gx = gy = gz = mx = my = mz = 0.0
        for k in range(4):
            i, w = row[k], weight[k]
            gx, gy, gz = gx + w * x[0, i], gy + w * x[1, i], gz + w * x[2, i]
            mx, my, mz = mx + w * v[0, i], my + w * v[1, i], mz + w * v[2, i]
        limit = reach + sweep * math.sqrt(mx * mx + my * my + mz * mz)
        keep[p] = gx * gx + gy * gy + gz * gz < limit * limit
    return keep
