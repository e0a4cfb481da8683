"""One simulation step: the processes of docs/design.md §1, in order."""

from __future__ import annotations

import numpy as np

from burnsim.errors import NonFiniteStateError
from burnsim.fire import cells, ignition, particles, spread
from burnsim.run import coupling
from burnsim.run.model import Model
from burnsim.run.state import State
from burnsim.shell.solvers import Solver


def start_sources(model: Model, state: State, until: float) -> None:
    """Ignition sources whose start time is at most ``until`` [s] give the front its start."""
    while (state.next_source < len(model.sources)
           and model.sources[state.next_source].start <= until):
        source = model.sources[state.next_source]
        state.front.add_seeds(*ignition.source_seeds(source, model.grid, state.centres,
                                                     state.slowness, model.start_radius))
        state.next_source += 1


def check_finite(model: Model, state: State) -> None:
    """Stop with where and when, if the lattice went non-finite."""
    ls = state.lattice
    if ls is None:
        return
    for name, values in (("lattice positions", ls.positions),
                         ("lattice velocities", ls.velocities)):
        bad = ~np.isfinite(values).all(axis=1)
        if bad.any():
            vertex = int(np.flatnonzero(bad)[0])
            per_layer = (model.lattice.nx + 1) * (model.lattice.ny + 1)
            layer, couple = divmod(vertex, per_layer)
            j, i = divmod(couple, model.lattice.nx + 1)
            raise NonFiniteStateError(
                name, state.step, state.time,
                f"first at vertex (i={i}, j={j}) of the {('bottom', 'top')[layer]} layer "
                f"({int(bad.sum())} vertices); try a smaller dt or a stable integrator")


def flames(model: Model, state: State, burned: cells.StepBurn, dt: float) -> None:
    """Fire particles at the step's end: those alive moved and cooled over the step, then
    those born within it emitted from the faces of the cells that ``burned`` in it (a
    flat sheet's cells, or the lattice's :func:`~burnsim.run.coupling.burning_faces`) at
    their own ages within it, each face for the time its cell burned in it.

    In that order a particle's age at the step's end is the time since its birth, so the
    heat taken then (eq. 2, over the step) samples every age of a particle's life, its
    first step's too. Emitted before the move, the newborn particles were a step older
    than their birth, and the hottest, nearest moment of each particle's life went
    unheated: hard-paper's sheet then took 25% more heat in its first 3 s at half the dt."""
    spec, pool = model.particles, state.particles
    particles.move(pool, spec, model.gravity, model.wind, dt)
    particles.cool(pool, spec, dt)
    centres, normals = coupling.burning_geometry(model, state, burned.index)
    face_share, burning_time = None, burned.duration
    if model.lattice is not None:
        centres, normals, face_share, cell = coupling.lattice_burning_faces(
            model.lattice.physics, centres, normals)
        burning_time = burning_time[cell]
    particles.emit(pool, spec, centres, normals, model.grid.spacing, burning_time, dt,
                   state.rng, model.gravity, model.wind, model.grid.paper_cell_share(),
                   face_share)


def step(model: Model, state: State, solver: Solver | None = None) -> None:
    """Advance ``state`` by one time step ``model.dt``; ``solver`` steps the lattice
    (:func:`burnsim.run.model.lattice_solver`, built once per run; a flat sheet and
    Melek's take none)."""
    until = (state.step + 1) * model.dt  # not accumulated: no drift over many steps
    start_sources(model, state, until)
    ignited = spread.advance(state.front, model.kernel, state.centres, state.slowness, until,
                             since=state.time)
    cells.ignite(state.cells, ignited, state.front.arrival)
    burnt = cells.burn_out(state.cells, state.front.arrival, model.burn_duration, until)
    burned = cells.burnt_within_step(state.cells, burnt, state.front.arrival,
                                     model.burn_duration, until, model.dt)
    state.step += 1
    state.time = until
    if model.particles is not None:
        flames(model, state, burned, model.dt)
    if model.lattice is not None:
        coupling.deform(model, state, solver, ignited, burnt, burned, model.dt)
        check_finite(model, state)
