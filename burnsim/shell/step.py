"""The lattice's own part of a step: curl, outer forces, material loss, integration.

Each function is one process of docs/design.md §1 on the lattice's model and state;
:func:`step_lattice` calls them in order. What couples the lattice to the fire (the heat
it receives, the sheet it embeds) is the run's (:mod:`burnsim.run.coupling`).
"""

from __future__ import annotations

import math

import numpy as np

from burnsim.shell import burnout, contact, deformation, forces
from burnsim.shell.lattice import LatticeModel
from burnsim.shell.solvers import Contacts, Control, Solver
from burnsim.shell.state import LatticeState


def outer_forces(lattice: LatticeModel, ls: LatticeState, time: float, dt: float) -> Control:
    """Gravity and buoyancy (eq. 11 without damping, which the solvers treat) (V, 3) [N],
    and apart from them the wind at the step's start, its drag ``-dF/dv`` (V, 3, 3) [kg/s]
    and the step's wind velocity (None without wind)."""
    physics = lattice.physics
    total = forces.gravity_force(ls.mass, physics.gravity)
    if physics.buoyancy > 0:
        total += forces.buoyancy_force(ls.heat / dt, lattice.couple_area,
                                       physics.buoyancy, physics.gravity)
    if physics.wind is None:
        return Control(total)
    gust = 1.0 + physics.gust_amplitude * math.sin(2 * math.pi * time / physics.gust_period)
    blowing = physics.wind * gust
    wind, drag = forces.wind_force(ls.positions, ls.velocities, lattice.vertex_area, blowing,
                                   physics.wind_pressure)
    return Control(total, drag, wind, blowing)


def rotations(lattice: LatticeModel, ls: LatticeState) -> tuple[np.ndarray, np.ndarray]:
    """Eqs. (4)-(6): the face strain difference ``de`` (C,) [1] of this step and the
    line directions (C,) bool (along Y); ``ls.rotation`` keeps the turn D [rad]."""
    physics = lattice.physics
    share = burnout.material_share(ls.couple_burnt_cells, lattice.couple_cells)
    # Ash does not crumple: D fades with the material left at the couple.
    difference = share[:lattice.couples] * deformation.face_strain_difference(
        ls.heat, ls.pyrolysis, physics.alpha, physics.beta)
    along_y = np.ones(lattice.couples, bool)
    if difference.any():  # where nothing turns, the line's direction does not matter
        shape = (lattice.ny + 1, lattice.nx + 1)
        ignited = ls.couple_ignited_cells / np.maximum(lattice.couple_cells, 1.0)
        along_y = deformation.axis_along_y(ignited.reshape(shape), lattice.spacing).ravel()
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


def lose_material(lattice: LatticeModel, ls: LatticeState, dt: float) -> None:
    """Masses and spring weights follow the material left (ramped, never a jump)."""
    physics = lattice.physics
    share = burnout.material_share(ls.couple_burnt_cells, lattice.couple_cells)
    burnout.ramp(ls.mass, burnout.target_mass(lattice.vertex_mass, share,
                                              physics.residual_mass),
                 dt, physics.weakening_time)
    burnout.ramp(ls.spring_weight,
                 burnout.target_weight(share[:lattice.couples], lattice.spring_span),
                 dt, physics.weakening_time)


def touching_candidates(lattice: LatticeModel, ls: LatticeState,
                        dt: float = 0.0) -> Contacts | None:
    """The couple pairs that may touch in a step ``dt`` [s] from now
    (:mod:`burnsim.shell.contact`), or None without self-contact."""
    distance = lattice.physics.contact_distance
    if distance is None:
        return None
    couples = lattice.couples
    mid = 0.5 * (ls.positions[:couples] + ls.positions[couples:])
    velocity = 0.5 * (ls.velocities[:couples] + ls.velocities[couples:])
    rest_mid = 0.5 * (lattice.rest[:couples] + lattice.rest[couples:])
    return Contacts(contact.candidate_pairs(mid, rest_mid, distance, velocity, dt), distance,
                    lattice.physics.contact_restitution)


def step_lattice(lattice: LatticeModel, ls: LatticeState, solver: Solver, time: float,
                 dt: float) -> None:
    """Ours: curl into the rest shape, forces, material loss, integration (in place)."""
    curl_rest_shape(lattice, ls)
    control = outer_forces(lattice, ls, time, dt)
    lose_material(lattice, ls, dt)
    solver.step(ls, ls, control, touching_candidates(lattice, ls, dt), dt)
