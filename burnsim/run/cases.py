"""Small programmatic lattice cases shared by the benchmarks and the tests: Table 1, a
sheet that never catches fire, and its run."""

from __future__ import annotations

import numpy as np

from burnsim.config import Experiment
from burnsim.config.files import validate
from burnsim.run.model import Model, build_model
from burnsim.run.state import State, initial_state
from burnsim.shell.integrators import Dynamics
from burnsim.shell.solvers import Control, Solver, dynamics, make_solver

#: Table 1 of the paper without V0 and Cp: mass [kg], Cdamping, Kstructure, Kshear, Kflex.
TABLE_1 = {
    "fig8-paper": (0.45, 1.7, 0.05, 0.05, 0.05),
    "fig9-cloth": (1.45, 2.5, 0.3, 0.01, 0.04),
    "fig10-hard-paper": (10.45, 1.7, 0.5, 0.01, 0.001),
    "fig11-silk": (6.45, 2.5, 0.01, 0.01, 0.01),
}


def lattice_config(mass=0.45, damping=1.7, k=(0.05, 0.05, 0.05), scale=1.0, n=8, dt=1 / 30,
                   scheme="symplectic", gravity=(0.0, 0.0, 0.0), pins=(), substeps=None,
                   max_substeps=2000, thickness=0.02, **lattice) -> Experiment:
    """A 0.3 m sheet with an ``n x n`` lattice that never catches fire (it starts at
    t = 1000 s): springs ``k`` times ``scale`` [N/m], no ground."""
    raw = {
        "name": "lattice",
        "steps": 10,
        "dt": dt,
        "sheet": {"side": 0.3, "cells": max(16, n), "material": {"V0": 1.0}},
        "ignition": {"points": [{"x": 0.15, "y": 0.15, "time": 1000.0}]},
        "lattice": {"nx": n, "ny": n, "mass": mass, "Cdamping": damping, "thickness": thickness,
                    "Kstructure": k[0] * scale, "Kshear": k[1] * scale, "Kflex": k[2] * scale,
                    "heat_source": "flame_points", **lattice},
        "integrator": {"scheme": scheme, "substeps": substeps, "max_substeps": max_substeps},
        "environment": {"gravity": list(gravity), "pinned_edges": list(pins)},
    }
    return validate(raw, "lattice scene")


def lattice_scene(config: Experiment) -> tuple[Model, State, Dynamics]:
    """Model, state and the integrators' view of a config's lattice."""
    model = build_model(config, np.random.default_rng(config.seed))
    state = initial_state(model)
    return model, state, dynamics(model.lattice, state.lattice)


def run_lattice(config: Experiment, seconds: float, kick: float = 0.0, seed: int = 0,
                scheme: str | None = None, substeps: int | None = None,
                solver: Solver | None = None, state: State | None = None):
    """Step the bare lattice (no fire) under gravity for ``seconds`` [s].

    ``kick`` displaces the free vertices by that share of the lattice spacing
    (seeded). ``scheme`` and ``substeps`` override the config's integrator (so
    the explicit scheme, or symplectic Euler with too few substeps, can be run
    past the step the config would refuse); ``solver``, when given, steps it instead
    (a solver of the same config's lattice: its substeps are then the caller's to read), and
    from ``state`` when given (one of the same config's: it is stepped in place).
    Returns positions, velocities, dynamics and the energy (kinetic + springs) [J] at
    the start and after every step.
    """
    model, built, dyn = lattice_scene(config)
    state = state or built
    lattice, ls = model.lattice, state.lattice
    dyn = dynamics(lattice, ls)
    x, v = ls.positions, ls.velocities
    rng = np.random.default_rng(seed)
    x += kick * 0.3 / lattice.nx * rng.standard_normal(x.shape) * (dyn.inverse_mass > 0)[:, None]
    control = Control(dyn.mass[:, None] * lattice.physics.gravity[None, :])
    solver = solver or make_solver(lattice, scheme, substeps)

    def total():
        length = np.linalg.norm(x[dyn.springs[:, 1]] - x[dyn.springs[:, 0]], axis=1)
        springs = 0.5 * np.sum(dyn.stiffness * (length - dyn.rest_length) ** 2)
        return springs + 0.5 * np.sum(dyn.mass * np.sum(v**2, axis=1))

    energy = [total()]
    with np.errstate(all="ignore"):
        for _ in range(int(round(seconds / config.dt))):
            solver.step(ls, ls, control, None, config.dt)
            energy.append(total())
    return x, v, dyn, np.array(energy)
