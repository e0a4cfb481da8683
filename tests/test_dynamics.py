"""Lattice dynamics: settling, free fall, energy, and where each integrator stays stable."""

import numpy as np
import pytest

from burnsim.config import stable_step_bound
from burnsim.run.cases import TABLE_1, lattice_config, lattice_scene, run_lattice
from burnsim.shell.forces import spring_forces, spring_strain
from burnsim.shell.integrators import auto_substeps, symplectic_step


@pytest.mark.parametrize("scheme", ["symplectic", "implicit"])
def test_hanging_lattice_settles(scheme):
    config = lattice_config(scale=2000, scheme=scheme, gravity=(0, -9.81, 0), pins=["top"])
    x, v, dyn, _ = run_lattice(config, 8.0)
    assert 0.5 * np.sum(dyn.mass * np.sum(v**2, axis=1)) < 1e-9
    x_later, _, _, _ = run_lattice(config, 8.5)
    assert np.abs(x_later - x).max() < 1e-4  # settled: no drift
    assert (x[:, 1] <= 0.3 + 1e-9).all() and x[:, 1].min() < 0.0 + 0.3 * 0.05  # it hangs down


@pytest.mark.parametrize("scheme", ["symplectic", "explicit", "implicit"])
def test_free_fall_is_g_t_squared_over_two(scheme):
    config = lattice_config(damping=0.0, scheme=scheme, gravity=(0, 0, -9.81), dt=0.005)
    x, _, _, _ = run_lattice(config, 1.0)
    fall = -x[:, 2].mean()
    assert fall == pytest.approx(9.81 / 2, rel=0.02)  # first-order schemes: O(dt) error
    model, state, _ = lattice_scene(config)
    strain = spring_strain(x, model.lattice.springs, model.lattice.rest_length)
    assert np.abs(strain).max() < 1e-8  # nothing stretched: it falls as a whole


def test_symplectic_energy_stays_bounded_without_damping():
    config = lattice_config(damping=0.0, scale=100)
    model, state, dyn = lattice_scene(config)
    lattice = model.lattice

    def total_energy(x, v):
        length = np.linalg.norm(x[lattice.springs[:, 1]] - x[lattice.springs[:, 0]], axis=1)
        spring = 0.5 * np.sum(dyn.stiffness * (length - dyn.rest_length) ** 2)
        return spring + 0.5 * np.sum(dyn.mass * np.sum(v**2, axis=1))

    x, v = state.lattice.positions, state.lattice.velocities
    x[:, :2] += 0.002 * np.sin(7 * x[:, :2] / 0.3)  # in-plane stretch, no couple change
    start = total_energy(x, v)
    energies = []
    substeps = auto_substeps(dyn, config.dt, 2000)
    for _ in range(1200):  # 40 s, hundreds of oscillation periods
        symplectic_step(x, v, np.zeros_like(x), dyn, config.dt, substeps)
        energies.append(total_energy(x, v))
    energies = np.array(energies) / start
    # Symplectic Euler's energy oscillates near the stability bound, but does not drift.
    assert 0.7 < energies.min() and energies.max() < 1.5
    assert energies[-200:].max() < 1.05 * energies[:200].max()


STIFFNESS_SCALES = [1, 100, 10_000]


@pytest.mark.parametrize("table", sorted(TABLE_1))
@pytest.mark.parametrize("scale", STIFFNESS_SCALES)
@pytest.mark.parametrize("scheme", ["symplectic", "implicit"])
def test_stable_schemes_stay_finite_with_bounded_strain(table, scale, scheme):
    mass, damping, *k = TABLE_1[table]
    config = lattice_config(mass=mass, damping=damping, k=k, scale=scale, scheme=scheme)
    model, _, _ = lattice_scene(config)
    x, v, _, energy = run_lattice(config, 2.0, kick=0.05)
    strain = spring_strain(x, model.lattice.springs, model.lattice.rest_length)
    assert np.isfinite(x).all() and np.isfinite(v).all()
    assert np.abs(strain).max() < 0.5
    # damped, not pumped: the last half second's mean energy is below the first's (a
    # symplectic scheme's measured energy oscillates about the one it keeps, so single
    # steps are not compared)
    assert energy[-15:].mean() < energy[1:16].mean()


def test_explicit_blows_up_past_its_bound_and_not_below():
    """Where the paper's explicit scheme fails: Table 1 paper, springs 10,000x stiffer."""
    mass, damping, *k = TABLE_1["fig8-paper"]
    safe = lattice_config(mass=mass, damping=damping, k=k, scale=10_000, dt=1e-5)
    bound = stable_step_bound(safe)  # the bound the config refuses explicit beyond
    assert bound < 1 / 30 / 100  # far below the step the stable schemes take
    below = lattice_config(mass=mass, damping=damping, k=k, scale=10_000, dt=bound / 2,
                           scheme="explicit")
    x, _, _, _ = run_lattice(below, 0.2, kick=0.05)
    assert np.isfinite(x).all()
    # Past the bound the config is refused, so build it as symplectic and step explicitly.
    past = lattice_config(mass=mass, damping=damping, k=k, scale=10_000, dt=1 / 30)
    model, _, _ = lattice_scene(past)
    x, _, _, _ = run_lattice(past, 2.0, kick=0.05, scheme="explicit")
    with np.errstate(all="ignore"):
        strain = spring_strain(x, model.lattice.springs, model.lattice.rest_length)
    assert not np.isfinite(strain).all() or np.abs(strain).max() > 10


def test_explicit_past_its_bound_is_refused_by_the_config():
    from burnsim.config.files import ConfigError

    mass, damping, *k = TABLE_1["fig8-paper"]
    with pytest.raises(ConfigError, match="explicit is unstable"):
        lattice_config(mass=mass, damping=damping, k=k, scale=10_000, dt=1 / 30,
                       scheme="explicit")


def test_spring_forces_balance():
    config = lattice_config()
    model, state, dyn = lattice_scene(config)
    x = state.lattice.positions + 0.001 * np.random.default_rng(2).standard_normal(
        state.lattice.positions.shape)
    force = spring_forces(x, dyn.springs, dyn.rest_length, dyn.stiffness)
    np.testing.assert_allclose(force.sum(axis=0), 0.0, atol=1e-15)


@pytest.mark.parametrize("name", ["paper", "silk"])
def test_the_substeps_follow_the_lattice_s_highest_frequency(name):
    """Power iteration finds the highest frequency of the scene's lattice (sqrt of the largest
    eigenvalue of M^-1/2 K M^-1/2, by scipy's eigsh) within 5%, below Gershgorin's bound."""
    from scipy import sparse
    from scipy.sparse.linalg import eigsh

    from burnsim.config.files import load_experiment
    from burnsim.shell.implicit import assemble, spring_blocks
    from burnsim.shell.integrators import UNDERESTIMATE, frequency_bound, highest_frequency

    config = load_experiment(name)
    _, state, dyn = lattice_scene(config)
    x = state.lattice.positions
    stiffness = assemble(spring_blocks(x, dyn.springs, dyn.rest_length, dyn.stiffness),
                         dyn.springs, np.zeros(len(dyn.mass)), 1.0)
    free = np.repeat(dyn.inverse_mass > 0, 3)
    scale = sparse.diags(np.repeat(1.0 / np.sqrt(dyn.mass), 3))
    system = (scale @ stiffness @ scale)[free][:, free]
    true = np.sqrt(eigsh(system, k=1, which="LA", return_eigenvectors=False)[0])
    estimate = highest_frequency(x, dyn)
    assert estimate / UNDERESTIMATE == pytest.approx(true, rel=0.05)
    assert true < estimate <= frequency_bound(dyn)

    def highest(d):
        blocks = spring_blocks(x, d.springs, d.rest_length, d.stiffness)
        system = assemble(blocks, d.springs, np.zeros(len(d.mass)), 1.0)
        scale = sparse.diags(np.repeat(np.sqrt(d.inverse_mass), 3))
        return np.sqrt(eigsh((scale @ system @ scale)[free][:, free], k=1, which="LA",
                             return_eigenvectors=False)[0])

    # Carried on from step to step (warm, fewer iterations), it stays as close; and when
    # one couple in the middle loses four fifths of its mass (a higher mode there), the
    # very next call finds that mode.
    mode = np.zeros_like(x)
    for _ in range(3):
        assert highest_frequency(x, dyn, mode) / UNDERESTIMATE == pytest.approx(true, rel=0.05)
    middle = (config.lattice.ny // 2) * (config.lattice.nx + 1) + config.lattice.nx // 2
    for vertex in (middle, middle + len(x) // 2):
        dyn.mass[vertex] *= 0.2
        dyn.inverse_mass[vertex] /= 0.2
    risen = highest(dyn)
    assert risen > 1.5 * true
    assert highest_frequency(x, dyn, mode) / UNDERESTIMATE == pytest.approx(risen, rel=0.05)


def test_a_smaller_step_fraction_takes_more_substeps_and_follows_the_swing_closer():
    """integrator.step_fraction: the automatic substep's share of the stable step. A limp
    sheet held along one edge and released flat swings closer to a fine reference
    (fraction 0.05) at 0.45 than at 0.9, with twice the substeps."""
    mass, damping, *k = TABLE_1["fig11-silk"]
    base = lattice_config(mass=mass, damping=damping, k=k, scale=1000, gravity=(0, 0, -9.81),
                          pins=["left"])

    def with_fraction(fraction):
        return base.model_copy(update={"integrator": base.integrator.model_copy(
            update={"step_fraction": fraction})})

    _, _, dyn = lattice_scene(base)
    counts = [auto_substeps(dyn, base.dt, 100_000, fraction=f) for f in (0.9, 0.45)]
    assert counts[1] == pytest.approx(2 * counts[0], abs=1)
    reference = run_lattice(with_fraction(0.05), 1.0)[0]
    errors = [np.abs(run_lattice(with_fraction(f), 1.0)[0] - reference).max() for f in (0.9, 0.45)]
    assert 0 < errors[1] < 0.7 * errors[0]


def test_a_step_fraction_outside_its_range_is_refused():
    from burnsim.config.files import ConfigError, load_experiment

    for bad in ("0", "1.5"):
        with pytest.raises(ConfigError) as refused:
            load_experiment("silk", [f"integrator.step_fraction={bad}"])
        assert "integrator.step_fraction" in str(refused.value)


@pytest.mark.parametrize("name", ["paper", "cloth"])
def test_the_stencil_gives_each_spring_s_force(name):
    """The symplectic substeps' springs (grouped by index offset, by coordinate) give the
    forces of the list of springs, on a scene's lattice moved at random and on springs
    that share their first vertex and offset (each in a slot of its own)."""
    from burnsim.config.files import load_experiment
    from burnsim.shell.stencil import add_stencil_forces, spring_stencil

    _, state, dyn = lattice_scene(load_experiment(name))
    rng = np.random.default_rng(4)
    x = state.lattice.positions + 0.002 * rng.standard_normal(state.lattice.positions.shape)
    doubled = np.concatenate([dyn.springs, dyn.springs[:40, ::-1]])
    rest = np.concatenate([dyn.rest_length, 0.5 * dyn.rest_length[:40]])
    stiffness = np.concatenate([dyn.stiffness, rng.uniform(1.0, 9.0, 40)])
    for springs, length, k in ((dyn.springs, dyn.rest_length, dyn.stiffness),
                               (doubled, rest, stiffness)):
        stencil = spring_stencil(springs, len(x))
        force = np.zeros((3, len(x)))
        add_stencil_forces(np.ascontiguousarray(x.T), stencil.offsets,
                           stencil.slots(k, 0.0), stencil.slots(length, 1.0), force,
                           np.empty_like(force))
        expected = spring_forces(x, springs, length, k)
        np.testing.assert_allclose(force.T, expected, rtol=0,
                                   atol=1e-12 * np.abs(expected).max())
    assert len(spring_stencil(doubled, len(x)).offsets) > len(
        spring_stencil(dyn.springs, len(x)).offsets)
