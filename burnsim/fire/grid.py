"""The cell grid and its padded flat indexing.

Per-cell arrays that the front solver reads are stored *padded*: an
``(N + 2P) x (M + 2P)`` array with a border of ``P = 2`` cells that never
burns, flattened in C order. A cell's neighbours are then fixed index offsets
(``±1`` along x, ``±stride`` along y, twice that for second-order stencils)
and no bounds checks are needed. Row index = y, column index = x, so a
``(N, M)`` array reads like an image of the sheet seen from above with y
growing down the rows.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

PAD = 2
#: The paper's resolution (cells per side). Table 1's per-cell quantities (the speed V0 in
#: cells/s, one flame and one pyrolysis source per burning cell) refer to cells of a sheet
#: divided this finely, so that a run at another resolution is the same physical scene.
PAPER_CELLS = 128


@dataclass(frozen=True)
class Grid:
    """Shape and spacing of the cell grid.

    Attributes:
        rows: cells along y, N.
        cols: cells along x, M.
        spacing: cell size h [m].
    """

    rows: int
    cols: int
    spacing: float

    def paper_cell_share(self) -> float:
        """Area of one cell over that of a cell at the paper's resolution [1]: ``(128 / N)^2``."""
        return (PAPER_CELLS / self.cols) * (PAPER_CELLS / self.rows)

    @property
    def padded_shape(self) -> tuple[int, int]:
        return (self.rows + 2 * PAD, self.cols + 2 * PAD)

    @property
    def stride(self) -> int:
        """Flat-index offset between vertically adjacent padded cells."""
        return self.cols + 2 * PAD

    @property
    def size(self) -> int:
        return self.rows * self.cols

    def pad(self, values: np.ndarray, fill: float | int | bool) -> np.ndarray:
        """A padded flat copy of a ``(N, M, ...)`` array, border set to ``fill``."""
        out = np.full(self.padded_shape + values.shape[2:], fill, dtype=values.dtype)
        out[PAD:-PAD, PAD:-PAD] = values
        return out.reshape((-1,) + values.shape[2:])

    def unpad(self, flat: np.ndarray) -> np.ndarray:
        """The ``(N, M, ...)`` interior view of a padded flat array."""
        return flat.reshape(self.padded_shape + flat.shape[1:])[PAD:-PAD, PAD:-PAD]

    def interior_mask(self) -> np.ndarray:
        """Padded flat bool array, True on real cells."""
        return self.pad(np.ones((self.rows, self.cols), dtype=bool), False)

    def to_padded_index(self, rows: np.ndarray, cols: np.ndarray) -> np.ndarray:
        """Flat padded indices of cells ``(rows, cols)``."""
        return (np.asarray(rows) + PAD) * self.stride + np.asarray(cols) + PAD

    def from_padded_index(self, index: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """``(rows, cols)`` of flat padded indices."""
        rows, cols = np.divmod(np.asarray(index), self.stride)
        return rows - PAD, cols - PAD

    def offsets(self, neighbours: int) -> np.ndarray:
        """Flat offsets of the 4 (von Neumann) or 8 (Moore) neighbours."""
        s = self.stride
        four = [-1, 1, -s, s]
        return np.array(four if neighbours == 4 else four + [-s - 1, -s + 1, s - 1, s + 1])

    def flat_centres(self) -> np.ndarray:
        """Rest cell centres ``(N, M, 3)`` float64 [m] of a flat sheet in the z = 0 plane."""
        h = self.spacing
        ys, xs = np.meshgrid(
            (np.arange(self.rows) + 0.5) * h, (np.arange(self.cols) + 0.5) * h, indexing="ij"
        )
        return np.stack([xs, ys, np.zeros_like(xs)], axis=-1)
