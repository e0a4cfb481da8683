"""The lattice's solvers and the forces they take, checked against what they derive from:
forces against finite differences of their energy, Jacobians against finite differences
of the forces, and one solver interface for every scheme."""

from __future__ import annotations

import numpy as np
import pytest

from burnsim.config.schema import SCHEMES
from burnsim.run.cases import lattice_config, lattice_scene
from burnsim.shell.forces import spring_forces, wind_force
from burnsim.shell.implicit import apply_stiffness, spring_blocks
from burnsim.shell.solvers import Control, make_solver
from burnsim.shell.state import LatticeState

#: Central-difference step [m] and the agreement it gives on these lattices [1].
STEP = 1e-7
AGREEMENT = 1e-5


def strained_lattice(seed: int = 3):
    """A 4^2 lattice with every vertex moved by up to a fifth of a spacing (springs both
    stretched and compressed), its dynamics and its positions (V, 3) [m]."""
    model, state, dyn = lattice_scene(lattice_config(n=4, k=(50.0, 30.0, 20.0)))
    rng = np.random.default_rng(seed)
    x = model.lattice.rest + 0.2 * (0.3 / 4) * rng.uniform(-1, 1, model.lattice.rest.shape)
    return model, state, dyn, x


def spring_energy(x, dyn) -> float:
    length = np.linalg.norm(x[dyn.springs[:, 1]] - x[dyn.springs[:, 0]], axis=1)
    return float(0.5 * np.sum(dyn.stiffness * (length - dyn.rest_length) ** 2))


def test_spring_forces_are_minus_the_gradient_of_the_spring_energy():
    _, _, dyn, x = strained_lattice()
    force = spring_forces(x, dyn.springs, dyn.rest_length, dyn.stiffness)
    numeric = np.zeros_like(x)
    for index in np.ndindex(*x.shape):
        up, down = x.copy(), x.copy()
        up[index] += STEP
        down[index] -= STEP
        numeric[index] = -(spring_energy(up, dyn) - spring_energy(down, dyn)) / (2 * STEP)
    assert np.abs(force - numeric).max() <= AGREEMENT * np.abs(force).max()


def test_the_stiffness_blocks_are_minus_the_force_jacobian_where_springs_are_stretched():
    """``K = -df/dx`` exactly for stretched springs; the implicit scheme drops the negative
    transverse term of compressed ones (so K stays positive semi-definite), which is the
    difference there and nowhere else."""
    _, _, dyn, x = strained_lattice()
    length = np.linalg.norm(x[dyn.springs[:, 1]] - x[dyn.springs[:, 0]], axis=1)
    stretched = length >= dyn.rest_length
    springs, rest, stiffness = (dyn.springs[stretched], dyn.rest_length[stretched],
                                dyn.stiffness[stretched])
    blocks = spring_blocks(x, springs, rest, stiffness)
    rng = np.random.default_rng(0)
    for _ in range(5):
        direction = rng.standard_normal(x.shape)
        change = (spring_forces(x + STEP * direction, springs, rest, stiffness)
                  - spring_forces(x - STEP * direction, springs, rest, stiffness)) / (2 * STEP)
        applied = apply_stiffness(blocks, springs, direction)
        assert np.abs(applied + change).max() <= AGREEMENT * np.abs(applied).max()


def test_the_wind_drag_blocks_are_minus_the_velocity_jacobian_of_the_wind_force():
    _, _, _, x = strained_lattice()
    rng = np.random.default_rng(1)
    v = 0.3 * rng.standard_normal(x.shape)
    area = np.full(len(x), 1e-3)
    wind = np.array([0.5, -2.0, 3.0])
    _, blocks = wind_force(x, v, area, wind, 1.2)
    for _ in range(5):
        direction = rng.standard_normal(x.shape)
        change = (wind_force(x, v + 1e-6 * direction, area, wind, 1.2)[0]
                  - wind_force(x, v - 1e-6 * direction, area, wind, 1.2)[0]) / 2e-6
        applied = np.einsum("vij,vj->vi", blocks, direction)
        assert np.abs(applied + change).max() <= AGREEMENT * np.abs(applied).max()


@pytest.mark.parametrize("scheme", sorted(SCHEMES))
def test_a_solver_steps_into_another_state_as_it_steps_in_place(scheme):
    """``step(state_in, state_out, ...)``: into a second state the same positions and
    velocities as in place, and ``state_in`` untouched."""
    config = lattice_config(n=4, gravity=(0.0, 0.0, -9.81), pins=["left"], scheme=scheme,
                            dt=1e-3 if SCHEMES[scheme].step_bounded else 1 / 30)
    model, state, _ = lattice_scene(config)
    lattice = model.lattice
    control = Control(state.lattice.mass[:, None] * lattice.physics.gravity[None, :])
    in_place = LatticeState.at_rest(lattice)
    make_solver(lattice).step(in_place, in_place, control, None, config.dt)
    start = LatticeState.at_rest(lattice)
    out = LatticeState.at_rest(lattice)
    make_solver(lattice).step(start, out, control, None, config.dt)
    assert np.array_equal(out.positions, in_place.positions)
    assert np.array_equal(out.velocities, in_place.velocities)
    assert np.array_equal(start.positions, lattice.rest)
    assert not np.array_equal(out.positions, lattice.rest)  # it moved: gravity pulled


def test_a_symplectic_solver_reports_the_substeps_its_step_took():
    """The substeps a bench prints are the ones the step it timed took: at a quarter of the
    step fraction, about four times as many."""
    base = lattice_config(n=4, k=(50.0, 50.0, 50.0), gravity=(0.0, 0.0, -9.81), pins=["left"])
    counts = []
    for fraction in (0.8, 0.2):
        config = base.model_copy(update={"integrator": base.integrator.model_copy(
            update={"step_fraction": fraction})})
        model, state, _ = lattice_scene(config)
        solver = make_solver(model.lattice)
        control = Control(state.lattice.mass[:, None] * model.lattice.physics.gravity[None, :])
        solver.step(state.lattice, state.lattice, control, None, config.dt)
        counts.append(solver.substeps)
    assert counts[0] > 1
    assert counts[1] == pytest.approx(4 * counts[0], rel=0.1)
