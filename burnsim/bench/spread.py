"""The spread suite: front solvers against exact arrival times, and spread-only scaling.

``burnsim bench spread`` measures the front solvers on the flat point-source
case, whose exact arrival time is ``distance / V``, next to scikit-fmm when
it is installed, and the time per simulation step of a flat burn. The whole
suite adds a point source in a linear speed gradient (exact ``arccosh`` times),
the paper's rules written densely with ``scipy.ndimage``, the cost of a flat
burn as N grows, and the speed-against-error plot.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from functools import partial

import numpy as np

from burnsim.bench.tables import timed
from burnsim.config.files import load_experiment
from burnsim.fire.spread import arrival_times
from burnsim.run.simulate import simulate

SPEED = 0.5  # m/s, on a unit sheet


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
