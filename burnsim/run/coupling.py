"""Where the fire and the lattice meet in a step: heat and pyrolysis, the lattice's own
step, the Melek baseline, and the sheet embedded back in the lattice (FFD).

Each function does one process of docs/design.md §1 on the model and state;
:func:`deform` calls them in the order of the data flow of docs/design.md §3. The
lattice's own processes (curl, forces, integration) are :mod:`burnsim.shell.step`'s.
"""

from __future__ import annotations

import numpy as np

from burnsim.fire import cells, heat, particles, spread
from burnsim.run.model import Model
from burnsim.run.state import State
from burnsim.shell import burnout, ffd, melek
from burnsim.shell.lattice import Physics
from burnsim.shell.solvers import Solver
from burnsim.shell.state import LatticeState
from burnsim.shell.step import curl, lose_material, step_lattice


def burning_geometry(model: Model, state: State, burning: np.ndarray,
                     ls: LatticeState | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Centres (K, 3) [m] and unit normals (K, 3) of cells ``burning`` (padded (K,)): on
    the sheet the fire follows, or on the sheet that lattice ``ls`` embeds (a comparison's
    baseline)."""
    if ls is None or ls is state.lattice:
        return state.centres[burning], state.normals[burning]
    rows, cols = model.grid.from_padded_index(burning)
    lattice = model.lattice
    return ffd.deform_at(*lattice.centre_weights, rows, cols,
                         ls.positions.reshape(lattice.grid_shape()))


def burning_faces(centres: np.ndarray, normals: np.ndarray, half_thickness: float,
                  ground: float | None, quench_distance: float,
                  top_only: bool = False
                  ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """The faces of the burning cells (centres and unit normals (K, 3)) that burn: points on
    them (F, 3) [m], their outward unit normals (F, 3), each face's share (F,) [1] of its
    cell's fire, and its cell (F,) int64 (an index into the K).

    A cell has a top face, ``half_thickness`` [m] along its normal, and a bottom face the
    same distance against it, facing away. Each burns, except a face that faces the
    ground (height ``ground`` [m] along z) from closer than ``quench_distance`` [m]: the
    ground keeps the air from it. So a sheet lying on a table burns on its top, and a hung
    sheet, or a flap curled up off the table, on both faces. A cell burning on both faces
    splits its fire between them, half each: its fuel burns once. Top faces come first.
    ``top_only``: the top faces alone, each with its cell's whole fire (the paper's flames).
    """
    sides = np.array([1.0, -1.0])[:, None, None]
    points = centres[None] + sides * half_thickness * normals[None]  # (2, K, 3)
    facing = sides * normals[None]
    burns = np.ones(points.shape[:2], bool)
    burns[1] = not top_only
    if ground is not None:
        burns &= ~((points[..., 2] - ground < quench_distance) & (facing[..., 2] < 0.0))
    share = burns / np.maximum(burns.sum(axis=0), 1)
    keep = burns.ravel()
    cell = np.tile(np.arange(len(centres)), 2)[keep]
    return (points.reshape(-1, 3)[keep], facing.reshape(-1, 3)[keep],
            share.ravel()[keep], cell)


def lattice_burning_faces(physics: Physics, centres: np.ndarray, normals: np.ndarray
                          ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """:func:`burning_faces` of the burning cells on a lattice of ``physics``
    (:class:`burnsim.shell.lattice.Physics`): its thickness, ground and faces' setting."""
    return burning_faces(centres, normals, 0.5 * physics.thickness, physics.ground,
                         physics.quench_distance, physics.burning_faces == "top")


def receive_heat_and_pyrolysis(model: Model, state: State, lattices: list[LatticeState],
                               burned: cells.StepBurn, dt: float) -> None:
    """Eqs. (2) and (3): what each vertex of each lattice receives this step.

    The fire particles heat the vertices (``heat_source = "particles"``), or each
    burning face heats as a point ``flame_height`` off it (``"flame_points"``).
    Pyrolysis comes from the burning faces (:func:`burning_faces`: a cell's top, and its
    bottom where that is off the ground, each with its share of the cell's fire), so the
    face nearer more fire chars and shrinks more, and a sheet burning alike on both faces
    does not curl. A cell's flame and pyrolysis weigh its area over that of a cell at
    N = 128, so the heat of a scene does not depend on its resolution. Each lattice (ours,
    and Melek's in a comparison) is heated by the burning cells on its own sheet; the
    particles, emitted from the sheet the fire follows, heat both. The cells that
    ``burned`` in the step give their flames and pyrolysis for the share of it they
    burned, so a cell that catches fire or burns out within a step counts for the time it
    burned, at any ``dt``.
    """
    physics = model.lattice.physics
    # One source per burning cell at the paper's resolution: a finer grid's cells weigh less.
    share = model.grid.paper_cell_share()
    for ls in lattices:
        centres, normals = burning_geometry(model, state, burned.index, ls)
        points, facing, face_share, cell = lattice_burning_faces(physics, centres, normals)
        weight = share * face_share * burned.duration[cell] / dt
        faces, count = heat.bin_sources(points, weight, physics.heat_bin)
        if physics.heat_source == "particles":
            ls.heat = particles.heat_to_vertices(state.particles, model.particles,
                                                 ls.positions, physics.Ct, physics.dmin, dt)
        else:
            flames = heat.flame_points(points, facing, physics.flame_height)
            flames, temperature = heat.bin_sources(
                flames, weight * physics.flame_temperature, physics.heat_bin)
            ls.heat = heat.heat_received(flames, temperature, ls.positions, physics.Ct,
                                         physics.dmin, dt)
        ls.pyrolysis = heat.pyrolysis_received(faces, ls.positions, physics.Cp, physics.dmin,
                                               dt, count)


def melek_chain(model: Model, ls: LatticeState, dt: float) -> None:
    """The Melek baseline: the lattice rebuilt from rest by the chain of exact folds."""
    if not curl(model.lattice, ls):
        ls.velocities[:] = 0.0  # a kinematic sheet that nothing turns stands still
        return
    lattice = model.lattice
    shape = lattice.grid_shape()
    origin = melek.chain_origin(melek.source_point(model.sources[0], model.grid.spacing),
                                lattice.nx, lattice.ny, model.grid.cols * model.grid.spacing)
    folded = melek.chain_lattice(lattice.rest.reshape(shape), ls.curvature.reshape(
        shape[1], shape[2], 2), lattice.spacing, origin, lattice.physics.ground)
    moved = np.where(lattice.pinned[:, None], lattice.rest, folded.reshape(-1, 3))
    ls.velocities = (moved - ls.positions) / dt
    ls.positions = moved


def embed_sheet(model: Model, state: State) -> None:
    """FFD: cell centres from the lattice, then eq. (1)'s speed from their slopes."""
    lattice = model.lattice
    centres = ffd.deform(*lattice.centre_weights, state.lattice.positions.reshape(
        lattice.grid_shape()))
    model.grid.unpad(state.centres)[...] = centres
    normals = spread.cell_normals(centres)
    model.grid.unpad(state.normals)[...] = normals
    grad2 = spread.slope_squared(normals, model.rest_normals)
    speed = spread.spread_speed(model.base_speed, model.Cv, grad2)
    model.grid.unpad(state.slowness)[...] = spread.slowness_of(speed)


def step_melek(model: Model, ls: LatticeState, dt: float) -> None:
    """Melek's: the chain of rigid folds, nothing else (material loss for the metrics)."""
    melek_chain(model, ls, dt)
    lose_material(model.lattice, ls, dt)


def deform(model: Model, state: State, solver: Solver | None, ignited: np.ndarray,
           burnt: np.ndarray, burned: cells.StepBurn, dt: float) -> None:
    """The lattices' part of one step, after the fire has moved (the cells ``ignited``,
    ``burnt`` out, and that ``burned`` within it); ``solver`` steps ours (None when ours is
    Melek's, which no solver steps)."""
    lattice = model.lattice
    lattices = [ls for ls in (state.lattice, state.baseline) if ls is not None]
    for ls in lattices:
        burnout.count_in_couples(ls.couple_ignited_cells, lattice.cell_couples,
                                 lattice.cell_couple_weights, ignited)
        burnout.count_in_couples(ls.couple_burnt_cells, lattice.cell_couples,
                                 lattice.cell_couple_weights, burnt)
    receive_heat_and_pyrolysis(model, state, lattices, burned, dt)
    if lattice.physics.model == "melek":
        step_melek(model, state.lattice, dt)
    else:
        step_lattice(lattice, state.lattice, solver, state.time, dt)
    if state.baseline is not None:
        step_melek(model, state.baseline, dt)
    embed_sheet(model, state)
