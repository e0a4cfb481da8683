"""The particle suite: the cost of a particle step with eq. (2), exact and binned, and the
binned sum's error against the exact one."""

from __future__ import annotations

import time

import numpy as np


def particle_heat_timing(count: int, binned: bool, dmin: float = 0.01,
                         repeats: int = 20) -> tuple[float, float]:
    """ms per step of a particle step (move, cool) plus eq. (2) to a 17 x 17 x 2 lattice,
    with ``count`` live particles in a plume over a 0.3 m sheet; and the max relative
    error of that heat against the exact sum (0 for the exact sum itself)."""
    from burnsim.fire.particles import ParticleModel, Particles, cool, heat_to_vertices, move

    rng = np.random.default_rng(0)
    spec = ParticleModel(capacity=count, emission_rate=1.0, lifetime=1e9, temperature=1400.0,
                         ambient=293.0, cooling=1.0, death_temperature=0.0, buoyancy=4.0,
                         drag=2.0, initial_speed=0.1, jitter=0.05, radius=0.003,
                         bin_size=0.03 if binned else None)
    pool = Particles.empty(count)
    pool.alive[:] = True
    pool.position[:] = rng.uniform(0, 1, (count, 3)) * [0.3, 0.3, 0.15]
    pool.temperature[:] = rng.uniform(500, 1400, count)
    xs = np.linspace(0, 0.3, 17)
    grid = np.stack(np.meshgrid(xs, xs, indexing="ij"), -1).reshape(-1, 2)
    vertices = np.concatenate([np.column_stack([grid, np.full(len(grid), z)])
                               for z in (-0.01, 0.01)])
    exact_spec = ParticleModel(**{**spec.__dict__, "bin_size": None})
    heat_to_vertices(pool, spec, vertices, 1.0, dmin, 1 / 30)  # loads the kernels: untimed
    started = time.perf_counter()
    for _ in range(repeats):
        move(pool, spec, np.array([0.0, 0.0, -9.81]), np.zeros(3), 1 / 30)
        cool(pool, spec, 1 / 30)
        heat = heat_to_vertices(pool, spec, vertices, 1.0, dmin, 1 / 30)
    ms = 1e3 * (time.perf_counter() - started) / repeats
    exact = heat_to_vertices(pool, exact_spec, vertices, 1.0, dmin, 1 / 30)
    error = float(np.max(np.abs(heat - exact) / exact)) if binned else 0.0
    return ms, error
