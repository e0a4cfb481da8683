"""How a burning sheet looks: cell colours and the display mesh (no rerun here).

Colours follow the burn: paper (unburnt), glowing orange when a cell catches
fire, darkening to char over its burn, ash grey once burnt. The display mesh
samples the sheet on a grid of ``blocks`` of ``f x f`` cells (``f`` chosen so
there are at most ``display_cells`` per side) and drops every block of which at
least half the cells are burnt, so holes open where the sheet has burnt away.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import sparse

from burnsim.fire.cells import BURNT
from burnsim.run.model import Model
from burnsim.run.state import State
from burnsim.shell import ffd

PAPER = np.array([236, 228, 205], dtype=float)
GLOW = np.array([255, 140, 20], dtype=float)
CHAR = np.array([45, 30, 20], dtype=float)
ASH = np.array([120, 118, 115], dtype=float)


PALETTE = np.stack([PAPER, GLOW, ASH, PAPER]).astype(np.uint16)  # by cell state code


def cell_colours(model: Model, state: State) -> np.ndarray:
    """RGB ``(P, 3)`` uint16 in [0, 255] of every cell (padded flat) at ``state.time``.

    A palette lookup by state; only the burning cells are blended from glow to char.
    """
    colour = PALETTE[state.cells.state]
    burning = state.cells.burning
    phase = np.clip((state.time - state.front.arrival[burning]) / model.burn_duration, 0, 1)
    colour[burning] = np.round(GLOW + (CHAR - GLOW) * phase[:, None]).astype(np.uint16)
    return colour


def display_cells(model: Model, mesh_cells: int, per_lattice_cell: int) -> int:
    """Display cells per side [1] of the recorded mesh: at most ``mesh_cells``, and for a
    sheet a lattice deforms, ``per_lattice_cell`` per lattice cell side, which is all the
    shape the lattice can show (its positions are logged every frame, a flat sheet's once)."""
    if model.lattice is None:
        return mesh_cells
    return min(mesh_cells, per_lattice_cell * max(model.lattice.nx, model.lattice.ny))


@dataclass(frozen=True)
class DisplayMesh:
    """Topology of the recorded sheet mesh.

    Attributes:
        factor: cells per block side f.
        blocks: (D, D) display cells per side.
        corners: (D + 1, D + 1, 2) float64 [m] sheet coordinates of its vertices.
        triangles: (2 D^2, 3) uint32 — two triangles per block, block (r, c) at
            rows ``2 (r D + c)`` and ``2 (r D + c) + 1``.
        corner_cells: four (D + 1)^2 int64 arrays, the padded indices of the cells
            around each vertex (clamped at the edges).
        weights: FFD basis matrices (x, y) at the vertices, None for a flat sheet.
    """

    factor: int
    blocks: int
    corners: np.ndarray
    triangles: np.ndarray
    corner_cells: tuple[np.ndarray, ...]
    weights: tuple[np.ndarray | sparse.csr_array, np.ndarray | sparse.csr_array] | None

    @classmethod
    def build(cls, model: Model, cells: int) -> DisplayMesh:
        """The mesh of at most ``cells`` display cells per side (see ``display_cells``)."""
        n = model.grid.rows
        factor = max(1, -(-n // cells))
        blocks = -(-n // factor)
        side = n * model.grid.spacing
        ticks = np.minimum(np.arange(blocks + 1) * factor * model.grid.spacing, side)
        ys, xs = np.meshgrid(ticks, ticks, indexing="ij")
        corners = np.stack([xs, ys], axis=-1)
        rows, cols = np.mgrid[0:blocks, 0:blocks]
        a = (rows * (blocks + 1) + cols).ravel()
        b, c, d = a + 1, a + blocks + 2, a + blocks + 1
        triangles = np.stack([np.stack([a, b, c], 1), np.stack([a, c, d], 1)], axis=1)
        grid = model.grid
        tick = np.minimum(np.arange(blocks + 1) * factor, n)
        around = tuple(
            grid.to_padded_index(np.clip(tick + dr, 0, n - 1)[:, None],
                                 np.clip(tick + dc, 0, n - 1)[None, :]).ravel()
            for dr in (-1, 0) for dc in (-1, 0))
        weights = None
        if model.lattice is not None:
            fraction = ticks / side
            weights = (ffd.weights(model.lattice.basis, fraction, model.lattice.nx),
                       ffd.weights(model.lattice.basis, fraction, model.lattice.ny))
        return cls(factor, blocks, corners, triangles.reshape(-1, 3).astype(np.uint32), around,
                   weights)

    def kept_triangles(self, model: Model, state: State) -> np.ndarray:
        """Triangles of the blocks less than half burnt, (K, 3) uint32."""
        n, f, d = model.grid.rows, self.factor, self.blocks
        burnt = np.pad(model.grid.unpad(state.cells.state) == BURNT,
                       [(0, d * f - n), (0, d * f - n)], mode="edge")
        count = burnt.reshape(d, f, d, f).sum(axis=(1, 3), dtype=np.int32)
        keep = (2 * count < f * f).ravel()
        return self.triangles.reshape(-1, 2, 3)[keep].reshape(-1, 3)

    def vertex_colours(self, model: Model, state: State) -> np.ndarray:
        """RGB ``((D + 1)^2, 3)`` uint8: mean colour of the (up to 4) cells at each vertex."""
        colours = cell_colours(model, state)
        total = sum(colours[index] for index in self.corner_cells)
        return ((total + 2) // 4).astype(np.uint8)

    def positions(self, model: Model, lattice: np.ndarray) -> np.ndarray:
        """Vertex positions ``((D + 1)^2, 3)`` float32 [m] of the sheet that the lattice
        positions ``(V, 3)`` [m] deform (FFD)."""
        grid = lattice.reshape(model.lattice.grid_shape())
        return ffd.deform(*self.weights, grid).reshape(-1, 3).astype(np.float32)

    def rest_positions(self) -> np.ndarray:
        """Vertex positions ``((D + 1)^2, 3)`` float32 [m] of the flat sheet at z = 0."""
        flat = np.concatenate([self.corners, np.zeros(self.corners.shape[:2] + (1,))], axis=-1)
        return flat.reshape(-1, 3).astype(np.float32)


#: A flame tongue's rings: (share of its height, share of its base radius) from the base
#: up, then the tip: it swells a little above the base and tapers to a point.
TONGUE_RINGS = ((0.0, 1.0), (0.35, 1.1))
TONGUE_SIDES = 5


def _tongue_topology(count: int) -> np.ndarray:
    """Triangles (count * 6 * (2 * rings - 1), 3) uint32 of ``count`` tongues whose
    vertices lie ring after ring (TONGUE_SIDES each), then the tip."""
    sides, rings = TONGUE_SIDES, len(TONGUE_RINGS)
    per = sides * rings + 1
    k = np.arange(sides)
    faces = []
    for ring in range(rings - 1):
        a, b = ring * sides + k, ring * sides + (k + 1) % sides
        faces += [np.stack([a, b, b + sides], 1), np.stack([a, b + sides, a + sides], 1)]
    top = (rings - 1) * sides
    faces.append(np.stack([top + k, top + (k + 1) % sides, np.full(sides, per - 1)], 1))
    one = np.concatenate(faces)
    return (one[None] + per * np.arange(count)[:, None, None]).reshape(-1, 3).astype(np.uint32)


def flame_tongues(bases: np.ndarray, tips: np.ndarray, radius: float,
                  up: np.ndarray, ramp) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """A flame surface: one tapered tongue from each base point up to its tip height.

    ``bases`` (T, 3) [m] points on the burning sheet, ``tips`` (T,) [m] each flame's height
    above its base along ``up`` (3,) (unit, against gravity), ``radius`` [m] the tongues'
    base radius, ``ramp(share)`` the colour (K, 3) at a share of the way from the glow
    temperature (0) to the flame's birth temperature (1): yellow-white at the base, deep
    red at the tip, as the gas cools rising. Returns vertex positions (V, 3) float32 [m],
    vertex colours (V, 3) uint8 and triangles (F, 3) uint32.
    """
    count = len(bases)
    side, other = _across(up)
    angle = 2 * np.pi * np.arange(TONGUE_SIDES) / TONGUE_SIDES
    circle = np.cos(angle)[:, None] * side + np.sin(angle)[:, None] * other  # (S, 3)
    heights = np.array([h for h, _ in TONGUE_RINGS] + [1.0])
    widths = np.array([w for _, w in TONGUE_RINGS])
    rings = (radius * widths[None, :, None, None] * circle[None, None]
             + heights[None, :-1, None, None] * tips[:, None, None, None] * up)
    ring_points = bases[:, None, None, :] + rings  # (T, R, S, 3)
    tip_points = bases + tips[:, None] * up  # (T, 3)
    points = np.concatenate([ring_points.reshape(count, -1, 3), tip_points[:, None]], axis=1)
    shades = np.repeat(ramp(1.0 - heights), [TONGUE_SIDES] * len(TONGUE_RINGS) + [1], axis=0)
    colours = np.broadcast_to(shades, (count, *shades.shape))
    return (points.reshape(-1, 3).astype(np.float32),
            np.round(colours).reshape(-1, 3).astype(np.uint8), _tongue_topology(count))


def flame_heights(bases: np.ndarray, flame: np.ndarray, up: np.ndarray,
                  reach: float) -> np.ndarray:
    """How high the flame stands over each base point (T, 3) [m]: twice the mean height
    above the base, along ``up`` (a unit vector), of the glowing gas ``flame`` (P, 3) [m]
    in the base's column of side ``reach`` [m] across ``up`` and the eight around it (gas
    rising evenly from the sheet to a height H has its mean at H / 2); 0 where none is
    near. The gas is binned into columns once, so the cost is O(T + P). (T,) float64 [m]."""
    if len(flame) == 0 or len(bases) == 0:
        return np.zeros(len(bases))
    side, other = _across(up)
    plane = np.stack([flame @ side, flame @ other], axis=1)
    low = plane.min(axis=0) - reach
    size = np.floor((plane.max(axis=0) - low) / reach).astype(np.int64) + 3
    column = np.floor((plane - low) / reach).astype(np.int64)
    flat = column[:, 0] * size[1] + column[:, 1]
    height = np.bincount(flat, flame @ up, size[0] * size[1]).reshape(size)
    count = np.bincount(flat, None, size[0] * size[1]).reshape(size)
    at = np.floor((np.stack([bases @ side, bases @ other], axis=1) - low) / reach)
    at = at.astype(np.int64)
    total, gas = np.zeros(len(bases)), np.zeros(len(bases))
    for di in (-1, 0, 1):  # the base's column and its eight neighbours
        for dj in (-1, 0, 1):
            i, j = at[:, 0] + di, at[:, 1] + dj
            inside = (i >= 0) & (i < size[0]) & (j >= 0) & (j < size[1])
            total[inside] += height[i[inside], j[inside]]
            gas[inside] += count[i[inside], j[inside]]
    mean = np.divide(total, gas, out=bases @ up, where=gas > 0)
    return np.maximum(2.0 * (mean - bases @ up), 0.0)


def _across(up: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Two unit vectors across ``up`` (unit), at right angles to it and each other."""
    side = np.cross(up, [1.0, 0.0, 0.0] if abs(up[0]) < 0.9 else [0.0, 1.0, 0.0])
    side /= np.linalg.norm(side)
    return side, np.cross(up, side)


def burning_vertices(mesh: DisplayMesh, model: Model, state: State) -> np.ndarray:
    """The display mesh's vertices beside a burning cell: indices (B,) int64."""
    burning = np.zeros(state.cells.state.shape, bool)
    burning[state.cells.burning] = True
    return np.flatnonzero(np.logical_or.reduce([burning[index]
                                                for index in mesh.corner_cells]))
