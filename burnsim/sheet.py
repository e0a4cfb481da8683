"""The deforming sheet's part of a step: heat, pyrolysis, D, forces, integration, FFD.

Each function does one process of DESIGN.md §1 on the model and state;
:func:`deform` calls them in the order of the data flow of DESIGN.md §3.
"""

from __future__ import annotations

import math

import numpy as np

from burnsim import deformation, ffd, forces, heat, materials, melek, particles, spread
from burnsim.integrators import Dynamics, auto_substeps, explicit_step, symplectic_step
from burnsim.lattice import LatticeModel
from burnsim.metrics import LIVE_SPRING
from burnsim.model import Model
from burnsim.state import LatticeState, State


def burning_geometry(model: Model, state: State) -> tuple[np.ndarray, np.ndarray]:
    """Centres (K, 3) [m] and unit normals (K, 3) of the burning cells."""
    burning = state.cells.burning
    return state.centres[burning], state.normals[burning]


def receive_heat_and_pyrolysis(model: Model, state: State, lattices: list[LatticeState],
                               dt: float) -> None:
    """Eqs. (2) and (3): what each vertex of each lattice receives this step.

    The fire particles heat the vertices when the scene has them; without
    particles a burning cell heats as a point ``flame_height`` above its top
    face. Pyrolysis comes from the cell's top face (where it burns). Every
    lattice (ours, and Melek's in a comparison) sees the same sources.
    """
    physics = model.lattice.physics
    centres, normals = burning_geometry(model, state)
    top_face = heat.flame_points(centres, normals, 0.5 * physics.thickness)
    faces, count = heat.bin_sources(top_face, np.ones(len(top_face)), physics.heat_bin)
    if model.particles is None:
        flames = heat.flame_points(top_face, normals, physics.flame_height)
        flames, temperature = heat.bin_sources(
            flames, np.full(len(flames), physics.flame_temperature), physics.heat_bin)
    for ls in lattices:
        if model.particles is not None:
            ls.heat = particles.heat_to_vertices(state.particles, model.particles,
                                                 ls.positions, physics.Ct, physics.dmin, dt)
        else:
            ls.heat = heat.heat_received(flames, temperature, ls.positions, physics.Ct,
                                         physics.dmin, dt)
        ls.pyrolysis = heat.pyrolysis_received(faces, ls.positions, physics.Cp, physics.dmin,
                                               dt, count)


def outer_forces(lattice: LatticeModel, ls: LatticeState, time: float, dt: float) -> np.ndarray:
    """Gravity, buoyancy and wind (eq. 11 without damping, which the integrators treat)."""
    physics = lattice.physics
    total = forces.gravity_force(ls.mass, physics.gravity)
    if physics.buoyancy > 0:
        total += forces.buoyancy_force(ls.heat / dt, physics.buoyancy, physics.gravity)
    if physics.wind is not None:
        gust = 1.0 + physics.gust_amplitude * math.sin(2 * math.pi * time / physics.gust_period)
        total += forces.wind_force(ls.positions, ls.velocities, lattice.vertex_area,
                                   physics.wind * gust, physics.drag)
    return total


def rotations(lattice: LatticeModel, ls: LatticeState, dt: float) -> np.ndarray | None:
    """Eqs. (4)-(6): D per couple (stored in ``ls.rotation``) and the line directions
    ``(ny + 1, nx + 1)`` bool; None when nothing turns this step."""
    physics = lattice.physics
    share = materials.material_share(ls.burnt_per_area, lattice.cells_per_area)
    # Ash does not crumple: D fades with the material left at the couple.
    ls.rotation = share[:lattice.couples] * deformation.couple_deformation(
        ls.heat, ls.pyrolysis, physics.alpha, physics.beta, dt)
    if not ls.rotation.any():
        return None
    shape = (lattice.ny + 1, lattice.nx + 1)
    ignited = (ls.ignited_per_area / np.maximum(lattice.cells_per_area, 1.0)).reshape(shape)
    return deformation.axis_along_y(ignited)


def crumple(lattice: LatticeModel, ls: LatticeState, dt: float) -> None:
    """Eqs. (4)-(8), ours: D turns the adjacent couples; they move by the crumple
    force's displacement over the step (in place)."""
    along_y = rotations(lattice, ls, dt)
    if along_y is None:
        return
    grid_shape = lattice.grid_shape()
    moved = deformation.crumple_displacements(
        ls.positions.reshape(grid_shape), ls.rotation.reshape(grid_shape[1:3]), along_y,
        ls.mass.reshape(grid_shape[:3]))
    ls.positions += np.where(lattice.pinned[:, None], 0.0, moved.reshape(-1, 3))


def melek_turn(lattice: LatticeModel, ls: LatticeState, dt: float) -> None:
    """The Melek baseline: D turns the whole far side of every line rigidly (in place)."""
    along_y = rotations(lattice, ls, dt)
    if along_y is None:
        return
    grid_shape = lattice.grid_shape()
    moved = melek.far_side_displacements(ls.positions.reshape(grid_shape),
                                         ls.rotation.reshape(grid_shape[1:3]), along_y)
    ls.positions += np.where(lattice.pinned[:, None], 0.0, moved.reshape(-1, 3))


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
                    springs=lattice.springs, rest_length=ls.rest_length,
                    stiffness=lattice.stiffness * ls.spring_weight,
                    couples=(lattice.ny + 1, lattice.nx + 1), thickness=physics.thickness,
                    ground=physics.ground, stretch_limit=physics.stretch_limit,
                    live_springs=ls.spring_weight >= LIVE_SPRING)


def integrate(lattice: LatticeModel, ls: LatticeState, external: np.ndarray, dt: float) -> None:
    """Advance positions and velocities by ``dt`` with the configured scheme."""
    physics = lattice.physics
    dyn = dynamics(lattice, ls)
    if physics.scheme == "explicit":
        explicit_step(ls.positions, ls.velocities, external, dyn, dt)
    elif physics.scheme == "projective":
        ls.solver.step(ls.positions, ls.velocities, external, dyn, dt, physics.iterations)
    else:
        substeps = physics.substeps or auto_substeps(dyn, dt, physics.max_substeps)
        symplectic_step(ls.positions, ls.velocities, external, dyn, dt, substeps)


def keep_curls(lattice: LatticeModel, ls: LatticeState, dt: float) -> None:
    """Plastic flow of the springs in areas that caught fire or are turning (pyrolysis
    changes the material where the heat bends it)."""
    ignited = ls.ignited_per_area / np.maximum(lattice.cells_per_area, 1.0)
    turning = np.abs(ls.rotation) / (deformation.MAX_ROTATION_RATE * dt)
    share = np.tile(np.clip(np.maximum(ignited, turning), 0.0, 1.0), 2)
    plastic = np.maximum(share[lattice.springs[:, 0]], share[lattice.springs[:, 1]])
    length = np.linalg.norm(ls.positions[lattice.springs[:, 1]]
                            - ls.positions[lattice.springs[:, 0]], axis=1)
    materials.relax_rest_lengths(ls.rest_length, length, plastic,
                                 lattice.physics.plasticity, dt)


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
    """Ours: crumple, forces, material loss, integration, plastic flow."""
    crumple(lattice, ls, dt)
    external = outer_forces(lattice, ls, time, dt)
    lose_material(lattice, ls, dt)
    integrate(lattice, ls, external, dt)
    keep_curls(lattice, ls, dt)


def step_melek(lattice: LatticeModel, ls: LatticeState, dt: float) -> None:
    """Melek's: rigid turns of the far sides, nothing else (material loss for the metrics)."""
    melek_turn(lattice, ls, dt)
    lose_material(lattice, ls, dt)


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
        step_melek(lattice, state.lattice, dt)
    else:
        step_ours(lattice, state.lattice, state.time, dt)
    if state.baseline is not None:
        step_melek(lattice, state.baseline, dt)
    embed_sheet(model, state)
