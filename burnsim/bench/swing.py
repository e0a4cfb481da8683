"""The swing suite: how each scheme keeps a swinging sheet's energy, the measure of a solver
that neither pumps energy in nor damps it away.

Each scene's sheet, undamped, held along one edge and released flat under gravity, is
stepped for a while at the scene's ``dt`` by each scheme: the largest gain and the largest
loss of its mechanical energy over the swing's energy (the largest drop of its weight's
potential energy: what an undamped swing turns into motion, and a damped one would too,
had it not lost it), the most couples turned over, the most crossings of its mid-surface
with itself (an edge through a triangle, :func:`burnsim.run.metrics.sheet_crossings`, every
:data:`CROSSING_EVERY` steps), the substeps of its last step and ms per step. Each scheme
is measured by
the energy it conserves: the two-face lattice's springs, kinetic and gravity energy for the
schemes that step both faces, the mid-surface shell's for ``midsurface``
(:meth:`burnsim.shell.solvers.MidSurfaceSolver.energy`).
"""

from __future__ import annotations

import time

import numpy as np

#: The schemes the suite swings (the explicit one is stable only far below these dt).
SCHEMES = ("symplectic", "implicit", "midsurface")
#: Steps between two looks for the mid-surface crossing itself [1] (a third of a second at
#: 1/30 s: a fold through the sheet lasts longer than that).
CROSSING_EVERY = 10


def swing_energy(name: str, scheme: str, seconds: float,
                 lattice_cells: int | None = None, restitution: float | None = None) -> dict:
    """One scheme's swing of ``name``'s sheet for ``seconds`` [s] (module docstring), on a
    lattice of ``lattice_cells`` per side if given, its self-contact's restitution
    ``restitution`` [1] if given; a scheme that goes non-finite or that
    the config refuses is a row saying so."""
    from burnsim.bench.materials import mechanical_energy, sheet_config
    from burnsim.errors import BurnsimError
    from burnsim.run.metrics import evaluate, sheet_crossings
    from burnsim.run.model import build_model, lattice_solver
    from burnsim.run.state import initial_state
    from burnsim.run.step import step
    from burnsim.shell.solvers import dynamics

    row = {"experiment": name, "scheme": scheme}
    try:
        config = sheet_config(name, ["left"], seconds, damping_rate=0.0, scheme=scheme,
                              lattice_cells=lattice_cells, restitution=restitution)
        model = build_model(config, np.random.default_rng(0))
        state = initial_state(model)
        solver = lattice_solver(model)
    except BurnsimError as exc:
        return {**row, "note": str(exc)}
    lattice, gravity = model.lattice, model.lattice.physics.gravity

    def energy(ls):
        if hasattr(solver, "energy"):
            return solver.energy(ls)
        return mechanical_energy(ls.positions, ls.velocities, dynamics(lattice, ls), gravity)

    start = energy(state.lattice)

    def weight(ls):
        return -float(np.sum(ls.mass * (ls.positions @ gravity)))

    level = weight(state.lattice)
    values, drop, inverted, crossed, elapsed = [], [], 0.0, 0, 0.0
    with np.errstate(all="ignore"):
        for index in range(config.total_steps):
            began = time.perf_counter()
            step(model, state, solver)
            elapsed += time.perf_counter() - began
            ls = state.lattice
            if not np.isfinite(ls.positions).all():
                return {**row, "note": f"non-finite at t = {state.time:.2f} s"}
            values.append(energy(ls))
            drop.append(level - weight(ls))
            inverted = max(inverted, evaluate(model, state)["inverted_couples"])
            if index % CROSSING_EVERY == CROSSING_EVERY - 1:
                crossed = max(crossed, int(sheet_crossings(model, state)))
    drift = (np.array(values) - start) / max(drop)
    return {**row, "lattice": lattice.nx + 1, "gain": float(max(drift.max(), 0.0)),
            "loss": float(max(-drift.min(), 0.0)), "inverted": inverted,
            "crossings": crossed, "substeps": solver.substeps,
            "ms_per_step": 1e3 * elapsed / config.total_steps}


def swing_energy_rows(names: list[str], seconds: float = 10.0,
                      schemes: tuple[str, ...] = SCHEMES,
                      lattice_cells: int | None = None,
                      restitution: float | None = None) -> list[dict]:
    """:func:`swing_energy` for every scene in ``names`` and scheme in ``schemes`` (on a
    lattice of ``lattice_cells`` per side, and with a self-contact's restitution
    ``restitution``, if given), after a short untimed swing per scheme
    that loads its kernels."""
    for scheme in schemes:
        swing_energy(names[0], scheme, 0.1)
    return [swing_energy(name, scheme, seconds, lattice_cells, restitution) for name in names
            for scheme in schemes]
