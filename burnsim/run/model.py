"""What a run never changes, built once from a config.

Like a physics engine's model: geometry, material, ignition sources and the
spread kernel. Everything that evolves lives in :mod:`burnsim.run.state`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from burnsim.config import Experiment
from burnsim.config.masks import load_mask
from burnsim.config.shell_material import between_tilt
from burnsim.fire import ignition, spread
from burnsim.fire.grid import Grid
from burnsim.fire.particles import ParticleModel
from burnsim.shell.lattice import LatticeModel, Physics, bending_stiffness, build_lattice
from burnsim.shell.solvers import Solver, SubstepError, make_solver


@dataclass(frozen=True)
class Model:
    """The static part of a run.

    Attributes:
        grid: cell grid (N x M cells of size h [m]).
        dt: time step [s].
        steps: steps in the run.
        kernel: the front's local update (method, order, neighbour offsets).
        start_radius: cells near an ignition that start from exact times [cells].
        base_speed: (N, M) float64 [m/s] flat-sheet speed per cell, grain included.
        Cv: slope coefficient of eq. (1) [1].
        burn_duration: time a cell burns [s].
        rest_centres: (N, M, 3) float64 [m] cell centres of the sheet at rest.
        rest_normals: (N, M, 3) float64 [1] unit normals at rest.
        sources: ignition sources, in start order.
        point_source: (x, y) [m] of the only ignition when it is a single point at
            t = 0, else None (the front radius is defined only then).
        frame_rate: recorded frames per simulated second [1/s].
        lattice: the deforming lattice, or None for a sheet that stays flat.
        particles: the fire particles' constants, or None for a scene without them.
        gravity: (3,) [m/s^2]; wind: (3,) mean wind [m/s] (zero if none).
    """

    grid: Grid
    dt: float
    steps: int
    kernel: spread.SpreadKernel
    start_radius: float
    base_speed: np.ndarray
    Cv: float
    burn_duration: float
    rest_centres: np.ndarray
    rest_normals: np.ndarray
    sources: tuple[ignition.Source, ...]
    point_source: tuple[float, float] | None
    frame_rate: float
    lattice: LatticeModel | None
    particles: ParticleModel | None
    gravity: np.ndarray
    wind: np.ndarray


def _sources(config: Experiment, grid: Grid) -> list[ignition.Source]:
    found = [ignition.Source(p.time, segment=np.array([[p.x, p.y], [p.x, p.y]]))
             for p in config.ignition.points]
    found += [ignition.Source(line.time, segment=np.array([line.start, line.end], dtype=float))
              for line in config.ignition.lines]
    found += [ignition.Source(m.time, mask=load_mask(m.path, grid.rows, grid.cols,
                                                             m.threshold))
              for m in config.ignition.masks]
    return sorted(found, key=lambda source: source.start)


def build_model(config: Experiment, rng: np.random.Generator) -> Model:
    """Build the model of ``config``; ``rng`` draws the paper grain (if any)."""
    sheet = config.sheet
    grid = Grid(sheet.cells, sheet.cells, sheet.spacing)
    material = sheet.material
    base = spread.base_speed(material.V0, sheet.side, (grid.rows, grid.cols), grid.spacing,
                             material.grain.amplitude, material.grain.correlation_length, rng)
    rest = grid.flat_centres()
    points = config.ignition.points
    single = (len(points) == 1 and not config.ignition.lines and not config.ignition.masks
              and points[0].time == 0.0)
    return Model(
        grid=grid,
        dt=config.dt,
        steps=config.total_steps,
        kernel=spread.SpreadKernel.build(grid, config.spread.method, config.spread.order,
                                         material.burn_duration, rest_spacing=grid.spacing),
        start_radius=config.spread.start_radius if config.spread.method == "eikonal" else 0.0,
        base_speed=base,
        Cv=material.Cv,
        burn_duration=material.burn_duration,
        rest_centres=rest,
        rest_normals=spread.cell_normals(rest),
        sources=tuple(_sources(config, grid)),
        point_source=(points[0].x, points[0].y) if single else None,
        frame_rate=config.recording.frame_rate,
        lattice=None if config.lattice is None else _lattice(config, grid),
        particles=_particles(config),
        gravity=np.array(config.environment.gravity, dtype=float),
        wind=np.array(config.environment.wind.velocity if config.environment.wind else
                      (0.0, 0.0, 0.0), dtype=float),
    )


def _particles(config: Experiment) -> ParticleModel | None:
    spec = config.particles
    if spec is None:
        return None
    bin_size = None
    if spec.heat == "binned":
        bin_size = spec.bin_size or 0.03
    return ParticleModel(
        capacity=spec.capacity, emission_rate=spec.emission_rate, lifetime=spec.lifetime,
        temperature=spec.temperature, ambient=spec.ambient, cooling=spec.cooling,
        death_temperature=spec.death_temperature, buoyancy=spec.buoyancy, drag=spec.drag,
        initial_speed=spec.initial_speed, jitter=spec.jitter, radius=spec.radius,
        bin_size=bin_size)


def lattice_physics(config: Experiment) -> Physics:
    """The lattice's scalar constants, read from ``config`` (which has a lattice)."""
    spec, env, integ = config.lattice, config.environment, config.integrator
    wind = env.wind
    spacing = (config.sheet.side / spec.nx, config.sheet.side / spec.ny)
    return Physics(
        alpha=spec.alpha, beta=spec.beta, max_curvature=spec.max_curvature,
        contact_distance=None if spec.self_contact is None else spec.self_contact * min(
            config.sheet.side / spec.nx, config.sheet.side / spec.ny),
        contact_restitution=spec.contact_restitution, Ct=spec.Ct,
        dmin=spec.dmin, Cp=spec.Cp,
        damping_rate=spec.Cdamping / spec.mass, thickness=spec.thickness,
        bending_stiffness=bending_stiffness(spec.Kstructure, spec.Kshear, spec.Kflex,
                                            spec.thickness),
        stretch_stiffness=2.0 * (spec.Kstructure + spec.Kshear + 4.0 * spec.Kflex
                                 + spec.between_stiffness
                                 * between_tilt(min(spacing), spec.thickness)),
        shear_share=spec.Kshear / (spec.Kstructure + spec.Kshear),
        burning_faces=spec.burning_faces,
        heat_source=spec.heat_source, flame_height=spec.flame_height,
        flame_temperature=spec.flame_temperature,
        heat_bin=spec.heat_bin,
        buoyancy=spec.buoyancy,
        residual_mass=spec.residual_mass, weakening_time=spec.weakening_time,
        stretch_limit=spec.stretch_limit, stretch_passes=spec.stretch_passes,
        gravity=np.array(env.gravity, dtype=float),
        ground=env.ground,
        friction_static=0.0 if env.friction is None else env.friction.static,
        friction_kinetic=0.0 if env.friction is None else env.friction.kinetic,
        quench_distance=env.quench_distance,
        wind=None if wind is None else np.array(wind.velocity, float),
        gust_amplitude=0.0 if wind is None else wind.gust_amplitude,
        gust_period=1.0 if wind is None else wind.gust_period,
        wind_pressure=0.0 if wind is None else 0.5 * wind.air_density * wind.drag_coefficient,
        scheme=integ.scheme, substeps=integ.substeps, max_substeps=integ.max_substeps,
        step_fraction=integ.step_fraction,
        tolerance=integ.tolerance,
        max_iterations=integ.max_iterations, refactor_after=integ.refactor_after,
        model=spec.model,
    )


def _lattice(config: Experiment, grid: Grid) -> LatticeModel:
    spec = config.lattice
    return build_lattice(grid, config.sheet.side, spec.nx, spec.ny, spec.thickness,
                         (spec.Kstructure, spec.Kshear, spec.Kflex, spec.between_stiffness),
                         spec.mass,
                         tuple(config.environment.pinned_edges), spec.basis,
                         lattice_physics(config))


def solver_problem(config: Experiment) -> str | None:
    """Why the solver of ``config``'s lattice cannot hold its step (its own check, which
    needs the lattice: built alone here, before the run builds its model), or None."""
    if config.lattice is None or config.lattice.model == "melek":
        return None
    grid = Grid(config.sheet.cells, config.sheet.cells, config.sheet.spacing)
    try:
        make_solver(_lattice(config, grid)).check(config.dt)
    except SubstepError as exc:
        return str(exc)
    return None


def lattice_solver(model: Model) -> Solver | None:
    """The solver that steps the run's lattice, chosen once from its scheme; None for a
    flat sheet, or where the lattice is Melek's kinematic chain alone."""
    if model.lattice is None or model.lattice.physics.model == "melek":
        return None
    solver = make_solver(model.lattice)
    solver.check(model.dt)
    return solver
