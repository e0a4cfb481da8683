"""The mid-surface shell (``integrator.scheme = "midsurface"``): its forces are its energy's,
its substep bound holds, it neither pumps nor damps a swing, no couple turns over, and it
bends, clamps and curls as the sheet's B and the fire's rest curvature say."""

from __future__ import annotations

import numpy as np
import pytest

from burnsim.bench.materials import sheet_config
from burnsim.config.files import load_experiment, validate
from burnsim.run.cases import lattice_config, lattice_scene
from burnsim.run.metrics import evaluate
from burnsim.run.model import build_model, lattice_solver
from burnsim.run.state import initial_state
from burnsim.run.step import step
from burnsim.shell.frequency import frequency_bound
from burnsim.shell.lattice import bending_stiffness
from burnsim.shell.midsurface import bending_energy, shell_forces
from burnsim.shell.solvers import make_solver
from burnsim.shell.step import step_lattice
from tests.test_shell import circle_curvature

SIDE = 0.3


def bent_sheet(n: int = 4, seed: int = 2):
    """A 4^2 mid-surface solver and its couples moved by up to a fifth of a spacing, with a
    rest curvature at every couple (targets) and burnt-down weights here and there."""
    model, state, _ = lattice_scene(lattice_config(n=n, k=(50.0, 20.0, 10.0), thickness=0.003,
                                                   scheme="midsurface", pins=["left"]))
    solver = make_solver(model.lattice)
    rng = np.random.default_rng(seed)
    couples = model.lattice.couples
    rest = model.lattice.rest.reshape(2, couples, 3).mean(axis=0)
    x = rest + 0.2 * (SIDE / n) * rng.uniform(-1, 1, rest.shape)
    ls = state.lattice
    ls.curvature[:] = rng.uniform(-20, 20, ls.curvature.shape)
    ls.spring_weight[:] = rng.uniform(0.3, 1.0, ls.spring_weight.shape)  # some slack (< 0.5)
    return solver, ls, x


def energy_and_forces(solver, ls, x):
    mid = solver.mid
    stiffness, rest, slack, triples, twist = solver._weighted(ls)
    targets = solver._targets(ls, solver._normals(x, ls))  # held fixed, as within a step

    def energy(points):
        length = np.linalg.norm(points[mid.springs[:, 1]] - points[mid.springs[:, 0]], axis=1)
        stored = np.where(slack & (length < rest), 0.0, stiffness * (length - rest) ** 2)
        return (bending_energy(solver._with_anchors(points), mid, triples, twist, targets)
                + 0.5 * np.sum(stored))

    force = shell_forces(solver._with_anchors(x), mid, rest, stiffness, slack, triples,
                         twist, targets)[:len(x)]
    return energy, force


def test_the_shell_forces_are_minus_the_gradient_of_its_energy():
    solver, ls, x = bent_sheet()
    energy, force = energy_and_forces(solver, ls, x)
    numeric = np.zeros_like(x)
    step = 1e-7
    for index in np.ndindex(*x.shape):
        up, down = x.copy(), x.copy()
        up[index] += step
        down[index] -= step
        numeric[index] = -(energy(up) - energy(down)) / (2 * step)
    assert np.abs(force - numeric).max() <= 1e-5 * np.abs(force).max()


def highest_frequency(solver, ls, x) -> float:
    """The largest ``sqrt(|eigenvalue|)`` of ``M^-1 K`` [rad/s] over the free couples,
    ``K`` the forces' Jacobian at ``x`` by finite differences."""
    _, base = energy_and_forces(solver, ls, x)
    size = x.size
    jacobian = np.zeros((size, size))
    for k in range(size):
        moved = x.copy().ravel()
        moved[k] += 1e-7
        _, force = energy_and_forces(solver, ls, moved.reshape(x.shape))
        jacobian[:, k] = -(force - base).ravel() / 1e-7
    free = ~solver.held
    mass = ls.mass.reshape(2, -1).sum(axis=0)
    dofs = np.repeat(free, 3)
    scaled = jacobian[np.ix_(dofs, dofs)] / np.repeat(mass[free], 3)[:, None]
    return float(np.sqrt(np.abs(np.linalg.eigvals(scaled)).max()))


def bound_of(solver, ls, x) -> float:
    mass = ls.mass.reshape(2, -1).sum(axis=0)
    stiffness, rest, slack, triples, twist = solver._weighted(ls)
    return frequency_bound(solver.mid, solver._with_anchors(x), rest, stiffness, slack,
                           triples, twist,
                           solver._with_anchors(np.where(solver.held, 0.0, 1 / mass)))


@pytest.mark.parametrize("seed", [2, 3, 4])
def test_the_frequency_bound_is_above_the_highest_frequency(seed):
    """The bound against the largest eigenvalue of ``M^-1 K`` at a strained, bent state with
    burnt-down weights (slack springs among them): above it, and within 1.5 of it."""
    solver, ls, x = bent_sheet(seed=seed)
    highest, bound = highest_frequency(solver, ls, x), bound_of(solver, ls, x)
    assert highest <= bound < 1.5 * highest


@pytest.mark.parametrize("name", ["paper", "cloth"])
def test_the_frequency_bound_of_a_scene_sheet_wastes_few_substeps(name):
    """On the scene's own sheet at rest (corners a quarter of a couple's mass, a held edge
    for the cloth), the bound is within 10% of the highest frequency: Gershgorin's row
    sums, 2 k per spring at each end, were 10-41% above it on 17^2 (hard-paper 10%, paper
    38%, cloth 41%): substeps spent for nothing."""
    model, state, _ = lattice_scene(load_experiment(name, ["lattice.nx=8", "lattice.ny=8"]))
    solver = make_solver(model.lattice)
    ls = state.lattice
    x = ls.positions.reshape(2, -1, 3).mean(axis=0)
    highest, bound = highest_frequency(solver, ls, x), bound_of(solver, ls, x)
    assert highest <= bound < 1.1 * highest


def swing(name: str, seconds: float):
    """The scene's sheet, undamped, held along one edge and released flat under gravity,
    stepped by the midsurface scheme: its energy after each step over the peak kinetic
    energy of the swing, its most couples turned over, and its faces' distance."""
    config = sheet_config(name, ["left"], seconds, damping_rate=0.0)
    raw = config.model_dump(mode="json", exclude_none=True)
    raw["integrator"]["scheme"] = "midsurface"
    # the integrator's own energy: contact, where a fold meets the sheet, opens an overlap
    # with a speed apart (inelastic, but not energy-free), and is tested on its own
    raw["lattice"].pop("self_contact", None)
    config = validate(raw, f"{name} swinging")
    model = build_model(config, np.random.default_rng(0))
    state = initial_state(model)
    solver = lattice_solver(model)
    start = solver.energy(state.lattice)
    energy, kinetic, inverted = [], [], 0.0
    for _ in range(config.total_steps):
        step(model, state, solver)
        ls = state.lattice
        energy.append(solver.energy(ls))
        kinetic.append(0.5 * np.sum(ls.mass * np.sum(ls.velocities**2, axis=1)))
        inverted = max(inverted, evaluate(model, state)["inverted_couples"])
    faces = state.lattice.positions.reshape(2, -1, 3)
    thickness = np.linalg.norm(faces[1] - faces[0], axis=1)
    return (np.array(energy) - start) / max(kinetic), inverted, thickness, model


@pytest.mark.slow
@pytest.mark.parametrize("name", ["paper", "cloth", "hard-paper", "silk"])
def test_an_undamped_swing_keeps_its_energy_and_no_couple_turns_over(name):
    """10 s of swinging at the scene's dt on its own lattice: the energy stays within 2% of
    the swing's peak kinetic energy (velocity Verlet below its frequency bound), the faces
    stay the lattice's thickness apart and none swaps sides."""
    drift, inverted, thickness, model = swing(name, 10.0)
    assert np.abs(drift).max() < 0.02
    assert inverted == 0
    np.testing.assert_allclose(thickness, model.lattice.physics.thickness, rtol=1e-9)


@pytest.mark.slow
@pytest.mark.parametrize("name", ["paper", "cloth", "hard-paper", "silk"])
def test_a_swinging_sheet_with_its_self_contact_never_passes_through_itself(name):
    """The same swing with the scene's self-contact, as ``burnsim bench swing`` runs it: no
    edge of the mid-surface ever crosses a triangle of it (looked for every third of a
    second; silk without its contact, at step_fraction 0.2, crossed itself in 38
    places)."""
    from burnsim.bench.swing import swing_energy

    row = swing_energy(name, "midsurface", 10.0)
    assert row["crossings"] == 0
    assert row["inverted"] == 0


@pytest.mark.slow
@pytest.mark.parametrize("name", ["paper", "silk", "curtain"])
def test_with_its_self_contact_elastic_a_swing_keeps_its_energy_and_never_crosses(name):
    """The swing with the scene's self-contact, made elastic (restitution 1): the contact
    takes no energy, so what the swing gains or loses is the solver's, within 2%, and the
    sheet still never passes through itself. (At the scenes' restitution 0 the limp
    sheets lose more as they fold onto themselves: that is the contact's, by design.)"""
    from burnsim.bench.swing import swing_energy

    elastic = swing_energy(name, "midsurface", 10.0, restitution=1.0)
    assert max(elastic["gain"], elastic["loss"]) < 0.02
    assert elastic["crossings"] == 0 and elastic["inverted"] == 0


def cantilever_droop(n: int, stiffness: float) -> tuple[float, float]:
    """A 0.3 m sheet of 50 g/m^2 held along its left edge, settled under gravity: its tip's
    droop [m] and ``q l^4 / (8 B)`` [m]."""
    mass = 0.05 * SIDE**2
    config = lattice_config(mass=mass, damping=8 * mass, k=(stiffness,) * 3, n=n, dt=1 / 30,
                            scheme="midsurface", gravity=(0, 0, -9.81), pins=["left"],
                            thickness=0.01)
    model, state, _ = lattice_scene(config)
    lattice, ls = model.lattice, state.lattice
    solver = make_solver(lattice)
    for k in range(150):
        step_lattice(lattice, ls, solver, k * config.dt, config.dt)
    mid = ls.positions.reshape(2, n + 1, n + 1, 3).mean(axis=0)
    expected = 0.05 * 9.81 * SIDE**4 / (8 * bending_stiffness(stiffness, stiffness,
                                                                stiffness, 0.01))
    return -float(mid[:, -1, 2].mean()), expected


@pytest.mark.slow
def test_a_held_edge_clamps_and_the_droop_is_the_bending_stiffness_s():
    """Clamped, not hinged: the tip droops ``q l^4 / (8 B)`` (small droop), within 10% on
    16^2 and closer on 32^2; a hinge would let it hang down."""
    coarse, expected = cantilever_droop(16, 150.0)
    fine, _ = cantilever_droop(32, 150.0)
    assert expected < 0.05 * SIDE  # a small droop: beam theory holds
    assert coarse == pytest.approx(expected, rel=0.1)
    assert abs(fine / expected - 1) < abs(coarse / expected - 1)


def test_a_uniformly_heated_strip_curls_to_alpha_dT_over_t():
    """The heat difference turns into rest curvature (eqs. 4-6), which the mid-surface
    bends to: ``alpha dT / t`` along x, the edges up toward the hot top face."""
    n, thickness, alpha = 8, 0.02, 0.05
    mass = 0.08 * SIDE**2
    config = lattice_config(mass=mass, damping=5 * mass, k=(50, 50, 50), n=n, dt=1 / 30,
                            scheme="midsurface", thickness=thickness, alpha=alpha)
    model, state, _ = lattice_scene(config)
    lattice, ls = model.lattice, state.lattice
    solver = make_solver(lattice)
    for k in range(60):
        ls.heat = np.zeros(len(ls.positions))
        if k < 30:
            ls.heat[lattice.couples:] = config.dt  # 1 unit of heat per second, for 1 s
        step_lattice(lattice, ls, solver, k * config.dt, config.dt)
    mid = ls.positions.reshape(2, n + 1, n + 1, 3).mean(axis=0)
    rows = np.array([circle_curvature(mid[j][:, [0, 2]]) for j in range(n + 1)])
    assert rows == pytest.approx(alpha * 1.0 / thickness, rel=0.05)
    assert (mid[:, [0, -1], 2] > mid[:, [n // 2], 2]).all()
