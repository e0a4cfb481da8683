"""Fire particles (paper §4.2(1)): the flames, and the heat they give the sheet.

A fixed-capacity pool of arrays; slots are reused, never reallocated. Each
step:

- *emit*: the cells that burned in the step emit ``Poisson(rate * share * T)``
  particles (seeded; ``share`` a cell's area over that of a cell at N = 128,
  ``T`` the time they burned within the step), each from a random burning face
  (a cell's top, or its bottom too where it is off the ground, its fire split
  between them), with seeded jitter in position (half a cell) and velocity, born
  at a uniform moment within the step (so one step's particles do not move as a
  band); emission stops when the pool is full;
- *move*: buoyancy ``b (T - T_amb) / T_amb`` against gravity, drag
  ``-k (v - w)`` toward the wind ``w``; by the motion's exact flow over the step
  (the temperature decays exponentially, the equation is linear), so the flames
  do not depend on the step;
- *cool*: ``T = T_amb + (T - T_amb) exp(-c dt)``; a particle dies when its age
  passes its lifetime or it cools below the death temperature.

The heat they give the control vertices is eq. (2), summed exactly or, with
``heat = "binned"``, by :func:`burnsim.fire.heat.near_far_heat`: exact near each
vertex, cube aggregates (cubes of side ``bin_size``) far from it; within 1%
of the exact sum (measured by the tests).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from burnsim.fire import heat


@dataclass(frozen=True)
class ParticleModel:
    """Constants of the particle system (units as in :class:`burnsim.config.Particles`)."""

    capacity: int
    emission_rate: float
    lifetime: float
    temperature: float
    ambient: float
    cooling: float
    death_temperature: float
    buoyancy: float
    drag: float
    initial_speed: float
    jitter: float
    radius: float
    bin_size: float | None


@dataclass
class Particles:
    """The pool (capacity C).

    Attributes:
        position: (C, 3) float64 [m].
        velocity: (C, 3) float64 [m/s].
        temperature: (C,) float64 [K].
        age: (C,) float64 [s].
        alive: (C,) bool.
        emitted: particles emitted in the last step.
    """

    position: np.ndarray
    velocity: np.ndarray
    temperature: np.ndarray
    age: np.ndarray
    alive: np.ndarray
    emitted: int = 0

    @classmethod
    def empty(cls, capacity: int) -> Particles:
        return cls(np.zeros((capacity, 3)), np.zeros((capacity, 3)), np.zeros(capacity),
                   np.zeros(capacity), np.zeros(capacity, bool))


def emit(pool: Particles, spec: ParticleModel, centres: np.ndarray, normals: np.ndarray,
         spacing: float, burning_time: np.ndarray, dt: float, rng: np.random.Generator,
         gravity: np.ndarray, wind: np.ndarray, cell_share: float = 1.0,
         face_share: np.ndarray | None = None) -> None:
    """Emit the particles born over a step of ``dt`` [s] from the burning faces (points on
    them, their outward normals: (K, 3)) into free slots, at their ages at its end.

    Face ``k`` burned ``burning_time[k]`` [s] of the step
    (:func:`burnsim.fire.cells.burnt_within_step`): it emits
    ``emission_rate * cell_share * face_share * burning_time`` particles on average, so a
    face that caught fire or burnt out within the step emits for the time it burned.
    ``cell_share`` is a cell's area over that of a cell at N = 128
    (:meth:`burnsim.fire.grid.Grid.paper_cell_share`), so a scene's flames do not depend
    on its resolution, and ``face_share`` (K,) [1] the face's share of its cell's fire
    (half each for a cell burning on both faces; 1 for all if not given).

    Each particle is born at a uniform moment of the whole step and moved and cooled from
    then to its end by the flow of :func:`move` (``gravity`` (3,) [m/s^2], mean ``wind``
    (3,) [m/s]). The heat is taken at each step's end over the step (eq. 2), so a
    particle's heat over its life is its heat at its ages ``a, a + dt, ...`` times ``dt``:
    unbiased for a birth uniform over a step, but not for one within a part of it (the
    part a cell burned), which would add heat as the fire grows (0.3-1.1% over a whole
    burn at 1/30 s against 1/90 s, seeds 1-3 of ``whole_burn_heat`` in
    tests/test_particles.py, measured with births so drawn).
    """
    share = np.ones(len(centres)) if face_share is None else face_share
    weights = share * burning_time
    total = float(weights.sum())
    count = int(rng.poisson(spec.emission_rate * cell_share * total)) if total > 0 else 0
    free = np.flatnonzero(~pool.alive)[:count]
    pool.emitted = int(free.size)
    if free.size == 0:
        return
    source = rng.choice(len(centres), free.size, p=weights / total)
    spread = rng.uniform(-0.5, 0.5, (free.size, 3)) * spacing
    spread -= np.sum(spread * normals[source], axis=1, keepdims=True) * normals[source]
    velocity = (spec.initial_speed * normals[source]
                + spec.jitter * rng.standard_normal((free.size, 3)))
    # Born at a uniform moment within the step, not all at its start: otherwise the
    # particles of one step rise and cool together, in bands a step apart.
    age = rng.uniform(0.0, dt, free.size)
    pool.position[free] = centres[source] + spread
    pool.velocity[free] = velocity
    pool.temperature[free] = spec.temperature
    _advance(pool, spec, free, age, _up(gravity), wind)
    pool.temperature[free] = spec.ambient + (spec.temperature - spec.ambient) * np.exp(
        -spec.cooling * age)
    pool.age[free] = age
    pool.alive[free] = True


def _decay_integral(rate: float, h: np.ndarray | float) -> np.ndarray | float:
    """``int_0^h exp(-rate s) ds`` [s] for ``rate`` [1/s] >= 0 and times ``h`` [s]."""
    return h if rate == 0.0 else -np.expm1(-rate * h) / rate


def _first_moment(rate: float, h: np.ndarray) -> np.ndarray:
    """``int_0^h s exp(-rate s) ds`` [s^2]: its series where ``rate h`` is small (where the
    closed form loses its digits), the closed form elsewhere."""
    x = rate * h
    series = h * h * (0.5 - x / 3.0 + x * x / 8.0)  # within (rate h)^3 / 30 of it
    if rate == 0.0:
        return series
    closed = (_decay_integral(rate, h) - h * np.exp(-x)) / rate
    return np.where(x < 1e-3, series, closed)


def _flow(spec: ParticleModel, h: np.ndarray) -> tuple[np.ndarray, ...]:
    """The exact flow over times ``h`` [s] of the motion :func:`move` integrates, as the
    coefficients ``(e01, e02, e11, e12)`` of ``u = v - w`` and of the buoyancy ``F`` at
    the start, each shaped like ``h``:
    ``x(h) = x + w h + e01 u + e02 F`` and ``v(h) = w + e11 u + e12 F``."""
    drag, cooling = spec.drag, spec.cooling
    low, high = min(drag, cooling), max(drag, cooling)
    gap = high - low
    e01 = _decay_integral(drag, h)
    e11 = np.exp(-drag * h)
    e12 = np.exp(-low * h) * _decay_integral(gap, h)  # (exp(-c h) - exp(-k h)) / (k - c)
    e02 = _first_moment(0.5 * (low + high), h)  # within (gap h)^2 / 48 of it
    if gap > 0.0:
        closed = (_decay_integral(low, h) - _decay_integral(high, h)) / gap
        e02 = np.where(gap * h < 1e-4, e02, closed)
    return e01, e02, e11, e12


def _advance(pool: Particles, spec: ParticleModel, slots: np.ndarray, h: np.ndarray | float,
             up: np.ndarray, wind: np.ndarray) -> None:
    """Particles ``slots`` over times ``h`` [s] (scalar, or one per slot) by the exact flow
    of ``v' = F - k (v - w)``, ``F = b (T - T_amb) / T_amb exp(-c s) up``: buoyancy
    ``b`` [m/s^2] from their temperature at the start, cooling as :func:`cool` cools
    them, and drag ``k`` toward the wind ``w``. Exact at any ``h``, so the flames do not
    depend on the step."""
    h = np.asarray(h, float)[..., None]
    e01, e02, e11, e12 = _flow(spec, h)
    lift = (spec.buoyancy * (pool.temperature[slots] - spec.ambient) / spec.ambient)[:, None] * up
    relative = pool.velocity[slots] - wind
    pool.position[slots] += wind * h + e01 * relative + e02 * lift
    pool.velocity[slots] = wind + e11 * relative + e12 * lift


def _up(gravity: np.ndarray) -> np.ndarray:
    """The unit vector against ``gravity`` (3,), or +z without gravity."""
    norm = np.linalg.norm(gravity)
    return -gravity / norm if norm > 0 else np.array([0.0, 0.0, 1.0])


def move(pool: Particles, spec: ParticleModel, gravity: np.ndarray, wind: np.ndarray,
         dt: float) -> None:
    """Buoyancy and drag toward the wind over ``dt`` [s], live particles only, by their
    exact flow (:func:`_advance`); before :func:`cool`, which takes them to the step's
    temperature."""
    _advance(pool, spec, np.flatnonzero(pool.alive), dt, _up(gravity), wind)


def cool(pool: Particles, spec: ParticleModel, dt: float) -> None:
    """Newton cooling toward ambient; free the slots of dead particles."""
    live = pool.alive
    pool.temperature[live] = spec.ambient + (pool.temperature[live] - spec.ambient) * np.exp(
        -spec.cooling * dt)
    pool.age[live] += dt
    dead = live & ((pool.age > spec.lifetime) | (pool.temperature < spec.death_temperature))
    pool.alive[dead] = False


def heat_to_vertices(pool: Particles, spec: ParticleModel, vertices: np.ndarray, Ct: float,
                     dmin: float, dt: float) -> np.ndarray:
    """Eq. (2) from the live particles to ``vertices`` (V, 3): heat per vertex (V,)."""
    live = pool.alive
    if spec.bin_size is None:
        return heat.heat_received(pool.position[live], pool.temperature[live], vertices, Ct,
                                  dmin, dt)
    return heat.near_far_heat(pool.position[live], pool.temperature[live], vertices, Ct,
                              dmin, dt, spec.bin_size)
