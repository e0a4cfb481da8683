"""Observables: pure functions of (model, state), shared by tests, benchmarks and recordings."""

from __future__ import annotations

import math
from collections.abc import Callable

from burnsim import cells
from burnsim.model import Model
from burnsim.state import State

Metric = Callable[[Model, State], float]


def burnt_fraction(model: Model, state: State) -> float:
    """Share of cells burnt [1]."""
    return state.cells.burnt_count / model.grid.size


def burning_fraction(model: Model, state: State) -> float:
    """Share of cells burning [1]."""
    return state.cells.burning.size / model.grid.size


def ignited_fraction(model: Model, state: State) -> float:
    """Share of cells that have caught fire, burning or burnt [1]."""
    return (state.cells.burnt_count + state.cells.burning.size) / model.grid.size


def fringe_length(model: Model, state: State) -> float:
    """Fringe cells times the cell size [m]: the length of the burning edge."""
    return cells.fringe(state.cells, state.front.band, model.kernel.offsets).size * (
        model.grid.spacing)


def front_radius(model: Model, state: State) -> float:
    """Radius [m] of the disk with the ignited area, ``sqrt(A / pi)`` (one point source)."""
    area = (state.cells.burnt_count + state.cells.burning.size) * model.grid.spacing**2
    return math.sqrt(area / math.pi)


def scene_metrics(model: Model) -> dict[str, Metric]:
    """The metrics that are defined for this scene, by name."""
    chosen: dict[str, Metric] = {
        "burnt_fraction": burnt_fraction,
        "burning_fraction": burning_fraction,
        "ignited_fraction": ignited_fraction,
        "fringe_length": fringe_length,
    }
    if model.point_source is not None:
        chosen["front_radius"] = front_radius
    return chosen
