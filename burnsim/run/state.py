"""What a run changes, step by step."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from burnsim.fire import spread
from burnsim.fire.cells import Cells
from burnsim.fire.particles import Particles
from burnsim.run.model import Model
from burnsim.shell.implicit import ImplicitSolver
from burnsim.shell.lattice import LatticeModel


def make_solver(lattice: LatticeModel, count: int) -> ImplicitSolver | None:
    """The stateful solver of the lattice's scheme, or None for the stateless ones."""
    physics = lattice.physics
    if physics.scheme == "implicit":
        return ImplicitSolver(physics.tolerance, physics.max_iterations, physics.refactor_after)
    return None


@dataclass
class LatticeState:
    """The evolving lattice (V vertices, S springs, C couples).

    Attributes:
        positions: (V, 3) float64 [m].
        velocities: (V, 3) float64 [m/s].
        rest_length: (S,) float64 [m] of the rest shape, curled by the fire (eqs. 4-8).
        curvature: (C, 2) float64 [1/m] rest curvature of each couple, bending in the
            x-z and y-z planes, accumulated from D.
        mass: (V,) float64 [kg], falling as the material burns away.
        spring_weight: (S,) float64 in [0, 1], stiffness share left.
        ignited_per_area: (C,) float64 cells of each area that caught fire.
        burnt_per_area: (C,) float64 cells of each area burnt out.
        heat: (V,) float64 heat received in the last step, eq. (2).
        pyrolysis: (V,) float64 pyrolysis received in the last step, eq. (3).
        rotation: (C,) float64 [rad] the turn D of the last step, eq. (6).
        solver: the implicit solver (its factorisation), when that
            scheme is used.
        frequency_mode: (V, 3) float64 [1], the lattice's highest mode as last found by
            power iteration (symplectic substeps); zero until the first step.
    """

    positions: np.ndarray
    velocities: np.ndarray
    rest_length: np.ndarray
    mass: np.ndarray
    spring_weight: np.ndarray
    ignited_per_area: np.ndarray
    burnt_per_area: np.ndarray
    heat: np.ndarray
    pyrolysis: np.ndarray
    rotation: np.ndarray
    curvature: np.ndarray
    solver: ImplicitSolver | None
    frequency_mode: np.ndarray

    @classmethod
    def at_rest(cls, lattice: LatticeModel) -> LatticeState:
        count, couples = len(lattice.rest), lattice.couples
        solver = make_solver(lattice, count)
        return cls(lattice.rest.copy(), np.zeros((count, 3)), lattice.rest_length.copy(),
                   lattice.vertex_mass.copy(), np.ones(len(lattice.springs)),
                   np.zeros(couples), np.zeros(couples), np.zeros(count), np.zeros(count),
                   np.zeros(couples), np.zeros((couples, 2)), solver, np.zeros((count, 3)))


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
