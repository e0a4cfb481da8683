"""Cell states: unburnt, burning, burnt, and the fringe (paper §3.1).

Arrays are padded flat (:mod:`burnsim.grid`); the border holds ``OUTSIDE``.
Work per step follows the burning cells, never the whole grid.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from burnsim.grid import Grid

UNBURNT, BURNING, BURNT, OUTSIDE = 0, 1, 2, 3
STATE_NAMES = {UNBURNT: "unburnt", BURNING: "burning", BURNT: "burnt"}


@dataclass
class Cells:
    """State of every cell.

    Attributes:
        state: (P,) uint8 — UNBURNT / BURNING / BURNT, OUTSIDE on the border.
        burning: (B,) int64 — padded indices of the burning cells, in ignition order.
        burnt_count: number of burnt cells.
    """

    state: np.ndarray
    burning: np.ndarray
    burnt_count: int = 0

    @classmethod
    def unburnt(cls, grid: Grid) -> Cells:
        state = grid.pad(np.zeros((grid.rows, grid.cols), np.uint8), OUTSIDE)
        return cls(state, np.empty(0, np.int64))


def ignite(cells: Cells, index: np.ndarray) -> None:
    """Cells ``index`` (padded) start burning."""
    cells.state[index] = BURNING
    cells.burning = np.concatenate([cells.burning, index])


def burn_out(cells: Cells, ignition_time: np.ndarray, burn_duration: float,
             now: float) -> np.ndarray:
    """Burning cells whose ``ignition_time + burn_duration <= now`` [s] become burnt.

    ``ignition_time`` is the padded (P,) arrival-time field [s]. Returns the
    padded indices that burnt out. Cost grows with the number of burning cells.
    """
    done = ignition_time[cells.burning] + burn_duration <= now
    out = cells.burning[done]
    cells.state[out] = BURNT
    cells.burning = cells.burning[~done]
    cells.burnt_count += int(out.size)
    return out


def fringe(cells: Cells, band: np.ndarray, offsets: np.ndarray) -> np.ndarray:
    """Padded indices of the fringe: burning cells with an unburnt neighbour (sorted).

    Neighbours are the spread stencil's ``offsets``. Every unburnt neighbour
    of a burning cell is in the front's ``band`` (padded indices), so the
    fringe is found from the band alone: cost grows with the front's length.
    """
    around = np.unique((band[:, None] + offsets[None, :]).ravel())
    return around[cells.state[around] == BURNING]
