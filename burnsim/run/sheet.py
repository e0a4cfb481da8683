"""The deforming sheet's part of a step: heat, pyrolysis, D, forces, integration, FFD.

Each function does one process of DESIGN.md §1 on the model and state;
:func:`deform` calls them in the order of the data flow of DESIGN.md §3.
"""

from __future__ import annotations

import math

import numpy as np

from burnsim.fire import heat, particles, spread
from burnsim.run.metrics import LIVE_SPRING
from burnsim.run.model import Model
from burnsim.run.state import LatticeState, State
from burnsim.shell import contact, deformation, ffd, forces, materials, melek
from burnsim.shell.integrators import (
    Dynamics,
    auto_substeps,
    explicit_step,
    implicit_step,
    symplectic_step,
)
from burnsim.shell.lattice import LatticeModel


def burning_geometry(model: Model, state: State,
                     ls: LatticeState | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Centres (K, 3) [m] and unit normals (K, 3) of the burning cells: on the sheet the
    fire follows, or on the sheet that lattice ``ls`` embeds (a comparison's baseline)."""
    burning = state.cells.burning
    if ls is None or ls is state.lattice:
        return state.centres[burning], state.normals[burning]
    rows, cols = model.grid.from_padded_index(burning)
    lattice = model.lattice
    return ffd.deform_at(*lattice.centre_weights, rows, cols,
                         ls.positions.reshape(lattice.grid_shape()))


def receive_heat_and_pyrolysis(model: Model, state: State, lattices: list[LatticeState],
                               dt: float) -> None:
    """Eqs. (2) and (3): what each vertex of each lattice receives this step.

    The fire particles heat the vertices (``heat_source = "particles"``), or each
    burning cell heats as a point ``flame_height`` above its top face
    (``"flame_points"``). Pyrolysis comes from the cell's top face (where it burns). A cell's
    flame and pyrolysis weigh its area over that of a cell at N = 128, so the
    heat of a scene does not depend on its resolution. Each lattice (ours, and
    Melek's in a comparison) is heated by the burning cells on its own sheet;
    the particles, emitted from the sheet the fire follows, heat both.
    """
    physics = model.lattice.physics
    # One source per burning cell at the paper's resolution: a finer grid's cells weigh less.
    share = model.grid.paper_cell_share()
    for ls in lattices:
        centres, normals = burning_geometry(model, state, ls)
        top_face = heat.flame_points(centres, normals, 0.5 * physics.thickness)
        faces, count = heat.bin_sources(top_face, np.full(len(top_face), share),
                                        physics.heat_bin)
        if physics.heat_source == "particles":
            ls.heat = particles.heat_to_vertices(state.particles, model.particles,
                                                 ls.positions, physics.Ct, physics.dmin, dt)
        else:
            flames = heat.flame_points(top_face, normals, physics.flame_height)
            flames, temperature = heat.bin_sources(
                flames, np.full(len(flames), share * physics.flame_temperature),
                physics.heat_bin)
            ls.heat = heat.heat_received(flames, temperature, ls.positions, physics.Ct,
                                         physics.dmin, dt)
        ls.pyrolysis = heat.pyrolysis_received(faces, ls.positions, physics.Cp, physics.dmin,
                                               dt, count)


def outer_forces(lattice: LatticeModel, ls: LatticeState, time: float,
                 dt: float) -> tuple[np.ndarray, np.ndarray | None]:
    """Gravity, buoyancy and wind (eq. 11 without damping, which the integrators treat)
    (V, 3) [N], and the wind's drag ``-dF/dv`` (V, 3, 3) [kg/s] (None without wind)."""
    physics = lattice.physics
    total = forces.gravity_force(ls.mass, physics.gravity)
    if physics.buoyancy > 0:
        total += forces.buoyancy_force(ls.heat / dt, lattice.vertex_area,
                                       physics.buoyancy, physics.gravity)
    if physics.wind is None:
        return total, None
    gust = 1.0 + physics.gust_amplitude * math.sin(2 * math.pi * time / physics.gust_period)
    wind, drag = forces.wind_force(ls.positions, ls.velocities, lattice.vertex_area,
                                   physics.wind * gust, physics.drag)
    return total + wind, drag


def rotations(lattice: LatticeModel, ls: LatticeState) -> tuple[np.ndarray, np.ndarray]:
    """Eqs. (4)-(6): the face strain difference ``de`` (C,) [1] of this step and the
    line directions (C,) bool (along Y); ``ls.rotation`` keeps the turn D [rad]."""
    physics = lattice.physics
    share = materials.material_share(ls.burnt_per_area, lattice.cells_per_area)
    # Ash does not crumple: D fades with the material left at the couple.
    difference = share[:lattice.couples] * deformation.face_strain_difference(
        ls.heat, ls.pyrolysis, physics.alpha, physics.beta)
    shape = (lattice.ny + 1, lattice.nx + 1)
    ignited = (ls.ignited_per_area / np.maximum(lattice.cells_per_area, 1.0)).reshape(shape)
    along_y = deformation.axis_along_y(ignited).ravel()
    ls.rotation = deformation.turn_angle(difference, along_y, lattice.spacing,
                                         physics.thickness)
    return difference, along_y


def curl(lattice: LatticeModel, ls: LatticeState) -> bool:
    """Eqs. (4)-(6): this step's D becomes rest curvature; False when nothing turned."""
    difference, along_y = rotations(lattice, ls)
    if not difference.any():
        return False
    physics = lattice.physics
    deformation.accumulate_curvature(ls.curvature, difference, along_y, physics.thickness,
                                     physics.max_curvature)
    return True


def curl_rest_shape(lattice: LatticeModel, ls: LatticeState) -> None:
    """Eqs. (4)-(8), ours: the curvature turns into the springs' rest lengths."""
    if curl(lattice, ls):
        ls.rest_length = deformation.rest_lengths(
            ls.curvature, lattice.spring_span, lattice.spring_planar, lattice.spring_rise,
            lattice.spring_height, lattice.spring_direction2)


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


def lose_material(lattice: LatticeModel, ls: LatticeState, dt: float) -> None:
    """Masses and spring weights follow the material left (ramped, never a jump)."""
    physics = lattice.physics
    share = materials.material_share(ls.burnt_per_area, lattice.cells_per_area)
    materials.ramp(ls.mass, materials.target_mass(lattice.vertex_mass, share,
                                                  physics.residual_mass),
                   dt, physics.weakening_time)
    materials.ramp(ls.spring_weight, materials.target_weight(share, lattice.springs),
                   dt, physics.weakening_time)


def dynamics(lattice: LatticeModel, ls: LatticeState) -> Dynamics:
    """The integrators' view of the lattice now."""
    physics = lattice.physics
    inverse = np.where(lattice.pinned, 0.0, 1.0 / ls.mass)
    return Dynamics(mass=ls.mass, inverse_mass=inverse, damping=physics.damping_rate * ls.mass,
                    springs=lattice.springs, stencil=lattice.stencil,
                    rest_length=ls.rest_length,
                    stiffness=lattice.stiffness * ls.spring_weight,
                    ground=physics.ground, stretch_limit=physics.stretch_limit,
                    stretch_passes=physics.stretch_passes,
                    live_springs=ls.spring_weight >= LIVE_SPRING)


def touching_candidates(lattice: LatticeModel, ls: LatticeState) -> np.ndarray:
    """The couple pairs (K, 2) that may touch in this step (:mod:`burnsim.shell.contact`)."""
    couples = lattice.couples
    mid = 0.5 * (ls.positions[:couples] + ls.positions[couples:])
    rest_mid = 0.5 * (lattice.rest[:couples] + lattice.rest[couples:])
    return contact.candidate_pairs(mid, rest_mid, lattice.physics.contact_distance)


def integrate(lattice: LatticeModel, ls: LatticeState, external: np.ndarray, dt: float,
              drag: np.ndarray | None = None) -> None:
    """Advance positions and velocities by ``dt`` with the configured scheme; ``drag``
    (V, 3, 3) [kg/s], the outer forces' ``-dF/dv``, is taken implicitly by ``implicit``."""
    physics = lattice.physics
    dyn = dynamics(lattice, ls)
    dyn.drag_blocks = drag
    if physics.contact_distance is not None:
        dyn.contact_pairs = touching_candidates(lattice, ls)
        dyn.contact_distance = physics.contact_distance
    if physics.scheme == "explicit":
        explicit_step(ls.positions, ls.velocities, external, dyn, dt)
    elif physics.scheme == "implicit":
        implicit_step(ls.solver, ls.positions, ls.velocities, external, dyn, dt)
    else:
        substeps = physics.substeps or auto_substeps(dyn, dt, physics.max_substeps,
                                                     ls.positions, physics.step_fraction,
                                                     ls.frequency_mode)
        symplectic_step(ls.positions, ls.velocities, external, dyn, dt, substeps)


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


def step_ours(lattice: LatticeModel, ls: LatticeState, time: float, dt: float) -> None:
    """Ours: curl into the rest shape, forces, material loss, integration."""
    curl_rest_shape(lattice, ls)
    external, drag = outer_forces(lattice, ls, time, dt)
    lose_material(lattice, ls, dt)
    integrate(lattice, ls, external, dt, drag)


def step_melek(model: Model, ls: LatticeState, dt: float) -> None:
    """Melek's: the chain of rigid folds, nothing else (material loss for the metrics)."""
    melek_chain(model, ls, dt)
    lose_material(model.lattice, ls, dt)


def deform(model: Model, state: State, ignited: np.ndarray, burnt: np.ndarray,
           dt: float) -> None:
    """The lattices' part of one step, after the fire has moved."""
    lattice = model.lattice
    lattices = [ls for ls in (state.lattice, state.baseline) if ls is not None]
    for ls in lattices:
        materials.count_in_areas(ls.ignited_per_area, lattice.area_of_cell,
                                 lattice.area_weight, ignited)
        materials.count_in_areas(ls.burnt_per_area, lattice.area_of_cell,
                                 lattice.area_weight, burnt)
    receive_heat_and_pyrolysis(model, state, lattices, dt)
    if lattice.physics.model == "melek":
        step_melek(model, state.lattice, dt)
    else:
        step_ours(lattice, state.lattice, state.time, dt)
    if state.baseline is not None:
        step_melek(model, state.baseline, dt)
    embed_sheet(model, state)
