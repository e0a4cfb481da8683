"""Cell states: unburnt, burning, burnt, and the fringe (paper §3.1).

Arrays are padded flat (:mod:`burnsim.fire.grid`); the border holds ``OUTSIDE``.
Work per step follows the burning cells, never the whole grid.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from burnsim.fire.grid import Grid

UNBURNT, BURNING, BURNT, OUTSIDE = 0, 1, 2, 3
STATE_NAMES = {UNBURNT: "unburnt", BURNING: "burning", BURNT: "burnt"}


@dataclass
class Cells:
    """State of every cell.

    Attributes:
        state: (P,) uint8 — UNBURNT / BURNING / BURNT, OUTSIDE on the border.
        order: (P,) int64 — padded indices of the cells that caught fire, in order of
            arrival time (the first ``ignited_count`` entries; the rest unused). The
            first ``burnt_count`` of them have burnt out, the ones after burn.
        ignited_count: cells that caught fire so far.
        burnt_count: cells burnt out so far.
    """

    state: np.ndarray
    order: np.ndarray
    ignited_count: int = 0
    burnt_count: int = 0

    @classmethod
    def unburnt(cls, grid: Grid) -> Cells:
        state = grid.pad(np.zeros((grid.rows, grid.cols), np.uint8), OUTSIDE)
        return cls(state, np.empty(state.size, np.int64))

    @property
    def burning(self) -> np.ndarray:
        """(B,) int64 — padded indices of the burning cells, in order of arrival (a view)."""
        return self.order[self.burnt_count:self.ignited_count]


def ignite(cells: Cells, index: np.ndarray, arrival: np.ndarray) -> None:
    """Cells ``index`` (padded) start burning; ``arrival`` is the padded (P,) arrival-time
    field [s]. They are kept in order of arrival: one step's are sorted, and their times
    are no earlier than the last step's (the front sets none before its step began)."""
    index = index[np.argsort(arrival[index], kind="stable")]
    cells.state[index] = BURNING
    cells.order[cells.ignited_count:cells.ignited_count + index.size] = index
    cells.ignited_count += int(index.size)


def burn_out(cells: Cells, ignition_time: np.ndarray, burn_duration: float,
             now: float) -> np.ndarray:
    """Burning cells whose ``ignition_time + burn_duration <= now`` [s] become burnt.

    ``ignition_time`` is the padded (P,) arrival-time field [s]. Returns the
    padded indices that burnt out. The burning cells are in order of arrival, so
    these are the first of them, found by bisection: the cost grows with the cells
    that burn out, not with those that burn.
    """
    low, high = cells.burnt_count, cells.ignited_count  # the first not done is in [low, high]
    while low < high:
        middle = (low + high) // 2
        if ignition_time[cells.order[middle]] + burn_duration <= now:
            low = middle + 1
        else:
            high = middle
    out = cells.order[cells.burnt_count:low]
    cells.state[out] = BURNT
    cells.burnt_count = low
    return out


class StepBurn(NamedTuple):
    """The cells that burned during a step, and for how long (:func:`burnt_within_step`).

    Attributes:
        index: (K,) int64 — their padded indices, in order of arrival.
        duration: (K,) float64 [s] — how long each burned within the step: all of it,
            or less for a cell that caught fire or burnt out within it.
    """

    index: np.ndarray
    duration: np.ndarray


def burnt_within_step(cells: Cells, burnt: np.ndarray, ignition_time: np.ndarray,
                      burn_duration: float, now: float, dt: float) -> StepBurn:
    """The cells that burned during the step ``(now - dt, now]`` [s], and for how long.

    They are the cells burning at ``now`` and the ``burnt`` ones (:func:`burn_out`'s
    return for this step), which burnt out within it; together they follow one another
    in ``cells.order``. Each burned from ``max(now - dt, ignition_time)`` to
    ``min(now, ignition_time + burn_duration)`` (``ignition_time`` the padded (P,)
    arrival-time field [s]).
    """
    index = cells.order[cells.burnt_count - burnt.size:cells.ignited_count]
    arrival = ignition_time[index]
    return StepBurn(index, np.minimum(now, arrival + burn_duration)
                    - np.maximum(now - dt, arrival))


def fringe(cells: Cells, band: np.ndarray, offsets: np.ndarray) -> np.ndarray:
    """Padded indices of the fringe: burning cells with an unburnt neighbour (sorted).

    Neighbours are the spread stencil's ``offsets``. Every unburnt neighbour
    of a burning cell is in the front's ``band`` (padded indices), so the
    fringe is found from the band alone: cost grows with the front's length.
    """
    around = np.unique((band[:, None] + offsets[None, :]).ravel())
    return around[cells.state[around] == BURNING]
