"""The control lattice at rest: vertices, couples, springs, masses, pins (what never changes).

Vertices are stored flat, ``v = layer * (ny + 1) * (nx + 1) + j * (nx + 1) + i``,
layer 0 the bottom face (z = -thickness / 2) and layer 1 the top (z = +thickness
/ 2); a *couple* is the pair ``(i, j)`` of both layers. Each couple is in charge
of the cells nearest to it (its cells); its mass is their share of the sheet's, and a
spring's stiffness is the share of sheet it spans (:func:`area_share`: a half along
the border), so the sheet is the same material up to its edges.

Springs lie within each face (structural, shear, flexion) and between the faces
(``BETWEEN``: the couple itself, and crossed from each bottom vertex to the top
vertices of its four neighbours), so the lattice is a shell that carries
bending. Its bending stiffness per unit width, for a curvature of either
direction, follows from the in-face springs at ``z = +-t / 2``: a fibre at
height ``z`` is strained by ``-z kappa``, and summing ``k (l eps cos^2)^2 / 2``
over the springs per unit area gives

    B = t^2 (Kstructure + Kshear + 4 Kflex) / 2        [N m]

(:func:`bending_stiffness`); the springs between the faces keep the couples
normal to the mid-surface and add nothing to it to first order (they do carry
stretch: :mod:`burnsim.config.shell_material` counts their share).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import sparse

from burnsim.fire.grid import Grid
from burnsim.shell import ffd
from burnsim.shell.stencil import SpringStencil, spring_stencil

STRUCTURAL, SHEAR, FLEXION, BETWEEN = 0, 1, 2, 3


@dataclass(frozen=True)
class Physics:
    """Scalar constants of the deforming sheet (units as in :class:`burnsim.config.Lattice`;
    the run reads them from a config, :func:`burnsim.run.model.lattice_physics`).

    Attributes:
        alpha, beta: eq. (6) coefficients [face strain per unit heat / pyrolysis].
        max_curvature: largest rest curvature [1/m], or None.
        contact_distance: distance the couples keep where the sheet meets itself [m]
            (:mod:`burnsim.shell.contact`), or None for no self-contact.
        contact_restitution: the share of a touching pair's approach speed it parts with [1].
        Ct, dmin: eq. (2); ``dmin`` also guards eq. (3) [m].
        Cp: eq. (3).
        damping_rate: ``Cdamping / mass`` [1/s]; a vertex of mass m has ``c = m * rate``.
        thickness: between the layers [m].
        bending_stiffness: the sheet's B [N m] (:func:`bending_stiffness` of the faces).
        stretch_stiffness: the sheet's S [N/m] (the faces' and the between springs' together).
        shear_share: the share [1] of S the mid-surface's shear springs carry
            (:mod:`burnsim.shell.midsurface`), ``Kshear / (Kstructure + Kshear)``.
        burning_faces: "exposed" (each face off the ground) or "top" (the top alone).
        heat_source: "particles" or "flame_points"; flame_height [m],
            flame_temperature [K]: a burning cell's point source (flame_points).
        heat_bin: side of the cubes heat sources are merged in [m], None for exact sums.
        buoyancy: upward pressure per heat rate [N s / (heat m^2)].
        residual_mass [1], weakening_time [s]: burning material.
        stretch_limit: Provot's largest strain or None; stretch_passes: its most passes.
        gravity: (3,) [m/s^2]; ground: plane height [m] or None; friction_static,
            friction_kinetic: its Coulomb friction coefficients [1] (0: none);
            quench_distance: a face facing the ground from closer than this burns no
            flame [m].
        wind: (3,) mean wind [m/s] or None; gust_amplitude [1], gust_period [s];
            wind_pressure: ``rho C_d / 2`` [kg/m^3], the wind's pressure per squared speed.
        scheme, substeps, max_substeps, step_fraction, tolerance, max_iterations,
            refactor_after: the integrator.
        model: 'ours', 'melek' or 'both' (see :class:`burnsim.config.Lattice`).
    """

    alpha: float
    beta: float
    max_curvature: float | None
    contact_distance: float | None
    contact_restitution: float
    Ct: float
    dmin: float
    Cp: float
    damping_rate: float
    thickness: float
    bending_stiffness: float
    stretch_stiffness: float
    shear_share: float
    burning_faces: str
    heat_source: str
    flame_height: float
    flame_temperature: float
    heat_bin: float | None
    buoyancy: float
    residual_mass: float
    weakening_time: float
    stretch_limit: float | None
    stretch_passes: int
    gravity: np.ndarray
    ground: float | None
    friction_static: float
    friction_kinetic: float
    quench_distance: float
    wind: np.ndarray | None
    gust_amplitude: float
    gust_period: float
    wind_pressure: float
    scheme: str
    substeps: int | None
    max_substeps: int
    step_fraction: float
    tolerance: float
    max_iterations: int
    refactor_after: int
    model: str


@dataclass(frozen=True)
class LatticeModel:
    """Static lattice data.

    Attributes:
        nx, ny: lattice cells per side.
        rest: (V, 3) float64 [m] rest positions, V = 2 (nx + 1)(ny + 1).
        springs: (S, 2) int64 vertex pairs.
        stencil: the springs by index offset (:mod:`burnsim.shell.stencil`).
        rest_length: (S,) float64 [m] initial rest lengths.
        stiffness: (S,) float64 [N/m], the kind's times the spring's :func:`area_share`.
        kind: (S,) int8 STRUCTURAL / SHEAR / FLEXION / BETWEEN.
        spring_span: (S, C) sparse float64 [1], the couples along each spring and their
            weights (:func:`span_weights`).
        spring_planar: (S,) float64 [m] in-plane length at rest.
        spring_rise: (S,) float64 [m] length across the faces at rest (0 or thickness).
        spring_height: (S,) float64 [m] height of the midpoint above the mid-surface.
        spring_direction2: (S, 2) float64 [1] squared x and y components of the unit
            in-plane direction (zero for the couple's own spring).
        mid_edges: (E, 2) int64 couple pairs of the mid-surface's structural edges.
        mid_edge_length: (E,) float64 [m] their lengths at rest.
        corner_edges: (E,) bool, mid-surface edges with both couples in a corner
            quarter-square of side L/4.
        vertex_mass: (V,) float64 [kg] at the start.
        couple_area: (C,) float64 [m^2] of sheet each couple stands for.
        vertex_area: (V,) float64 [m^2], half its couple's: what a pressure on the sheet
            (the wind's) acts on at each vertex, so the two faces carry the sheet once.
        pinned: (V,) bool, held in place.
        cell_couples: (P, 4) int64, the four couples around each padded cell.
        cell_couple_weights: (P, 4) float64, bilinear shares of the cell for those couples
            (0 on the border).
        couple_cells: (C,) float64 cells (weighted) of each couple, C = (nx + 1)(ny + 1).
        centre_weights: (x, y) basis matrices ``(N, n + 1)`` at the cell centres
            (:func:`burnsim.shell.ffd.weights`: sparse for the local basis).
        corner_weights: (x, y) basis matrices ``(N + 1, n + 1)`` at the cell corners.
        basis: FFD basis name.
        physics: the scalar constants.
    """

    nx: int
    ny: int
    rest: np.ndarray
    springs: np.ndarray
    stencil: SpringStencil
    rest_length: np.ndarray
    stiffness: np.ndarray
    kind: np.ndarray
    spring_span: sparse.csr_matrix
    spring_planar: np.ndarray
    spring_rise: np.ndarray
    spring_height: np.ndarray
    spring_direction2: np.ndarray
    mid_edges: np.ndarray
    mid_edge_length: np.ndarray
    corner_edges: np.ndarray
    vertex_mass: np.ndarray
    couple_area: np.ndarray
    vertex_area: np.ndarray
    pinned: np.ndarray
    cell_couples: np.ndarray
    cell_couple_weights: np.ndarray
    couple_cells: np.ndarray
    centre_weights: tuple[np.ndarray | sparse.csr_array, np.ndarray | sparse.csr_array]
    corner_weights: tuple[np.ndarray | sparse.csr_array, np.ndarray | sparse.csr_array]
    basis: str
    physics: Physics

    @property
    def spacing(self) -> tuple[float, float]:
        """Lattice spacing ``(ax, ay)`` [m] at rest."""
        return (float(self.rest[1, 0] - self.rest[0, 0]),
                float(self.rest[self.nx + 1, 1] - self.rest[0, 1]))

    @property
    def couples(self) -> int:
        return (self.nx + 1) * (self.ny + 1)

    def grid_shape(self) -> tuple[int, int, int, int]:
        """Shape ``(2, ny + 1, nx + 1, 3)`` of the lattice positions as a grid."""
        return (2, self.ny + 1, self.nx + 1, 3)


def _pairs(index: np.ndarray, di: int, dj: int) -> np.ndarray:
    """Vertex pairs ``(v(i, j), v(i + di, j + dj))`` inside one layer grid ``index``."""
    ny1, nx1 = index.shape
    j0, j1 = max(0, -dj), ny1 - max(0, dj)
    i0, i1 = max(0, -di), nx1 - max(0, di)
    a = index[j0:j1, i0:i1]
    b = index[j0 + dj:j1 + dj, i0 + di:i1 + di]
    return np.stack([a.ravel(), b.ravel()], axis=1)


def _pairs_between(bottom: np.ndarray, top: np.ndarray, di: int, dj: int) -> np.ndarray:
    """Pairs ``(bottom(i, j), top(i + di, j + dj))`` across the faces."""
    found = _pairs(bottom, di, dj)
    found[:, 1] += top[0, 0] - bottom[0, 0]
    return found


def _spring_lists(nx: int, ny: int) -> tuple[np.ndarray, np.ndarray]:
    """All springs and their kinds.

    In each layer structural, shear and flexion (two apart); between the layers
    the couple itself and, crossed, each bottom vertex to the top vertices of
    its four neighbours (crossed between neighbouring couples).
    """
    per_layer = (nx + 1) * (ny + 1)
    grid = np.arange(per_layer).reshape(ny + 1, nx + 1)
    pairs, kinds = [], []
    for layer in (0, 1):
        index = grid + layer * per_layer
        for kind, steps in ((STRUCTURAL, [(1, 0), (0, 1)]), (SHEAR, [(1, 1), (1, -1)]),
                            (FLEXION, [(2, 0), (0, 2)])):
            for di, dj in steps:
                found = _pairs(index, di, dj)
                pairs.append(found)
                kinds.append(np.full(len(found), kind))
    for di, dj in ((0, 0), (1, 0), (-1, 0), (0, 1), (0, -1)):
        found = _pairs_between(grid, grid + per_layer, di, dj)
        pairs.append(found)
        kinds.append(np.full(len(found), BETWEEN))
    return np.concatenate(pairs).astype(np.int64), np.concatenate(kinds).astype(np.int8)


def area_share(spring_couples: np.ndarray, nx: int, ny: int) -> np.ndarray:
    """The share (S,) [1] of a full spring's width of sheet each spring stands for.

    A spring stands for the material on both sides of its line, as a couple's mass stands
    for its cells: one along the border has material on one side only, so half the
    stiffness, and a couple's own spring across the faces has its couple's share of a
    cell's area (a half on the border, a quarter at a corner). The sheet then stores the
    same energy per unit area for a strain, and has the same B and S, up to its edges.
    """
    i, j = spring_couples % (nx + 1), spring_couples // (nx + 1)
    on_row_border = (j == 0) | (j == ny)      # the bottom and top borders, along x
    on_column_border = (i == 0) | (i == nx)   # the left and right borders, along y
    along_x = (j[:, 0] == j[:, 1]) & (i[:, 0] != i[:, 1])
    along_y = (i[:, 0] == i[:, 1]) & (j[:, 0] != j[:, 1])
    own = (i[:, 0] == i[:, 1]) & (j[:, 0] == j[:, 1])
    share = np.ones(len(spring_couples))
    share[along_x & on_row_border[:, 0]] = 0.5
    share[along_y & on_column_border[:, 0]] = 0.5
    share[own] = (np.where(on_row_border[own, 0], 0.5, 1.0)
                  * np.where(on_column_border[own, 0], 0.5, 1.0))
    return share


def span_weights(spring_couples: np.ndarray, nx: int, ny: int) -> sparse.csr_matrix:
    """The couples along each spring's span and their weights, a (S, C) sparse matrix.

    A spring's rest length follows the rest curvature along its whole span
    (:func:`burnsim.shell.deformation.rest_lengths`): the mean, by the trapezoidal rule, of
    the curvature interpolated bilinearly between the couples. So a flexion spring, two
    spacings long, weighs its ends by 1/4 and the couple it passes over by 1/2 (by its ends
    alone it would hold flat a bend one couple wide); a structural spring its ends by 1/2;
    a shear spring, a cell's diagonal through the cell's centre (the mean of its four
    couples), its ends by 3/8 and the cell's other two corners by 1/8. Each row sums to 1.
    """
    stride = nx + 1
    first, last = spring_couples[:, 0], spring_couples[:, 1]
    di = last % stride - first % stride
    dj = last // stride - first // stride
    diagonal = (np.abs(di) == 1) & (np.abs(dj) == 1)
    flexion = ((np.abs(di) == 2) & (dj == 0)) | ((di == 0) & (np.abs(dj) == 2))
    rows, cols, weights = [], [], []

    def add(which, couples, weight):
        rows.append(np.flatnonzero(which))
        cols.append(couples[which])
        weights.append(np.full(int(which.sum()), weight))

    plain = ~diagonal & ~flexion
    add(plain, first, 0.5)
    add(plain, last, 0.5)
    add(flexion, first, 0.25)
    add(flexion, last, 0.25)
    add(flexion, first + (di // 2) + (dj // 2) * stride, 0.5)
    add(diagonal, first, 0.375)
    add(diagonal, last, 0.375)
    add(diagonal, first + di, 0.125)
    add(diagonal, first + dj * stride, 0.125)
    return sparse.csr_matrix((np.concatenate(weights), (np.concatenate(rows),
                                                        np.concatenate(cols))),
                             shape=(len(spring_couples), stride * (ny + 1)))


def bending_stiffness(Kstructure: float, Kshear: float, Kflex: float,
                      thickness: float) -> float:
    """Bending stiffness per unit width ``B = t^2 (Ks + Ksh + 4 Kf) / 2`` [N m] (module doc).

    A cantilever of length ``l`` under its weight ``q`` [N/m^2] droops by
    ``q l^4 / (8 B)`` at its tip (small droop).
    """
    return thickness**2 * (Kstructure + Kshear + 4.0 * Kflex) / 2.0


def _cell_shares(grid: Grid, nx: int, ny: int) -> tuple[np.ndarray, np.ndarray]:
    """Couple indices ``(N, M, 4)`` and bilinear weights ``(N, M, 4)`` of every cell."""
    def axis(count: int, cells: int) -> tuple[np.ndarray, np.ndarray]:
        u = (np.arange(cells) + 0.5) / cells * count
        low = np.minimum(np.floor(u).astype(np.int64), count - 1)
        return low, u - low

    col, wx = axis(nx, grid.cols)
    row, wy = axis(ny, grid.rows)
    stride = nx + 1
    base = row[:, None] * stride + col[None, :]
    couples = np.stack([base, base + 1, base + stride, base + stride + 1], axis=-1)
    wx2, wy2 = wx[None, :], wy[:, None]
    weight = np.stack([(1 - wy2) * (1 - wx2), (1 - wy2) * wx2, wy2 * (1 - wx2), wy2 * wx2],
                      axis=-1)
    return couples, weight


def build_lattice(grid: Grid, side: float, nx: int, ny: int, thickness: float,
                  spring_stiffness: tuple[float, float, float, float], mass: float,
                  pinned_edges: tuple[str, ...], basis: str, physics: Physics) -> LatticeModel:
    """The ``nx`` x ``ny`` lattice over the sheet of ``grid`` (``side`` [m] square): faces
    ``thickness`` [m] apart, springs of ``spring_stiffness`` [N/m] by kind (structural,
    shear, flexion, between the faces: a full spring's), the sheet's ``mass`` [kg], held
    along ``pinned_edges`` ("bottom", "top", "left", "right" or "corners"), embedding the
    sheet with the FFD ``basis``."""
    yy, xx = np.meshgrid(np.linspace(0.0, side, ny + 1), np.linspace(0.0, side, nx + 1),
                         indexing="ij")
    half = 0.5 * thickness
    rest = np.stack([np.stack([xx, yy, np.full_like(xx, z)], axis=-1)
                     for z in (-half, half)]).reshape(-1, 3)
    springs, kind = _spring_lists(nx, ny)
    k_of_kind = np.array(spring_stiffness, dtype=float)
    per_layer = (nx + 1) * (ny + 1)
    rest_delta = rest[springs[:, 1]] - rest[springs[:, 0]]
    rest_length = np.linalg.norm(rest_delta, axis=1)
    planar = np.linalg.norm(rest_delta[:, :2], axis=1)
    direction2 = np.where(planar[:, None] > 0, rest_delta[:, :2] / np.maximum(
        planar[:, None], 1e-300), 0.0) ** 2
    grid_index = np.arange(per_layer).reshape(ny + 1, nx + 1)
    mid_edges = np.concatenate([_pairs(grid_index, 1, 0), _pairs(grid_index, 0, 1)])
    # Each cell's material is shared by the four couples around it with bilinear
    # weights, so every couple has some (even with a lattice as fine as the cells).
    cell_couples, cell_couple_weights = _cell_shares(grid, nx, ny)
    couple_cells = np.bincount(cell_couples.ravel(), weights=cell_couple_weights.ravel(),
                               minlength=(nx + 1) * (ny + 1))
    couple_mass = mass * couple_cells / grid.size
    vertex_mass = np.tile(0.5 * couple_mass, 2)
    couple_area = side * side * couple_cells / grid.size
    vertex_area = np.tile(0.5 * couple_area, 2)
    pinned = np.zeros((2, ny + 1, nx + 1), bool)
    for edge in pinned_edges:
        if edge == "corners":
            pinned[:, ::ny, ::nx] = True
            continue
        {"bottom": pinned[:, 0, :], "top": pinned[:, -1, :],
         "left": pinned[:, :, 0], "right": pinned[:, :, -1]}[edge][...] = True
    quarter = side / 4
    spring_couples = springs % per_layer  # the couples of each spring's two ends
    near_corner = ((np.minimum(rest[:, 0], side - rest[:, 0]) <= quarter + 1e-12)
                   & (np.minimum(rest[:, 1], side - rest[:, 1]) <= quarter + 1e-12))
    corners = np.arange(grid.rows + 1) * grid.spacing / side
    centres = (np.arange(grid.rows) + 0.5) / grid.rows
    return LatticeModel(
        nx=nx, ny=ny, rest=rest, springs=springs, stencil=spring_stencil(springs, len(rest)),
        rest_length=rest_length, stiffness=k_of_kind[kind] * area_share(spring_couples, nx, ny),
        kind=kind, spring_span=span_weights(spring_couples, nx, ny), spring_planar=planar,
        spring_rise=np.abs(rest_delta[:, 2]),
        spring_height=0.5 * (rest[springs[:, 0], 2] + rest[springs[:, 1], 2]),
        spring_direction2=direction2, mid_edges=mid_edges,
        mid_edge_length=np.linalg.norm(rest[mid_edges[:, 1]] - rest[mid_edges[:, 0]], axis=1),
        corner_edges=near_corner[mid_edges[:, 0]] & near_corner[mid_edges[:, 1]],
        vertex_mass=vertex_mass, couple_area=couple_area, vertex_area=vertex_area,
        pinned=pinned.ravel(),
        cell_couples=grid.pad(cell_couples, 0),
        cell_couple_weights=grid.pad(cell_couple_weights, 0.0),
        couple_cells=couple_cells,
        centre_weights=(ffd.weights(basis, centres, nx), ffd.weights(basis, centres, ny)),
        corner_weights=(ffd.weights(basis, corners, nx), ffd.weights(basis, corners, ny)),
        basis=basis,
        physics=physics,
    )
