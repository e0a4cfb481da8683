"""Benchmarks: speed against error, printed as tables (never asserted in tests).

``burnsim bench spread`` measures the front solvers on the flat point-source
case, whose exact arrival time is ``distance / V``, next to scikit-fmm when
it is installed, and the time per simulation step of a flat burn.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

from burnsim.experiments import load_experiment
from burnsim.simulate import simulate
from burnsim.spread import arrival_times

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
    """Error and solve time of ``method`` ('eikonal', 'moore', 'von_neumann', 'skfmm')."""
    ignited, exact, spacing, far = point_source_case(cells)
    speed = np.full(ignited.shape, SPEED)
    started = time.perf_counter()
    if method == "skfmm":
        import skfmm

        # Zero contour half a cell around the source cell's centre, as a small disk start.
        phi = exact * SPEED - 0.5 * spacing
        times = np.asarray(skfmm.travel_time(phi, speed, dx=spacing, order=2))
        times = times + 0.5 * spacing / SPEED
    else:
        times = arrival_times(speed, ignited, spacing, method=method)
    seconds = time.perf_counter() - started
    return AccuracyRow(method, cells, _max_error(times, exact, far), seconds)


def spread_step_time(cells: int, seconds: float = 10.0) -> tuple[float, int]:
    """Mean ms per step of a flat ``spread-circle`` burn at ``cells`` for ``seconds`` [s]."""
    config = load_experiment("spread-circle", [f"sheet.cells={cells}", f"duration={seconds}"])
    result = simulate(config)
    return 1e3 * result.wall_time / result.steps, result.steps


def format_table(header: list[str], rows: list[list[str]]) -> str:
    """A plain-text table with aligned columns."""
    widths = [max(len(r[i]) for r in [header, *rows]) for i in range(len(header))]
    lines = ["  ".join(h.ljust(w) for h, w in zip(header, widths, strict=True))]
    lines += ["  ".join(c.ljust(w) for c, w in zip(r, widths, strict=True)) for r in rows]
    return "\n".join(lines)
