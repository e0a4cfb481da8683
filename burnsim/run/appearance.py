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
    weights: tuple[np.ndarray, np.ndarray] | None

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
            weights = (ffd.basis(model.lattice.basis, fraction, model.lattice.nx),
                       ffd.basis(model.lattice.basis, fraction, model.lattice.ny))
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
