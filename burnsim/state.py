"""What a run changes, step by step."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from burnsim import spread
from burnsim.cells import Cells
from burnsim.model import Model


@dataclass
class State:
    """The evolving part of a run.

    Attributes:
        step: steps taken.
        time: simulated time [s].
        front: arrival times, ignited cells and band (padded flat).
        cells: cell states (padded flat).
        centres: (P, 3) float64 [m] current cell centres, padded flat.
        slowness: (P,) float64 [s/m] current 1 / V per cell (eq. 1), inf on the border.
        next_source: index into ``model.sources`` of the next source to start.
    """

    step: int
    time: float
    front: spread.Front
    cells: Cells
    centres: np.ndarray
    slowness: np.ndarray
    next_source: int = 0


def initial_state(model: Model) -> State:
    """The sheet at rest, unburnt, at t = 0."""
    grid = model.grid
    grad2 = spread.slope_squared(model.rest_normals, model.rest_normals)
    speed = spread.spread_speed(model.base_speed, model.Cv, grad2)
    return State(
        step=0,
        time=0.0,
        front=spread.Front.empty(grid),
        cells=Cells.unburnt(grid),
        centres=grid.pad(model.rest_centres, 0.0),
        slowness=grid.pad(spread.slowness_of(speed), np.inf),
    )
