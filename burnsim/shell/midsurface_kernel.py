"""The mid-surface's compiled substeps (:mod:`burnsim.shell.midsurface`), laid out as stencils.

The mid-surface's springs, bending triples and twist cells all join couples a fixed index
offset apart on the ``columns x rows`` grid of couples: a spring along x joins ``c`` and
``c + 1``, one along y ``c`` and ``c + columns``, the diagonals ``c + columns + 1`` and
``c + columns - 1``; a triple along x is ``(c, c + 1, c + 2)``, one along y ``(c, c +
columns, c + 2 columns)``; a twist cell's corners are ``c, c + 1, c + columns, c + columns +
1``. Grouped by offset, with the couples' positions stored by coordinate (3, N), each group
is a pass over contiguous runs, which the compiler turns into vector instructions, where a
loop over lists of springs gathers and scatters one at a time
(:mod:`burnsim.shell.stencil` does the same for the two-face lattice). Each group's slots
span every start ``c``; a slot with no spring, triple or cell has zero stiffness (and unit
rest length) and adds no force. The few triples through a clamped border's fixed anchors
(indices ``C + g``) stay a list.

The forces are those of :func:`burnsim.shell.midsurface.bending_energy` and the stretch
springs' ``k (l - l0)^2 / 2``, to round-off (``tests/test_midsurface.py`` checks them against
finite differences of that energy).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numba import njit

from burnsim.shell.contact import parting_speed
from burnsim.shell.fold_contact import due_by, part
from burnsim.shell.forces import add_midsurface_wind
from burnsim.shell.ground import friction
from burnsim.shell.stencil import spring_stencil


@dataclass(frozen=True)
class MidSurfaceStencil:
    """Where each of a mid-surface's springs, triples and cells sits among the slots.

    Attributes:
        couples: C, the couples (the grid's ``columns`` x rows).
        columns: couples along x.
        spring_offsets: (Gs,) int64, each spring group's index offset.
        spring_group, spring_start: (E,) int64, each spring's group and lower couple.
        triple_offsets: (Gt,) int64, each triple group's offset (``b - a = c - b``).
        grid_triples: (Tg,) int64, the triples between couples (their index among all).
        triple_group, triple_start: (Tg,) int64, their group and first couple ``a``.
        anchored: (A,) int64, the triples through a fixed anchor (their index among all).
        cell_start: (Q,) int64, each twist cell's first corner.
    """

    couples: int
    columns: int
    spring_offsets: np.ndarray
    spring_group: np.ndarray
    spring_start: np.ndarray
    triple_offsets: np.ndarray
    grid_triples: np.ndarray
    triple_group: np.ndarray
    triple_start: np.ndarray
    anchored: np.ndarray
    cell_start: np.ndarray

    @classmethod
    def build(cls, springs: np.ndarray, triples: np.ndarray, cells: np.ndarray,
              couples: int, columns: int) -> MidSurfaceStencil:
        """The slots of springs (E, 2), triples (T, 3) and cells (Q, 4) int64 (as a
        :class:`burnsim.shell.midsurface.MidSurface` holds them) on a grid of ``couples``
        couples, ``columns`` along x."""
        on_grid = triples[:, 0] < couples
        grid = np.flatnonzero(on_grid)
        first, middle, last = triples[grid].T
        if not np.array_equal(middle - first, last - middle):
            raise ValueError("a triple's couples are not evenly spaced")
        corner = cells[:, :1] + np.array([0, 1, columns, columns + 1])
        if not np.array_equal(cells, corner):
            raise ValueError("a twist cell's corners are not a grid cell's")
        spring_layout = spring_stencil(springs, couples)
        triple_layout = spring_stencil(np.stack([first, middle], axis=1), couples)
        return cls(couples=int(couples), columns=int(columns),
                   spring_offsets=spring_layout.offsets, spring_group=spring_layout.group,
                   spring_start=spring_layout.start,
                   triple_offsets=triple_layout.offsets, grid_triples=grid,
                   triple_group=triple_layout.group, triple_start=triple_layout.start,
                   anchored=np.flatnonzero(~on_grid), cell_start=cells[:, 0].astype(np.int64))

    def lay_out(self, triples: np.ndarray, stiffness: np.ndarray, rest: np.ndarray,
                slack: np.ndarray, triple_stiffness: np.ndarray, twist_stiffness: np.ndarray,
                targets: np.ndarray) -> tuple:
        """The substeps' forces as slots: the springs' ``stiffness`` (E,) [N/m], ``rest``
        (E,) [m] and ``slack`` (E,) bool, the triples' (T, 3) ``triple_stiffness`` (T,)
        [N/m] and ``targets`` (T, 3) [m], and the cells' ``twist_stiffness`` (Q,) [N/m]
        (each as :func:`burnsim.shell.midsurface.bending_energy` takes them)."""
        couples = self.couples
        groups = len(self.spring_offsets)
        spring_k = np.zeros((groups, couples))
        spring_rest = np.ones((groups, couples))
        spring_slack = np.zeros((groups, couples))
        spring_k[self.spring_group, self.spring_start] = stiffness
        spring_rest[self.spring_group, self.spring_start] = rest
        spring_slack[self.spring_group, self.spring_start] = slack
        triple_k = np.zeros((len(self.triple_offsets), couples))
        triple_target = np.zeros((len(self.triple_offsets), 3, couples))
        grid = self.grid_triples
        triple_k[self.triple_group, self.triple_start] = triple_stiffness[grid]
        triple_target[self.triple_group, :, self.triple_start] = targets[grid]
        twist_k = np.zeros(couples)
        twist_k[self.cell_start] = twist_stiffness
        return (self.spring_offsets, spring_k, spring_rest, spring_slack,
                self.triple_offsets, triple_k, triple_target, self.columns, twist_k,
                np.ascontiguousarray(triples[self.anchored]),
                np.ascontiguousarray(triple_stiffness[self.anchored]),
                np.ascontiguousarray(targets[self.anchored]))


@njit(cache=True, error_model="numpy")
def _add_springs(x, offsets, stiffness, rest, slack, force, scratch):
    """The stretch springs' ``k (1 - l0 / l) (x_b - x_a)`` on their ends, into ``force``
    (3, N) [N] from positions ``x`` (3, N) [m]; a ``slack`` one pulls only. (Each pass
    indexes views shifted by the offset, so the compiler knows every index is in range and
    vectorises it.)"""
    couples = stiffness.shape[1]
    for g in range(offsets.shape[0]):
        o = offsets[g]
        n = couples - o
        k, length0, pull_only = stiffness[g], rest[g], slack[g]
        x0, y0, z0 = x[0], x[1], x[2]
        x1, y1, z1 = x[0, o:], x[1, o:], x[2, o:]
        px, py, pz = scratch[0], scratch[1], scratch[2]
        for c in range(n):
            dx = x1[c] - x0[c]
            dy = y1[c] - y0[c]
            dz = z1[c] - z0[c]
            length = math.sqrt(dx * dx + dy * dy + dz * dz)
            tension = k[c] * (1.0 - length0[c] / max(length, 1e-300))
            tension = 0.0 if (pull_only[c] > 0.0 and length < length0[c]) else tension
            px[c] = tension * dx
            py[c] = tension * dy
            pz[c] = tension * dz
        for axis in range(3):
            pull, first, second = scratch[axis], force[axis], force[axis, o:]
            for c in range(n):
                first[c] += pull[c]
            for c in range(n):
                second[c] -= pull[c]


@njit(cache=True, error_model="numpy")
def _add_bending(x, offsets, stiffness, targets, columns, twist_stiffness, anchored,
                 anchored_stiffness, anchored_targets, force, scratch):
    """Bending ``-k_b (x_a - 2 x_b + x_c - target)`` on each triple's ends (twice, and
    opposite, on its middle) and twist ``-k_t (x_00 - x_10 - x_01 + x_11)`` on each cell's
    corners (alternating), into ``force`` (3, N) [N] from positions ``x`` (3, N) [m]."""
    couples = stiffness.shape[1]
    for g in range(offsets.shape[0]):
        o = offsets[g]
        n = max(couples - 2 * o, 0)
        k = stiffness[g]
        for axis in range(3):
            p, second, d, target = x[axis], x[axis, 2 * o:], scratch[axis], targets[g, axis]
            middle = x[axis, o:]
            for c in range(n):
                d[c] = k[c] * (p[c] - 2.0 * middle[c] + second[c] - target[c])
            f0, f1, f2 = force[axis], force[axis, o:], force[axis, 2 * o:]
            for c in range(n):
                f0[c] -= d[c]
            for c in range(n):
                f1[c] += 2.0 * d[c]
            for c in range(n):
                f2[c] -= d[c]
    span = columns + 1
    cells = max(couples - span, 0)
    for axis in range(3):
        p, d = x[axis], scratch[axis]
        p10, p01, p11 = x[axis, 1:], x[axis, columns:], x[axis, span:]
        for c in range(cells):
            d[c] = twist_stiffness[c] * (p[c] - p10[c] - p01[c] + p11[c])
        f00, f10, f01, f11 = force[axis], force[axis, 1:], force[axis, columns:], force[
            axis, span:]
        for c in range(cells):
            f00[c] -= d[c]
        for c in range(cells):
            f10[c] += d[c]
        for c in range(cells):
            f01[c] += d[c]
        for c in range(cells):
            f11[c] -= d[c]
    for t in range(anchored.shape[0]):
        a, b, c = anchored[t, 0], anchored[t, 1], anchored[t, 2]
        for axis in range(3):
            d = anchored_stiffness[t] * (x[axis, a] - 2.0 * x[axis, b] + x[axis, c]
                                         - anchored_targets[t, axis])
            force[axis, a] -= d
            force[axis, b] += 2.0 * d
            force[axis, c] -= d


@njit(cache=True, error_model="numpy")
def stencil_forces(x, v, external, wind, layout, force, scratch):
    """The forces of the substep on the couples and anchors (3, N) [N], into ``force``: the
    outer forces ``external`` (3, N), the wind at the substep's shape and velocity
    (``wind``: :func:`burnsim.shell.midsurface.wind_arrays`), bending, twist and the
    stretch springs (``layout``: :meth:`MidSurfaceStencil.lay_out`), at positions ``x`` and
    velocities ``v`` (3, N) [m, m/s]; ``scratch`` (3, N) is scratch."""
    (spring_offsets, spring_k, spring_rest, spring_slack, triple_offsets, triple_k,
     triple_target, columns, twist_k, anchored, anchored_k, anchored_target) = layout
    force[:] = external
    rows, area, inverse_mass, velocity, pressure = wind[1], wind[2], wind[3], wind[4], wind[5]
    if pressure > 0.0:
        add_midsurface_wind(x.T, v.T, wind[0], rows, area, inverse_mass, velocity, pressure,
                            force.T)
    _add_bending(x, triple_offsets, triple_k, triple_target, columns, twist_k, anchored,
                 anchored_k, anchored_target, force, scratch)
    _add_springs(x, spring_offsets, spring_k, spring_rest, spring_slack, force, scratch)


@njit(cache=True, error_model="numpy")
def _part_touching(x, v, inverse_mass, pairs, distance, restitution, rate):
    """Contact before a substep's drift, on positions and velocities (3, N): each touching
    pair closer than ``distance`` [m] gets at least the speed apart along the line between
    them of :func:`burnsim.shell.contact.parting_speed`, shared by inverse mass."""
    for p in range(pairs.shape[0]):
        a, b = pairs[p, 0], pairs[p, 1]
        wa, wb = inverse_mass[a], inverse_mass[b]
        dx, dy, dz = x[0, b] - x[0, a], x[1, b] - x[1, a], x[2, b] - x[2, a]
        length = math.sqrt(dx * dx + dy * dy + dz * dz)
        if wa + wb == 0.0 or length >= distance or length == 0.0:
            continue
        nx, ny, nz = dx / length, dy / length, dz / length
        parting = ((v[0, b] - v[0, a]) * nx + (v[1, b] - v[1, a]) * ny
                   + (v[2, b] - v[2, a]) * nz)
        wanted = parting_speed(parting, length, distance, restitution, rate)
        if parting >= wanted:
            continue
        impulse = (wanted - parting) / (wa + wb)
        v[0, a] -= wa * impulse * nx
        v[1, a] -= wa * impulse * ny
        v[2, a] -= wa * impulse * nz
        v[0, b] += wb * impulse * nx
        v[1, b] += wb * impulse * ny
        v[2, b] += wb * impulse * nz


@njit(cache=True, error_model="numpy", inline="always")
def _stop_on_ground(v, i, friction_static, friction_kinetic):
    """The ground stops couple ``i``'s fall, with its friction on what it stopped
    (:mod:`burnsim.shell.ground`)."""
    stopped = max(-v[2, i], 0.0)
    v[2, i] += stopped
    v[0, i], v[1, i] = friction(v[0, i], v[1, i], stopped, friction_static, friction_kinetic)


@njit(cache=True, error_model="numpy")
def _kick(v, force, inverse_mass, damping_factor, half):
    """Half a substep's kick ``v <- (v + half F / m) / (1 + half c / m)``, (3, N)."""
    for axis in range(3):
        for i in range(v.shape[1]):
            v[axis, i] = (v[axis, i] + half * inverse_mass[i] * force[axis, i]) * (
                damping_factor[i])


@njit(cache=True, error_model="numpy")
def midsurface_substeps(x, v, external, inverse_mass, damping_factor, wind, layout,
                        contact_pairs, contact_distance, contact_restitution, contact_rate,
                        fold_faces, fold_edges, fold_gap, fold_memory, ground,
                        friction_static, friction_kinetic, h, substeps, elapsed):
    """``substeps`` velocity-Verlet steps of ``h`` [s] (:mod:`burnsim.shell.midsurface`),
    in place on the couples' and anchors' positions ``x`` and velocities ``v`` (N, 3) [m,
    m/s]: outer forces ``external`` (N, 3) [N] and the wind on the substep's own shape and
    velocity (``wind``, :func:`burnsim.shell.midsurface.wind_arrays`),
    ``damping_factor`` (N,) ``1 / (1 + h c / m)`` at each half kick, the bending, twist and
    stretch forces of ``layout`` (:meth:`MidSurfaceStencil.lay_out`), contact pairs held
    ``contact_distance`` [m] apart (parting with ``contact_restitution`` [1] of their
    approach speed), the mesh's faces ``fold_faces`` (F, 4) and edges ``fold_edges`` (E, 4)
    near each other on the sheet held ``fold_gap`` [m] apart the same way
    (:mod:`burnsim.shell.fold_contact`; ``fold_memory`` (F + E, 5) when each is due and what
    it was when last looked at, from the step's start, which these substeps begin
    ``elapsed`` [s] after), and the ground at height ``ground`` [m] for the couples'
    midpoints, with its friction coefficients (:mod:`burnsim.shell.ground`)."""
    position = np.ascontiguousarray(x.T)
    velocity = np.ascontiguousarray(v.T)
    outer = np.ascontiguousarray(external.T)
    force = np.empty_like(position)
    scratch = np.empty_like(position)
    count = position.shape[1]
    faces = fold_faces.shape[0]
    face_memory = fold_memory[:faces]
    edge_memory = fold_memory[faces:faces + fold_edges.shape[0]]
    due_faces, due_edges = np.empty(faces, np.int64), np.empty(len(edge_memory), np.int64)
    # the pairs due are gathered every sqrt(pairs) substeps: as many looked over as gathered
    every, horizon, face_count, edge_count = max(1, int(math.sqrt(len(fold_memory)))), -1.0, 0, 0
    stencil_forces(position, velocity, outer, wind, layout, force, scratch)
    for substep in range(substeps):
        now = elapsed + substep * h
        if now > horizon:
            horizon = now + every * h
            face_count = due_by(face_memory, horizon, due_faces)
            edge_count = due_by(edge_memory, horizon, due_edges)
        _kick(velocity, force, inverse_mass, damping_factor, 0.5 * h)
        _part_touching(position, velocity, inverse_mass, contact_pairs, contact_distance,
                       contact_restitution, contact_rate)
        part(position, velocity, force, inverse_mass, fold_faces, True, fold_gap,
             contact_restitution, contact_rate, face_memory, now, due_faces[:face_count])
        part(position, velocity, force, inverse_mass, fold_edges, False, fold_gap,
             contact_restitution, contact_rate, edge_memory, now, due_edges[:edge_count])
        for i in range(count):  # resting contact: a couple on the ground stops moving into it
            if inverse_mass[i] > 0.0 and position[2, i] <= ground:
                _stop_on_ground(velocity, i, friction_static, friction_kinetic)
        for axis in range(3):
            for i in range(count):
                position[axis, i] += h * velocity[axis, i]
        for i in range(count):
            if inverse_mass[i] > 0.0 and position[2, i] < ground:
                position[2, i] = ground
                _stop_on_ground(velocity, i, friction_static, friction_kinetic)
        stencil_forces(position, velocity, outer, wind, layout, force, scratch)
        _kick(velocity, force, inverse_mass, damping_factor, 0.5 * h)
    x[...] = position.T
    v[...] = velocity.T
