"""Benchmarks: speed against error, printed as tables (never asserted in tests).

``burnsim bench spread`` measures the front solvers on the flat point-source
case, whose exact arrival time is ``distance / V``, next to scikit-fmm when
it is installed, and the time per simulation step of a flat burn.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from functools import partial

import numpy as np

from burnsim.config.files import load_experiment
from burnsim.fire.spread import arrival_times
from burnsim.run.scenes import TABLE_1
from burnsim.run.simulate import simulate

SPEED = 0.5  # m/s, on a unit sheet


def timed(solve, repeats: int) -> tuple[object, float]:
    """``solve()``'s result and the median of ``repeats`` wall times of it [s]."""
    seconds = []
    for _ in range(max(1, repeats)):
        started = time.perf_counter()
        result = solve()
        seconds.append(time.perf_counter() - started)
    return result, float(np.median(seconds))


@dataclass(frozen=True)
class AccuracyRow:
    """One solver at one resolution: max relative error over cells >= 0.1 L from the source."""

    method: str
    cells: int
    max_error: float
    seconds: float


def point_source_case(cells: int) -> tuple[np.ndarray, np.ndarray, float, np.ndarray]:
    """Flat unit sheet, one source cell at the centre: (ignited, exact times [s], h, far mask)."""
    spacing = 1.0 / cells
    centre = cells // 2
    ignited = np.zeros((cells, cells), bool)
    ignited[centre, centre] = True
    rows, cols = np.mgrid[0:cells, 0:cells]
    distance = np.hypot(rows - centre, cols - centre) * spacing
    return ignited, distance / SPEED, spacing, distance >= 0.1


def _max_error(times: np.ndarray, exact: np.ndarray, far: np.ndarray) -> float:
    return float(np.max(np.abs(times[far] - exact[far]) / exact[far]))


def spread_accuracy(cells: int, method: str) -> AccuracyRow:
    """Error and solve time of ``method`` on the uniform point source: 'eikonal', 'moore'
    or 'von_neumann' from the source cell as a mask, 'eikonal (point)' from the point
    (factored), or 'skfmm' (order 2, from the source cell)."""
    ignited, exact, spacing, far = point_source_case(cells)
    speed = np.full(ignited.shape, SPEED)
    started = time.perf_counter()
    if method == "skfmm":
        import skfmm

        # Zero contour half a cell around the source cell's centre, as a small disk start.
        phi = exact * SPEED - 0.5 * spacing
        times = np.asarray(skfmm.travel_time(phi, speed, dx=spacing, order=2))
        times = times + 0.5 * spacing / SPEED
    elif method == "eikonal (point)":
        centre = (cells // 2 + 0.5) * spacing
        times = arrival_times(speed, None, spacing, points=[[centre, centre]])
    else:
        times = arrival_times(speed, ignited, spacing, method=method)
    seconds = time.perf_counter() - started
    return AccuracyRow(method, cells, _max_error(times, exact, far), seconds)


def spread_step_time(cells: int, seconds: float = 10.0) -> tuple[float, int]:
    """Mean ms per step of a flat ``spread-circle`` burn at ``cells`` for ``seconds`` [s]."""
    config = load_experiment("spread-circle", [f"sheet.cells={cells}", f"duration={seconds}"])
    result = simulate(config)
    return 1e3 * result.wall_time / result.steps, result.steps


def markdown_table(header: list[str], rows: list[list[str]]) -> str:
    """A Markdown table (what ``burnsim bench`` prints, ready for the README)."""
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(row) + " |" for row in rows]
    return "\n".join(lines)


def format_table(header: list[str], rows: list[list[str]]) -> str:
    """A plain-text table with aligned columns."""
    widths = [max(len(r[i]) for r in [header, *rows]) for i in range(len(header))]
    lines = ["  ".join(h.ljust(w) for h, w in zip(header, widths, strict=True))]
    lines += ["  ".join(c.ljust(w) for c, w in zip(r, widths, strict=True)) for r in rows]
    return "\n".join(lines)


def stable(config, scheme: str, seconds: float = 2.0, substeps: int | None = None) -> bool:
    """Whether ``scheme`` (with ``substeps``, else the config's) keeps a kicked lattice
    finite, with strain under 0.5 and its energy not above the start, for ``seconds``
    [s] at the config's dt."""
    from burnsim.run.scenes import lattice_scene, run_lattice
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
    from burnsim.run.scenes import TABLE_1, lattice_config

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
    """Mean ms per step and substeps of ``scheme`` on an ``(n+1) x (n+1) x 2`` lattice
    (Table 1 paper set, springs ``scale`` times), hanging from its top edge."""
    from burnsim.run.scenes import TABLE_1, lattice_config, lattice_scene, run_lattice
    from burnsim.shell.integrators import auto_substeps

    mass, damping, *k = TABLE_1["fig8-paper"]
    config = lattice_config(mass=mass, damping=damping, k=k, scale=scale, n=n, dt=dt,
                            gravity=(0.0, -9.81, 0.0), pins=["top"], max_substeps=100_000)
    _, _, dyn = lattice_scene(config)
    substeps = auto_substeps(dyn, dt, 100_000) if scheme == "symplectic" else 1
    started = time.perf_counter()
    run_lattice(config, steps * dt, kick=0.01, scheme=scheme)
    return 1e3 * (time.perf_counter() - started) / steps, substeps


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
    started = time.perf_counter()
    for _ in range(repeats):
        move(pool, spec, np.array([0.0, 0.0, -9.81]), np.zeros(3), 1 / 30)
        cool(pool, spec, 1 / 30)
        heat = heat_to_vertices(pool, spec, vertices, 1.0, dmin, 1 / 30)
    ms = 1e3 * (time.perf_counter() - started) / repeats
    exact = heat_to_vertices(pool, exact_spec, vertices, 1.0, dmin, 1 / 30)
    error = float(np.max(np.abs(heat - exact) / exact)) if binned else 0.0
    return ms, error


# --- The whole suite (``burnsim bench``): each section a list of rows (dicts) -------------

#: Processes of a step, as DESIGN.md lists them, and the function that runs each.
PROCESSES = {
    "spread": ("burnsim/fire/spread.py", "advance"),
    "particles": ("burnsim/run/step.py", "flames"),
    "heat (eqs. 2, 3)": ("burnsim/run/sheet.py", "receive_heat_and_pyrolysis"),
    "deformation": ("burnsim/run/sheet.py", "curl_rest_shape"),
    "forces": ("burnsim/run/sheet.py", "outer_forces"),
    "integrator": ("burnsim/run/sheet.py", "integrate"),
    "FFD": ("burnsim/run/sheet.py", "embed_sheet"),
    "Melek": ("burnsim/run/sheet.py", "step_melek"),
    "metrics": ("burnsim/run/metrics.py", "evaluate"),
    "recording": ("burnsim/recording/rerun_recorder.py", "frame"),
}


def dense_rule_times(cells: int, method: str) -> tuple[np.ndarray, float]:
    """The paper's neighbour rule written the plain way: ``T = min(T, T(n) + d / V)`` over
    the whole grid with ``scipy.ndimage.grey_erosion``, repeated until nothing changes
    (uniform speed). Returns the arrival times [s] of :func:`point_source_case` and
    the seconds it took."""
    from scipy import ndimage

    ignited, _, spacing, _ = point_source_case(cells)
    diagonal = np.sqrt(2.0) if method == "moore" else np.inf
    structure = -spacing / SPEED * np.array([[diagonal, 1, diagonal], [1, 0, 1],
                                              [diagonal, 1, diagonal]])
    started = time.perf_counter()
    times = np.where(ignited, 0.0, np.inf)
    while True:
        relaxed = np.minimum(times, ndimage.grey_erosion(times, structure=structure,
                                                         mode="constant", cval=np.inf))
        if np.array_equal(relaxed, times):
            return times, time.perf_counter() - started
        times = relaxed


#: The speed gradient of :func:`gradient_case` [1/s]: the speed grows from 0.25 to 0.75 m/s
#: across the unit sheet.
GRADIENT = 0.5


def gradient_case(cells: int) -> tuple[np.ndarray, np.ndarray]:
    """Flat unit sheet, speed ``v = V + G (x - x_s)`` growing along x, a point source at
    the centre cell: (speed (N, N) [m/s], exact times (N, N) [s]). Rays bend towards the
    faster side; the exact time is ``arccosh(1 + G^2 r^2 / (2 v_s v)) / G`` (a linear
    speed gradient)."""
    spacing = 1.0 / cells
    centre = cells // 2
    rows, cols = np.mgrid[0:cells, 0:cells]
    dx, dy = (cols - centre) * spacing, (rows - centre) * spacing
    speed = SPEED + GRADIENT * dx
    exact = np.arccosh(1.0 + GRADIENT**2 * (dx**2 + dy**2) / (2.0 * SPEED * speed)) / GRADIENT
    return speed, exact


def case_fields(case: str, cells: int) -> tuple[np.ndarray, np.ndarray]:
    """Speed (N, N) [m/s] and exact times (N, N) [s] of ``case`` ('uniform' or 'gradient')."""
    if case == "gradient":
        return gradient_case(cells)
    _, exact, _, _ = point_source_case(cells)
    return np.full(exact.shape, SPEED), exact


def skfmm_times(cells: int, order: int, start: str,
                case: str = "uniform") -> tuple[np.ndarray, float]:
    """scikit-fmm's ``travel_time`` on a point-source ``case``, from the source cell (a
    zero contour half a cell around it) or from a 4-cell disk, each cell then adding the
    exact time of its nearest point of the contour."""
    import skfmm

    _, distance, spacing, _ = point_source_case(cells)
    distance = distance * SPEED
    speed, exact = case_fields(case, cells)
    radius = (0.5 if start == "cell" else 4.0) * spacing
    # The exact time on the contour, at the point on the way from the source to each cell.
    centre = cells // 2
    rows, cols = np.mgrid[0:cells, 0:cells]
    scale = radius / np.maximum(distance, 1e-300)
    dx, dy = (cols - centre) * spacing * scale, (rows - centre) * spacing * scale
    on_contour = np.full(exact.shape, radius / SPEED)
    if case == "gradient":
        on_contour = np.arccosh(1.0 + GRADIENT**2 * (dx**2 + dy**2)
                                / (2.0 * SPEED * (SPEED + GRADIENT * dx))) / GRADIENT
    started = time.perf_counter()
    times = np.asarray(skfmm.travel_time(distance - radius, speed, dx=spacing, order=order))
    seconds = time.perf_counter() - started
    return times + on_contour, seconds


def spread_rows(sizes: list[int], dense_up_to: int,
                cases: tuple[str, ...] = ("uniform", "gradient"),
                repeats: int = 3) -> list[dict]:
    """Max and mean relative arrival error (cells >= 0.1 L from the source) and solve time
    (the median of ``repeats`` solves up to N = 1024, one above) of every front solver at
    each N, on each point-source case, with scikit-fmm and (on the uniform case) the
    dense ndimage rules. ``eikonal (cell)`` starts from the source cell as a mask,
    ``eikonal (point)`` from the point, as the simulation's ignition points do
    (factored)."""
    rows = []
    arrival_times(np.ones((8, 8)), np.eye(8, dtype=bool), 1.0)  # load the compiled kernel
    for case in cases:
        for cells in sizes:
            ignited, _, spacing, far = point_source_case(cells)
            speed, exact = case_fields(case, cells)
            centre = (cells // 2 + 0.5) * spacing
            solvers = {}
            times_of = repeats if cells <= 1024 else 1
            for name, method, points in (("von_neumann", "von_neumann", None),
                                         ("moore", "moore", None),
                                         ("eikonal (cell)", "eikonal", None),
                                         ("eikonal (point)", "eikonal", [[centre, centre]])):
                solvers[name] = timed(partial(arrival_times, speed, None if points else ignited,
                                              spacing, method=method, points=points), times_of)
            if cells <= dense_up_to and case == "uniform":
                for method in ("von_neumann", "moore"):
                    runs = [dense_rule_times(cells, method) for _ in range(times_of)]
                    solvers[f"dense {method}"] = (runs[0][0],
                                                  float(np.median([r[1] for r in runs])))
            try:
                for order in (1, 2):
                    for start in ("cell", "disk"):
                        runs = [skfmm_times(cells, order, start, case) for _ in range(times_of)]
                        solvers[f"skfmm o{order} {start}"] = (
                            runs[0][0], float(np.median([r[1] for r in runs])))
            except ImportError:
                pass
            for name, (times, seconds) in solvers.items():
                error = np.abs(times[far] - exact[far]) / exact[far]
                rows.append({"case": case, "N": cells, "solver": name,
                             "max_error": float(error.max()),
                             "mean_error": float(error.mean()), "seconds": seconds})
    return rows


def scene_rows(names: list[str], steps: int, record: bool = True,
               repeats: int = 3) -> list[dict]:
    """Steps/s of each named experiment for ``steps`` steps without a recording (the
    median of ``repeats`` runs), the share of its step time in each process (from a
    profile of one more run), and the time a recording adds: the median of ``repeats``
    runs writing one (to a temporary file), each after a plain one, against the plain
    runs' median."""
    import cProfile
    import pstats
    import tempfile
    from pathlib import Path

    from burnsim.recording.rerun_recorder import RerunRecorder

    rows = []
    for name in names:
        config = load_experiment(name, steps=steps)
        plain, recorded = [], []
        for _ in range(max(1, repeats)):
            result = simulate(config)
            plain.append(result.wall_time)
            if record:
                with tempfile.TemporaryDirectory() as folder:
                    recorded.append(simulate(config, recorder=RerunRecorder(
                        Path(folder) / "bench.rrd", config)).wall_time)
        profile = cProfile.Profile()
        profile.enable()
        simulate(config)
        profile.disable()
        stats = pstats.Stats(profile).stats
        total = sum(t[3] for (f, _, fn), t in stats.items()
                    if (fn, f.endswith("burnsim/run/step.py")) == ("step", True)
                    or (fn, f.endswith("burnsim/run/metrics.py")) == ("evaluate", True))
        shares = {}
        for process, (path, function) in PROCESSES.items():
            spent = sum(t[3] for (f, _, fn), t in stats.items()
                        if fn == function and f.endswith(path))
            if spent > 0 and process != "recording":
                shares[process] = spent / total
        wall = float(np.median(plain))
        row = {"experiment": name, "steps": result.steps,
               "steps_per_s": result.steps / wall, "shares": shares}
        if record:
            row["recording_overhead"] = float(np.median(recorded)) / wall - 1.0
        rows.append(row)
    return rows


SCALING = """
import sys, time
from burnsim.config.files import load_experiment
from burnsim.run.simulate import simulate
result = simulate(load_experiment("spread-circle", [f"sheet.cells={sys.argv[1]}"],
                                  steps=int(sys.argv[2])))
status = open("/proc/self/status").read().split("VmHWM:")[1]
print(1e3 * result.wall_time / result.steps, int(status.split()[0]) * 1024)
"""


def scaling_rows(sizes: list[int], steps: int) -> tuple[list[dict], float]:
    """ms per step and peak memory [bytes] of a flat spread-only burn from the centre at
    each N (each in a fresh process, so its peak is its own), and the exponent ``p`` of
    ms per step ~ N^p (least squares in log-log): 2 if the cost grew with the area, 1 if
    with the front."""
    import os
    import subprocess
    import sys

    rows = []
    for cells in sizes:
        done = subprocess.run([sys.executable, "-c", SCALING, str(cells), str(steps)],
                              capture_output=True, text=True, check=True,
                              env=dict(os.environ, CI="1"))
        ms, peak = done.stdout.split()
        rows.append({"N": cells, "ms_per_step": float(ms), "peak_bytes": int(peak)})
    exponent = float(np.polyfit(np.log([r["N"] for r in rows]),
                                np.log([r["ms_per_step"] for r in rows]), 1)[0])
    return rows, exponent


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
    from burnsim.run.scenes import lattice_config, lattice_scene, run_lattice
    from burnsim.shell.forces import spring_strain
    from burnsim.shell.integrators import auto_substeps

    def config_at(name: str, dt: float):
        mass, damping, *k = SHIPPED_SETS[name]
        return lattice_config(mass=mass, damping=damping, k=k, dt=dt,
                              gravity=(0.0, 0.0, -9.81), pins=["left"], max_substeps=100_000,
                              scheme="implicit")

    rows = []
    for name in sets:
        # The reference: symplectic Euler at a quarter of its stable substep (accurate, no
        # damping of its own) where that is affordable, else the implicit scheme.
        fine = config_at(name, 1.0 / reference_rate)
        fine_substeps = 4 * auto_substeps(lattice_scene(fine)[2], fine.dt, 100_000)
        by = "symplectic" if fine_substeps * reference_rate * seconds <= 800_000 else "implicit"
        reference, _, _, _ = run_lattice(fine, seconds, scheme=by, substeps=(
            fine_substeps if by == "symplectic" else None))
        for rate in steps_per_second:
            config = config_at(name, 1.0 / rate)
            model, _, dyn = lattice_scene(config)
            explicit = config.integrator.model_copy(update={"scheme": "explicit"})
            bound = stable_step_bound(config.model_copy(update={"integrator": explicit}))
            substeps = auto_substeps(dyn, config.dt, 100_000)
            for scheme in ("explicit", "symplectic", "implicit", "projective"):
                row = {"set": name, "dt": 1.0 / rate, "scheme": scheme, "reference": by}
                if scheme == "explicit" and config.dt > bound:
                    rows.append({**row, "note": f"refused (stable below {bound:.2g} s)"})
                    continue
                if scheme == "symplectic" and substeps > most_substeps:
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


def plot_speed_error(spread: list[dict], path) -> None:
    """The spread rows as speed-versus-error plots (PNG at ``path``), one panel per case:
    each solver's max relative error against the time of a full burn, one point per N,
    log-log. Needs matplotlib (``pip install "burnsim[plot]"``)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    cases = list(dict.fromkeys(r.get("case", "uniform") for r in spread))
    # One colour per solver in every panel.
    solvers = list(dict.fromkeys(r["solver"] for r in spread))
    palette = plt.get_cmap("tab20" if len(solvers) > 10 else "tab10")
    colour = {solver: palette(k) for k, solver in enumerate(solvers)}
    figure, panels = plt.subplots(1, len(cases), figsize=(6 * len(cases), 5), dpi=120,
                                  squeeze=False)
    for axes, case in zip(panels[0], cases, strict=True):
        chosen = [r for r in spread if r.get("case", "uniform") == case]
        for solver in dict.fromkeys(r["solver"] for r in chosen):
            rows = [r for r in chosen if r["solver"] == solver]
            # An exact solver's round-off error is drawn at 1e-12 %, the bottom of the axis.
            errors = [max(100 * r["max_error"], 1e-12) for r in rows]
            axes.loglog([r["seconds"] for r in rows], errors, "o-", label=solver,
                        markersize=3, color=colour[solver])
            axes.annotate(f"N={rows[-1]['N']}", (rows[-1]["seconds"], errors[-1]),
                          fontsize=6, xytext=(3, 0), textcoords="offset points")
        axes.set_xlabel("time of a full burn [s]")
        axes.set_ylabel("max relative arrival error [%]")
        axes.set_title(f"point source, {case} speed: speed against error")
        axes.grid(True, which="both", alpha=0.3)
        axes.legend(fontsize=7, ncol=2)
    figure.tight_layout()
    figure.savefig(path)
    plt.close(figure)
