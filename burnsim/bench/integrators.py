"""The integrator suite: each scheme's largest stable ``dt``, its cost per step, and its
error against an accurate reference on a swinging sheet (Table 1's sets)."""

from __future__ import annotations

import time

import numpy as np

from burnsim.run.cases import TABLE_1


def stable(config, scheme: str, seconds: float = 2.0, substeps: int | None = None) -> bool:
    """Whether ``scheme`` (with ``substeps``, else the config's) keeps a kicked lattice
    finite, with strain under 0.5 and its energy not above the start, for ``seconds``
    [s] at the config's dt."""
    from burnsim.run.cases import lattice_scene, run_lattice
    from burnsim.shell.forces import spring_strain

    model, _, _ = lattice_scene(config)
    x, v, _, energy = run_lattice(config, seconds, kick=0.05, scheme=scheme, substeps=substeps)
    if not (np.isfinite(x).all() and np.isfinite(v).all()):
        return False
    strain = spring_strain(x, model.lattice.springs, model.lattice.rest_length)
    return bool(np.abs(strain).max() < 0.5 and energy[-1] <= energy[0])


def largest_stable_dt(table: str, scale: float, scheme: str, substeps: int | None,
                      top: float = 1.0) -> float:
    """Largest step [s] in [1e-6, top] at which ``scheme`` stays :func:`stable`
    (bisection in log dt); ``top`` itself when it is stable there."""
    from burnsim.run.cases import lattice_config

    mass, damping, *k = TABLE_1[table]

    def ok(dt: float) -> bool:
        # Built with automatic substeps (the config refuses too few), stepped with ``substeps``.
        config = lattice_config(mass=mass, damping=damping, k=k, scale=scale, dt=dt,
                                max_substeps=100_000)
        return stable(config, scheme, seconds=max(2.0, 20 * dt), substeps=substeps)

    if ok(top):
        return top
    low, high = 1e-6, top
    for _ in range(14):
        middle = float(np.sqrt(low * high))
        low, high = (middle, high) if ok(middle) else (low, middle)
    return low


def integrator_step_time(n: int, scheme: str, dt: float, scale: float,
                         steps: int = 60) -> tuple[float, int]:
    """Mean ms per step and last step's substeps of ``scheme`` on an ``(n+1) x (n+1) x 2`` lattice
    (Table 1 paper set, springs ``scale`` times), hanging from its top edge."""
    from burnsim.run.cases import lattice_config, lattice_scene, run_lattice
    from burnsim.shell.solvers import make_solver

    mass, damping, *k = TABLE_1["fig8-paper"]
    config = lattice_config(mass=mass, damping=damping, k=k, scale=scale, n=n, dt=dt,
                            gravity=(0.0, -9.81, 0.0), pins=["top"], max_substeps=100_000)
    solver = make_solver(lattice_scene(config)[0].lattice, scheme)
    started = time.perf_counter()
    run_lattice(config, steps * dt, kick=0.01, solver=solver)
    # the substeps the timed run itself took in its last step
    return 1e3 * (time.perf_counter() - started) / steps, solver.substeps


#: Table 1's sets as the shipped scenes read them (mass in 10 g, Cdamping in 10 g/s,
#: springs in N/mm): (mass [kg], Cdamping [kg/s], Kstructure, Kshear, Kflex [N/m]); and a
#: set 10,000 times stiffer than paper's.
SHIPPED_SETS = {name: (m / 100, c / 100, *(1000 * k for k in ks))
                for name, (m, c, *ks) in TABLE_1.items()}
SHIPPED_SETS["stiff (paper x 1e4)"] = (0.0045, 0.017, 5e5, 5e5, 5e5)


def integrator_rows(sets: list[str], steps_per_second: list[int], seconds: float,
                    reference_rate: int, most_substeps: int = 2000) -> list[dict]:
    """Each scheme at each dt on each set: a 9x9x2 sheet held along one edge, released
    flat under gravity, swinging down for ``seconds`` [s]. Stable: finite, no spring
    doubled. Error: the largest vertex distance from a reference run at dt = 1 /
    ``reference_rate`` s (symplectic Euler at a quarter of its stable substep where that
    takes at most 800,000 substeps, else the implicit scheme), over the sheet's side; ms
    per step of the run. Symplectic Euler needing more than ``most_substeps`` substeps a
    step is not run (too costly)."""
    from burnsim.config import stable_step_bound
    from burnsim.config.schema import SCHEMES
    from burnsim.run.cases import lattice_config, lattice_scene, run_lattice
    from burnsim.shell.forces import spring_strain
    from burnsim.shell.integrators import auto_substeps

    def config_at(name: str, dt: float):
        mass, damping, *k = SHIPPED_SETS[name]
        return lattice_config(mass=mass, damping=damping, k=k, dt=dt,
                              gravity=(0.0, 0.0, -9.81), pins=["left"], max_substeps=100_000,
                              scheme="implicit")

    warm = config_at(sets[0], 1.0 / steps_per_second[0])
    with np.errstate(all="ignore"):
        for scheme in SCHEMES:  # each scheme's first step loads its kernels: never timed
            run_lattice(warm, warm.dt, scheme=scheme)
    rows = []
    for name in sets:
        # The reference: symplectic Euler at a quarter of its stable substep (accurate, no
        # damping of its own) where that is affordable, else the implicit scheme.
        fine = config_at(name, 1.0 / reference_rate)
        fine_substeps = 4 * auto_substeps(lattice_scene(fine)[2], fine.dt, 100_000)
        affordable = fine_substeps * reference_rate * seconds <= 800_000
        by = "symplectic" if affordable else "implicit"
        reference, _, _, _ = run_lattice(fine, seconds, scheme=by,
                                         substeps=fine_substeps if affordable else None)
        for rate in steps_per_second:
            config = config_at(name, 1.0 / rate)
            model, _, dyn = lattice_scene(config)
            explicit = config.integrator.model_copy(update={"scheme": "explicit"})
            bound = stable_step_bound(config.model_copy(update={"integrator": explicit}))
            substeps = auto_substeps(dyn, config.dt, 100_000)
            for scheme, traits in SCHEMES.items():
                row = {"set": name, "dt": 1.0 / rate, "scheme": scheme, "reference": by}
                if traits.step_bounded and config.dt > bound:
                    rows.append({**row, "note": f"refused (stable below {bound:.2g} s)"})
                    continue
                if traits.substepped and substeps > most_substeps:
                    rows.append({**row, "note": f"not run ({substeps} substeps a step)"})
                    continue
                started = time.perf_counter()
                with np.errstate(all="ignore"):
                    x, _, _, _ = run_lattice(config, seconds, scheme=scheme)
                ms = 1e3 * (time.perf_counter() - started) / round(seconds * rate)
                strain = spring_strain(x, model.lattice.springs, model.lattice.rest_length)
                stable = bool(np.isfinite(x).all() and np.abs(strain).max() < 1.0)
                rows.append({**row, "stable": stable, "ms_per_step": ms,
                             "error": float(np.abs(x - reference).max() / 0.3) if stable
                             else float("nan")})
    return rows
