"""What a run changes, step by step (the lattice's part is :mod:`burnsim.shell.state`'s)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from burnsim.fire import spread
from burnsim.fire.cells import Cells
from burnsim.fire.particles import Particles
from burnsim.run.model import Model
from burnsim.shell.state import LatticeState


@dataclass
class State:
    """The evolving part of a run.

    Attributes:
        step: steps taken.
        time: simulated time [s].
        front: arrival times, ignited cells and band (padded flat).
        cells: cell states (padded flat).
        centres: (P, 3) float64 [m] current cell centres, padded flat.
        normals: (P, 3) float64 current unit cell normals, padded flat.
        slowness: (P,) float64 [s/m] current 1 / V per cell (eq. 1), inf on the border.
        next_source: index into ``model.sources`` of the next source to start.
        lattice: the lattice's evolving part, or None for a flat sheet; the fire
            follows it.
        baseline: the Melek lattice stepped beside ours on the same fire, in a
            comparison run (``lattice.model = both``), else None.
        particles: the particle pool, or None for a scene without particles.
        rng: the run's random stream for the processes that draw (particles).
    """

    step: int
    time: float
    front: spread.Front
    cells: Cells
    centres: np.ndarray
    normals: np.ndarray
    slowness: np.ndarray
    next_source: int = 0
    lattice: LatticeState | None = None
    baseline: LatticeState | None = None
    particles: Particles | None = None
    rng: np.random.Generator | None = None


def initial_state(model: Model, rng: np.random.Generator | None = None) -> State:
    """The sheet at rest, unburnt, at t = 0; ``rng`` drives the particles (seeded)."""
    grid = model.grid
    grad2 = spread.slope_squared(model.rest_normals, model.rest_normals)
    speed = spread.spread_speed(model.base_speed, model.Cv, grad2)
    return State(
        step=0,
        time=0.0,
        front=spread.Front.empty(grid),
        cells=Cells.unburnt(grid),
        centres=grid.pad(model.rest_centres, 0.0),
        normals=grid.pad(model.rest_normals, 0.0),
        slowness=grid.pad(spread.slowness_of(speed), np.inf),
        lattice=None if model.lattice is None else LatticeState.at_rest(model.lattice),
        baseline=(LatticeState.at_rest(model.lattice) if model.lattice is not None
                  and model.lattice.physics.model == "both" else None),
        particles=None if model.particles is None else Particles.empty(model.particles.capacity),
        rng=rng if rng is not None else np.random.default_rng(0),
    )
