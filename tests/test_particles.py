"""Fire particles: capacity, emission rate, plume symmetry, rising, heat, determinism."""

import numpy as np
import pytest

from burnsim import simulate
from burnsim.fire.particles import ParticleModel, Particles, cool, emit, heat_to_vertices, move


def spec(**change):
    values = dict(capacity=100_000, emission_rate=5.0, lifetime=2.0, temperature=1400.0,
                  ambient=293.0, cooling=1.0, death_temperature=400.0, buoyancy=4.0, drag=2.0,
                  initial_speed=0.1, jitter=0.05, radius=0.003, bin_size=None)
    values.update(change)
    return ParticleModel(**values)


def flat_sources(count, rng):
    centres = np.column_stack([rng.uniform(0, 0.3, (count, 2)), np.zeros(count)])
    return centres, np.tile([0.0, 0.0, 1.0], (count, 1))


def test_count_never_exceeds_capacity(small_config):
    config = small_config("spread-circle", cells=32, steps=90,
                          extra=["particles.capacity=50", "particles.emission_rate=100"])
    result = simulate(config)
    counts = result.metrics["particle_count"]
    assert counts.max() == 50  # full, and never past it
    assert (counts <= 50).all()


def test_emission_matches_the_rate_on_average():
    rng = np.random.default_rng(0)
    model = spec()
    centres, normals = flat_sources(200, rng)
    emitted = []
    for _ in range(400):
        pool = Particles.empty(model.capacity)
        emit(pool, model, centres, normals, 0.002, np.full(200, 0.02), 0.02, rng,
             np.array([0.0, 0.0, -9.81]), np.zeros(3))
        emitted.append(pool.emitted)
    expected = model.emission_rate * 200 * 0.02  # 20 per step
    assert np.mean(emitted) == pytest.approx(expected, abs=3 * np.sqrt(expected / 400))


def centred_plume(extra=()):
    from burnsim.config.files import load_experiment

    x = (32 + 0.5) / 64
    config = load_experiment("spread-circle", ["sheet.cells=64", f"ignition.points.0.x={x}",
                                               f"ignition.points.0.y={x}",
                                               "particles.emission_rate=40",
                                               *extra], steps=60)
    return simulate(config)


def test_plume_without_wind_is_symmetric_about_a_centred_source():
    result = centred_plume()
    pool = result.state.particles
    position = pool.position[pool.alive]
    centre = (32 + 0.5) / 64
    assert len(position) > 500
    np.testing.assert_allclose(position[:, :2].mean(axis=0), centre, atol=0.01)
    left = np.count_nonzero(position[:, 0] < centre)
    assert abs(left / len(position) - 0.5) < 0.05


def test_particles_rise_and_wind_carries_them():
    result = centred_plume()
    pool = result.state.particles
    live = pool.alive
    assert (pool.position[live, 2] > 0).mean() > 0.95
    assert np.corrcoef(pool.age[live], pool.position[live, 2])[0, 1] > 0.8  # older is higher
    windy = centred_plume(["environment.wind.velocity=[1.0, 0.0, 0.0]"]).state.particles
    still = pool.position[live, 0].mean()
    assert windy.position[windy.alive, 0].mean() > still + 0.05


def test_particles_cool_and_die():
    model = spec(cooling=2.0, lifetime=10.0)
    pool = Particles.empty(10)
    pool.alive[:] = True
    pool.temperature[:] = 1400.0
    for _ in range(10):
        cool(pool, model, 0.1)
    expected = 293 + (1400 - 293) * np.exp(-2.0)
    np.testing.assert_allclose(pool.temperature, expected)
    for _ in range(10):
        cool(pool, model, 0.1)
    assert not pool.alive.any()  # below 400 K by t = 2 s


def test_buoyancy_lifts_and_drag_brings_the_wind_speed():
    model = spec(buoyancy=0.0, drag=5.0)
    pool = Particles.empty(4)
    pool.alive[:] = True
    pool.temperature[:] = 293.0
    wind = np.array([2.0, 0.0, 0.0])
    for _ in range(200):
        move(pool, model, np.array([0.0, 0.0, -9.81]), wind, 0.02)
    np.testing.assert_allclose(pool.velocity, np.tile(wind, (4, 1)), atol=1e-6)


@pytest.mark.parametrize("seed", range(4))
def test_binned_heat_is_within_its_stated_error(seed):
    rng = np.random.default_rng(seed)
    dmin = 0.01
    pool = Particles.empty(3000)
    pool.alive[:] = rng.uniform(size=3000) < 0.8
    pool.position[:] = rng.uniform(0, 0.3, (3000, 3)) * [1, 1, 0.2]
    pool.temperature[:] = rng.uniform(400, 1400, 3000)
    vertices = rng.uniform(0, 0.3, (578, 3)) * [1, 1, 0.02]
    exact = heat_to_vertices(pool, spec(), vertices, 1.0, dmin, 0.03)
    binned = heat_to_vertices(pool, spec(bin_size=0.03), vertices, 1.0, dmin, 0.03)
    assert np.max(np.abs(binned - exact) / exact) <= 0.01


def test_same_seed_same_particles():
    a, b = centred_plume().state.particles, centred_plume().state.particles
    assert np.array_equal(a.position, b.position) and np.array_equal(a.alive, b.alive)
    c = centred_plume(["seed=5"]).state.particles
    assert not np.array_equal(a.position, c.position)


def plume_rise(name: str) -> tuple[float, float]:
    """How high a scene's flame gas rises (95th percentile over a batch emitted within one
    step from a flat sheet, at the scene's dt, wind and gravity): while it glows (above
    ``recording.glow_temperature``) and until it dies [m]."""
    from burnsim.config.files import load_experiment
    from burnsim.run.model import build_model

    config = load_experiment(name)
    model = build_model(config, np.random.default_rng(0))
    rng = np.random.default_rng(1)
    pool = Particles.empty(model.particles.capacity)
    up = -model.gravity / np.linalg.norm(model.gravity)
    emit(pool, model.particles, np.zeros((500, 3)), np.tile(up, (500, 1)), 0.002,
         np.ones(500), config.dt, rng, model.gravity, model.wind)
    born, start = pool.alive.copy(), pool.position.copy()
    glowing, living = np.zeros(len(born)), np.zeros(len(born))
    while pool.alive.any():
        rise = (pool.position - start) @ up
        hot = pool.alive & (pool.temperature >= config.recording.glow_temperature)
        glowing[hot] = np.maximum(glowing[hot], rise[hot])
        living[pool.alive] = np.maximum(living[pool.alive], rise[pool.alive])
        move(pool, model.particles, model.gravity, model.wind, config.dt)
        cool(pool, model.particles, config.dt)
    return float(np.percentile(glowing[born], 95)), float(np.percentile(living[born], 95))


@pytest.mark.parametrize("name", ["paper", "cloth", "hard-paper", "silk", "curtain",
                                  "melek-vs-ours"])
def test_the_visible_flame_stands_a_few_centimetres_high(name):
    """A flame over burning paper stands a few cm to about 15 cm (an everyday estimate):
    the glowing part of the plume does (9.5 cm in every scene), and the cooler gas that
    still heats the sheet rises further before it dies, as its experiment file says (32
    cm; the motion's exact solution from rest gives 9.1 and 29.7 cm), within half a
    metre."""
    visible, plume = plume_rise(name)
    assert 0.03 <= visible <= 0.15, visible
    assert visible < plume <= 0.5, plume


def whole_burn_heat(dt: float, seed: int) -> float:
    """The eq. (2) heat (with ``Ct = 1``) that the fire particles of a small flat sheet
    give 400 points 2 mm over it over its whole burn, stepped at ``dt`` [s]: every cell
    catches fire and burns out, and every particle dies, within the 5 s."""
    from burnsim.config.files import load_experiment
    from burnsim.run.model import build_model
    from burnsim.run.state import initial_state
    from burnsim.run.step import step

    config = load_experiment("spread-circle", [
        "sheet.cells=16", "sheet.side=0.1", "ignition.points.0.x=0.05",
        "ignition.points.0.y=0.05", "sheet.material.V0=40", "sheet.material.burn_duration=0.5",
        "particles.emission_rate=40", f"dt={dt}", f"seed={seed}"], steps=round(5.0 / dt))
    model = build_model(config, np.random.default_rng(config.seed))
    state = initial_state(model, np.random.default_rng(config.seed))
    grid = np.linspace(0.3, 0.7, 20) * config.sheet.side
    probes = np.array([[x, y, 0.002] for x in grid for y in grid])
    total = 0.0
    for _ in range(config.total_steps):
        step(model, state)
        total += heat_to_vertices(state.particles, model.particles, probes, 1.0, 0.01,
                                  dt).sum()
    assert state.cells.burnt_count == model.grid.size and not state.particles.alive.any()
    return total


@pytest.mark.parametrize("seed", [1, 2])
def test_the_heat_of_a_whole_burn_does_not_depend_on_the_step(seed):
    """A burn's heat, summed at each step's end over the step, is the same at a third of
    the dt (within 0.5% over seeds 1-3, noise; 1.5% allowed). Each particle is moved by
    its motion's exact flow, from its birth (placed at its age times its birth velocity,
    with no buoyancy or drag, and stepped by semi-implicit Euler, the particles gave
    3.8-4.3% more heat at 1/30 s than at 1/90 s), and each cell emits for the time it
    burned in each step."""
    coarse, fine = whole_burn_heat(1.0 / 30.0, seed), whole_burn_heat(1.0 / 90.0, seed)
    assert coarse == pytest.approx(fine, rel=0.015), (coarse, fine)


def moved(spec_: ParticleModel, steps: int, dt: float) -> Particles:
    """Three particles of different temperatures and velocities moved and cooled by
    ``steps`` steps of ``dt`` [s] under gravity and a wind."""
    pool = Particles.empty(3)
    pool.position[:] = [[0.0, 0.0, 0.0], [0.1, 0.0, 0.0], [0.0, 0.2, 0.05]]
    pool.velocity[:] = [[0.0, 0.0, 0.1], [0.5, -0.3, 0.0], [0.0, 0.0, -1.0]]
    pool.temperature[:] = [1400.0, 900.0, 600.0]
    pool.alive[:] = True
    for _ in range(steps):
        move(pool, spec_, np.array([0.0, 0.0, -9.81]), np.array([1.0, 0.5, 0.0]), dt)
        cool(pool, spec_, dt)
    return pool


@pytest.mark.parametrize("drag, cooling", [(2.0, 6.0), (6.0, 2.0), (2.0, 2.0),
                                           (2.0, 2.0 + 1e-7), (0.0, 1.5), (2.0, 0.0),
                                           (0.0, 0.0)])
def test_a_particle_moves_as_its_exact_flow_at_any_step(drag, cooling):
    """Buoyancy that decays as the particle cools, and drag toward the wind, are a linear
    motion; a particle lands where the exponential of that motion takes it (scipy's
    ``expm``, the reference), in one step of 0.6 s as in 20 of 0.03 s: equal rates and
    no drag or cooling too."""
    from scipy.linalg import expm

    model = spec(drag=drag, cooling=cooling, death_temperature=0.0, lifetime=100.0)
    one, many = moved(model, 1, 0.6), moved(model, 20, 0.03)
    generator = np.array([[0.0, 1.0, 0.0], [0.0, -drag, 1.0], [0.0, 0.0, -cooling]])
    flow = expm(0.6 * generator)  # on (x, v - w, buoyancy) along one axis
    start = moved(model, 0, 0.6)
    wind = np.array([1.0, 0.5, 0.0])
    lift = np.outer(model.buoyancy * (start.temperature - model.ambient) / model.ambient,
                    [0.0, 0.0, 1.0])
    relative = start.velocity - wind
    position = start.position + 0.6 * wind + flow[0, 1] * relative + flow[0, 2] * lift
    velocity = wind + flow[1, 1] * relative + flow[1, 2] * lift
    for pool in (one, many):
        np.testing.assert_allclose(pool.position, position, rtol=1e-9, atol=1e-12)
        np.testing.assert_allclose(pool.velocity, velocity, rtol=1e-9, atol=1e-12)
