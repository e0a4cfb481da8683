"""Observables: pure functions of (model, state), shared by tests, benchmarks and recordings."""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np

from burnsim import cells
from burnsim.forces import spring_strain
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


#: Strain above which a spring counts as overstretched [1].
OVERSTRETCH = 0.10
#: Springs with less material left than this are not counted in strain statistics.
LIVE_SPRING = 0.5


def live_strain(model: Model, state: State, corner: bool = False) -> np.ndarray:
    """Strain ``(l - l0) / l0`` [1] against the initial rest length, of the springs that
    still have material (optionally only the corner springs)."""
    lattice, ls = model.lattice, state.lattice
    strain = spring_strain(ls.positions, lattice.springs, lattice.rest_length)
    keep = ls.spring_weight >= LIVE_SPRING
    if corner:
        keep &= lattice.corner
    return strain[keep]


def _or_zero(values: np.ndarray, reduce: Callable[[np.ndarray], float]) -> float:
    return float(reduce(values)) if values.size else 0.0


def strain_max(model: Model, state: State) -> float:
    """Largest spring strain [1]."""
    return _or_zero(live_strain(model, state), np.max)


def strain_mean(model: Model, state: State) -> float:
    """Mean absolute spring strain [1]."""
    return _or_zero(np.abs(live_strain(model, state)), np.mean)


def strain_p95(model: Model, state: State) -> float:
    """95th percentile of the absolute spring strain [1]."""
    return _or_zero(np.abs(live_strain(model, state)), lambda a: np.percentile(a, 95))


def overstretched(model: Model, state: State) -> float:
    """Share of springs strained past 10% [1]."""
    return _or_zero(live_strain(model, state) > OVERSTRETCH, np.mean)


def corner_strain_max(model: Model, state: State) -> float:
    """Largest strain among the springs in the four corner quarter-squares [1]."""
    return _or_zero(live_strain(model, state, corner=True), np.max)


def corner_overstretched(model: Model, state: State) -> float:
    """Share of the corner springs strained past 10% [1]."""
    return _or_zero(live_strain(model, state, corner=True) > OVERSTRETCH, np.mean)


def kinetic_energy(model: Model, state: State) -> float:
    """Kinetic energy of the lattice ``sum m v^2 / 2`` [J]."""
    ls = state.lattice
    return float(0.5 * np.sum(ls.mass * np.sum(ls.velocities**2, axis=1)))


def _normal_displacement(model: Model, state: State) -> np.ndarray:
    moved = model.grid.unpad(state.centres) - model.rest_centres
    return np.sum(moved * model.rest_normals, axis=-1)


def max_out_of_plane(model: Model, state: State) -> float:
    """Largest displacement of a cell centre along its rest normal, either way [m]."""
    return float(np.max(np.abs(_normal_displacement(model, state))))


def mean_height(model: Model, state: State) -> float:
    """Mean displacement of the cell centres along the rest normal [m]."""
    return float(np.mean(_normal_displacement(model, state)))


LATTICE_METRICS: dict[str, Metric] = {
    "strain_max": strain_max,
    "strain_mean": strain_mean,
    "strain_p95": strain_p95,
    "overstretched": overstretched,
    "corner_strain_max": corner_strain_max,
    "corner_overstretched": corner_overstretched,
    "kinetic_energy": kinetic_energy,
    "max_out_of_plane": max_out_of_plane,
    "mean_height": mean_height,
}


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
    if model.lattice is not None:
        chosen.update(LATTICE_METRICS)
    return chosen
