"""Fire spread over the cells: the speed of eq. (1) and the moving front.

The front is an arrival-time field ``T`` [s]. A cell is *ignited* once the
simulation time passes its arrival time; the *band* holds the cells next to
the fire whose arrival time is still tentative. Each step first recomputes
the band's times on the current geometry, then marches (Dijkstra / fast
marching, :mod:`burnsim.fire.marching`): the band cell with the earliest time is
ignited while that time falls inside the step, and its neighbours' times are
updated from the ignited cells. Arrival times keep sub-step precision, and on
a sheet that does not move they do not depend on ``dt``.

Local updates (``method``):

- ``eikonal`` — upwind solution of ``|grad T| = 1 / V`` on the sheet surface.
  The two upwind neighbours ``u`` and ``v`` of a cell give edge vectors
  ``e_u = x_c - x_u`` and ``e_v = x_c - x_v`` between the *current 3D cell
  centres*; with directional differences ``delta = a T - b`` (first order:
  ``T - T1``; second order: ``(3 T - 4 T1 + T2) / 2``) the update solves
  ``delta^T G^-1 delta = 1 / V^2`` with ``G = [e_u e_v]^T [e_u e_v]``, and
  keeps the root whose characteristic ``G^-1 delta`` points out of the upwind
  cone (both components >= 0); otherwise the 1D update ``(b + |e| / V) / a``
  along either edge. On a flat grid this is the classic second-order
  fast-marching stencil; on a curled sheet the same formula follows the
  surface (geodesic spread). The error falls with the cell size.

  Near an ignition point or line the front has a kink that the upwind
  differences cannot follow (their error there is carried downstream and
  makes the scheme first order). So the update is *factored* (Fomel, Luo and
  Zhao 2009): ``T = T0 + tau`` with ``T0 = start + s0 |x - x_src|`` the
  source's straight-line time at its slowness ``s0`` (distance to the current
  3D point, or segment), and the differences taken of the smooth ``tau`` with
  ``grad T0`` exact: ``delta = a tau - b_tau + grad T0 . e``. On a uniform
  sheet ``tau = 0`` and the front is exact; in a speed gradient the scheme is
  second order. A cell takes the source of its earliest ignited neighbour;
  cells of a mask source are not factored.
- ``moore`` / ``von_neumann`` — the paper's rule: a neighbour ignites at
  ``T + |x_c - x_n| / V`` (slowness averaged over the edge), over 8 / 4
  neighbours. Its fronts are an octagon / a diamond at any resolution.

Fire spreads only from burning cells: a cell can be reached from a neighbour
only while that neighbour burns, i.e. at most ``burn_duration`` after the
neighbour's own arrival time (a candidate time later than that is no
candidate). A front that stalls (``V = 0`` on a steep slope) for longer than
the burn duration goes out there. In a stepped run no arrival time is set
before the start of the step in which the cell was reached (a slope that
relents does not give a cell a time in the past).

Cost: each step touches the band and the cells ignited in it (``log B`` for
the heap), i.e. it grows with the front's length times the cells it crosses
per step, not with N^2.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numba import njit
from scipy import ndimage

from burnsim.fire import ignition, marching
from burnsim.fire.grid import PAPER_CELLS, Grid

METHODS = ("eikonal", "moore", "von_neumann")


def physical_speed(V0: float, side: float) -> float:
    """Flat-sheet speed [m/s] of a material speed V0 given in cells/s at N = 128."""
    return V0 * side / PAPER_CELLS


def base_speed(V0: float, side: float, shape: tuple[int, int], spacing: float,
               amplitude: float, correlation_length: float,
               rng: np.random.Generator) -> np.ndarray:
    """Per-cell flat-sheet speed ``(N, M)`` float64 [m/s], with seeded grain.

    ``V0 * side / 128 * (1 + amplitude * g)``, ``g`` white noise smoothed by a
    Gaussian of ``correlation_length`` [m] and scaled to unit variance;
    clipped at 0. ``amplitude = 0`` gives a uniform speed and draws nothing.
    """
    speed = np.full(shape, physical_speed(V0, side))
    if amplitude > 0.0:
        noise = ndimage.gaussian_filter(rng.standard_normal(shape),
                                        sigma=correlation_length / spacing, mode="wrap")
        noise /= max(float(noise.std()), 1e-12)
        speed *= np.clip(1.0 + amplitude * noise, 0.0, None)
    return speed


@njit(cache=True, error_model="numpy")
def _cell_normals(centres):
    rows, cols = centres.shape[0], centres.shape[1]
    normals = np.empty_like(centres)
    for r in range(rows):
        up, down = min(r + 1, rows - 1), max(r - 1, 0)
        for c in range(cols):
            right, left = min(c + 1, cols - 1), max(c - 1, 0)
            # np.gradient's differences, central inside and one-sided at the edges, left
            # undivided by their spans: that scales x_u x x_v by a positive factor only.
            ux = centres[r, right, 0] - centres[r, left, 0]
            uy = centres[r, right, 1] - centres[r, left, 1]
            uz = centres[r, right, 2] - centres[r, left, 2]
            vx = centres[up, c, 0] - centres[down, c, 0]
            vy = centres[up, c, 1] - centres[down, c, 1]
            vz = centres[up, c, 2] - centres[down, c, 2]
            nx, ny, nz = uy * vz - uz * vy, uz * vx - ux * vz, ux * vy - uy * vx
            scale = 1.0 / max(math.sqrt(nx * nx + ny * ny + nz * nz), 1e-300)
            normals[r, c, 0] = nx * scale
            normals[r, c, 1] = ny * scale
            normals[r, c, 2] = nz * scale
    return normals


def cell_normals(centres: np.ndarray) -> np.ndarray:
    """Unit normals ``(N, M, 3)`` of a sheet from its cell centres ``(N, M, 3)`` [m].

    ``n = x_u x x_v`` with central differences (one-sided at the edges), in one
    compiled pass over the cells.
    """
    return _cell_normals(np.ascontiguousarray(centres, dtype=np.float64))


@njit(cache=True, error_model="numpy")
def _slope_squared(normals, rest_normals, most):
    grad2 = np.empty(normals.shape[0])
    for k in range(normals.shape[0]):
        cos = abs(normals[k, 0] * rest_normals[k, 0] + normals[k, 1] * rest_normals[k, 1]
                  + normals[k, 2] * rest_normals[k, 2])
        sin2 = min(max(1.0 - cos * cos, 0.0), 1.0)
        grad2[k] = most if sin2 >= most * cos * cos else sin2 / (cos * cos)
    return grad2


#: ``grad^2`` where the sheet stands on edge (``cos = 0``) [1]: large enough that any
#: ``Cv > 0`` stalls the fire there, finite so ``Cv = 0`` still gives ``V0``.
ON_EDGE_SLOPE2 = 1e12


def slope_squared(normals: np.ndarray, rest_normals: np.ndarray) -> np.ndarray:
    """``grad^2 = tan^2`` of the angle between each normal and its rest normal [1].

    Shapes ``(N, M, 3)`` in, ``(N, M)`` out, in one compiled pass; ON_EDGE_SLOPE2 where the
    sheet stands on edge (so ``Cv = 0`` still gives ``V0``, never NaN).
    """
    shape = normals.shape[:-1]
    return _slope_squared(np.ascontiguousarray(normals, np.float64).reshape(-1, 3),
                          np.ascontiguousarray(rest_normals, np.float64).reshape(-1, 3),
                          ON_EDGE_SLOPE2).reshape(shape)


def spread_speed(base: np.ndarray, Cv: float, grad2: np.ndarray) -> np.ndarray:
    """Eq. (1): ``V = V0 (1 - Cv grad^2)``, clamped to ``[0, V0]`` [m/s].

    A cell where ``Cv grad^2 >= 1`` stalls (V = 0); the result is never
    negative or NaN for finite ``base >= 0``.
    """
    return base * np.clip(1.0 - Cv * grad2, 0.0, 1.0)


def slowness_of(speed: np.ndarray) -> np.ndarray:
    """``1 / V`` [s/m], inf where the speed is 0."""
    with np.errstate(divide="ignore"):
        return np.where(speed > 0.0, 1.0 / np.maximum(speed, 1e-300), np.inf)


@dataclass
class Front:
    """The fire front; every array is padded flat (see :mod:`burnsim.fire.grid`), length P.

    Attributes:
        arrival: (P,) float64 [s] — final arrival time of ignited cells, the
            tentative one of band cells, inf elsewhere.
        ignited: (P,) bool — the cell has caught fire.
        fixed: (P,) bool — start cells near an ignition whose time is exact, never recomputed.
        in_band: (P,) bool — marks the cells of ``band``.
        band: (B,) int64 — padded indices of the cells with a tentative time.
        slot: (P,) int64 — the marching loop's scratch: each cell's place in its heap,
            -1 between steps.
        origin: (P,) int64 — the factor a cell's time was computed with (an index
            into the factors), -1 for none.
        factors: the sources' factors, stacked: cells (F, 2, 4) int64, weights
            (F, 2, 4) float64, start (F,) float64 [s], slowness (F,) float64 [s/m]
            (see :class:`burnsim.fire.ignition.Factor`).
    """

    arrival: np.ndarray
    ignited: np.ndarray
    fixed: np.ndarray
    in_band: np.ndarray
    band: np.ndarray
    slot: np.ndarray
    origin: np.ndarray
    factors: tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]

    @classmethod
    def empty(cls, grid: Grid) -> Front:
        size = grid.padded_shape[0] * grid.padded_shape[1]
        factors = (np.empty((0, 2, 4), np.int64), np.empty((0, 2, 4)), np.empty(0),
                   np.empty(0))
        return cls(np.full(size, np.inf), np.zeros(size, bool), np.zeros(size, bool),
                   np.zeros(size, bool), np.empty(0, np.int64), np.full(size, -1, np.int64),
                   np.full(size, -1, np.int64), factors)

    def add_seeds(self, index: np.ndarray, times: np.ndarray,
                  factor: ignition.Factor | None = None) -> None:
        """Start the fire at ``times`` [s] on cells ``index``, from a source whose
        ``factor`` (if any) the eikonal update factors out near it.

        These cells keep ``min(time, tentative time)`` from now on (exact start
        values are never recomputed by the march: near a source the upwind stencil's
        error is largest, and it would be carried downstream). Ignited cells are kept.
        """
        fresh = ~self.ignited[index]
        index, times = index[fresh], times[fresh]
        earlier = times < self.arrival[index]
        np.minimum.at(self.arrival, index, times)
        self.fixed[index] = True
        if factor is not None:
            self.origin[index[earlier]] = len(self.factors[2])
            self.factors = tuple(np.concatenate([stack, [value]]) for stack, value in zip(
                self.factors, (factor.cells, factor.weights, factor.start, factor.slowness),
                strict=True))
        else:
            self.origin[index[earlier]] = -1
        new = np.unique(index[~self.in_band[index]])
        self.in_band[new] = True
        self.band = np.concatenate([self.band, new])


@dataclass(frozen=True)
class SpreadKernel:
    """A local arrival-time update over one grid, and the loop that orders it.

    Attributes:
        method: one of :data:`METHODS`.
        order: 1 or 2 (eikonal only).
        stride: flat offset between rows of the padded grid.
        offsets: (K,) int64 neighbour offsets: the cells a burning cell can reach.
        updates: (U,) int64 offsets of the cells whose candidate time depends on a cell.
        rest_steps: (K,) float64 length of each of ``offsets`` at rest [cells].
        open_cells: (P,) bool — real cells (False on the border).
        burn_duration: how long a cell burns and can pass the fire on [s]; inf
            for the static solve.
        rest_spacing: the cell size at rest [m]; an edge between neighbouring cell
            centres is never taken shorter than at rest (a compressed lattice stands
            for material buckled below its resolution: the path along the material is
            no shorter, so a crumpled sheet burns no faster than a flat one, to within
            the front solver's error).
            0 for none.
    """

    method: str
    order: int
    stride: int
    offsets: np.ndarray
    updates: np.ndarray
    rest_steps: np.ndarray
    open_cells: np.ndarray
    burn_duration: float = np.inf
    rest_spacing: float = 0.0

    def stencil(self) -> marching.Stencil:
        """The constants :func:`burnsim.fire.marching.march` reads."""
        return marching.Stencil(
            self.open_cells, self.offsets, self.updates, self.rest_steps,
            marching.EIKONAL if self.method == "eikonal" else marching.GRAPH, self.order,
            self.stride, self.rest_spacing, self.burn_duration)

    @classmethod
    def build(cls, grid: Grid, method: str = "eikonal", order: int = 2,
              burn_duration: float = np.inf, rest_spacing: float = 0.0) -> SpreadKernel:
        if method not in METHODS:
            raise ValueError(f"method must be one of {METHODS}, got {method!r}")
        if order not in (1, 2):
            raise ValueError(f"order must be 1 or 2, got {order!r}")
        if not burn_duration > 0:
            raise ValueError(f"burn_duration must be > 0, got {burn_duration!r}")
        offsets = grid.offsets(8 if method == "moore" else 4).astype(np.int64)
        # A cell's eikonal candidate reads its edge neighbours, and two cells along each
        # axis for the second order: those are the cells it is recomputed for.
        updates = offsets
        if method == "eikonal" and order == 2:
            updates = np.concatenate([offsets, 2 * offsets])
        straight = np.isin(np.abs(offsets), (1, grid.stride))
        return cls(method, order, grid.stride, offsets, updates,
                   np.where(straight, 1.0, np.sqrt(2.0)), grid.interior_mask(),
                   float(burn_duration), float(rest_spacing))


def advance(front: Front, kernel: SpreadKernel, centres: np.ndarray, slowness: np.ndarray,
            until: float, since: float = -np.inf) -> np.ndarray:
    """Move the front from time ``since`` to ``until`` [s]; returns the padded indices it
    ignited. A computed (not start) time is never set before ``since``.

    Fast marching over the band (:func:`burnsim.fire.marching.march`): the band's
    times are first recomputed on the current geometry, then cells are ignited
    in order of arrival while it is at most ``until``, each with its sub-step
    arrival time, and their neighbours' times updated from the ignited cells.
    ``centres`` (P, 3) [m] and ``slowness`` (P,) [s/m] are padded flat arrays.
    """
    newly, front.band = marching.march(
        marching.FrontArrays(front.arrival, front.ignited, front.fixed, front.in_band,
                             front.slot, front.origin),
        front.factors, front.band, np.ascontiguousarray(centres, dtype=np.float64), slowness,
        kernel.stencil(), float(since), float(until))
    return newly


def arrival_times(speed: np.ndarray, ignited: np.ndarray | None, spacing: float, *,
                  method: str = "eikonal", surface: np.ndarray | None = None,
                  order: int = 2, start_radius: float = 4.0,
                  points: np.ndarray | None = None) -> np.ndarray:
    """Static solve: arrival times ``(N, M)`` [s] from sources ignited at t = 0.

    Args:
        speed: (N, M) float [m/s], finite and >= 0; 0 never burns.
        ignited: (N, M) bool, the cells burning at t = 0 (a mask source), or None.
        spacing: cell size [m] of the flat grid (used when ``surface`` is None).
        method: ``eikonal`` (default), ``moore`` or ``von_neumann``.
        surface: optional (N, M, 3) cell-centre positions [m]; default the flat grid.
        order: eikonal upwind order, 1 or 2.
        start_radius: eikonal only: cells within this many cells of a source
            start from their exact straight-line time (0 for the graph rules).
        points: optional (K, 2) point sources in sheet coordinates [m], as the
            simulation's ignition points (the eikonal update factors each out).

    Returns inf where the fire never arrives. Runs the same kernel as the
    time-stepped simulation, in one march.
    """
    speed = np.asarray(speed, dtype=float)
    if ignited is None:
        ignited = np.zeros(speed.shape, bool)
    ignited = np.asarray(ignited, dtype=bool)
    if speed.ndim != 2 or ignited.shape != speed.shape:
        raise ValueError(f"speed and ignited must be equal 2D shapes, got {speed.shape} "
                         f"and {ignited.shape}")
    if not np.all(np.isfinite(speed)) or np.any(speed < 0):
        raise ValueError("speed must be finite and >= 0 everywhere")
    if not spacing > 0:
        raise ValueError(f"spacing must be > 0, got {spacing}")
    grid = Grid(speed.shape[0], speed.shape[1], float(spacing))
    if surface is None:
        surface = grid.flat_centres()
    elif surface.shape != speed.shape + (3,):
        raise ValueError(f"surface must have shape {speed.shape + (3,)}, got {surface.shape}")
    kernel = SpreadKernel.build(grid, method, order)
    centres = grid.pad(np.asarray(surface, dtype=float), 0.0)
    slowness = grid.pad(slowness_of(speed), np.inf)
    front = Front.empty(grid)
    radius = start_radius if method == "eikonal" else 0.0
    if ignited.any():
        front.add_seeds(*ignition.mask_seeds(grid, centres, slowness, ignited, 0.0, radius))
    for point in np.zeros((0, 2)) if points is None else np.asarray(points, dtype=float):
        source = ignition.Source(0.0, segment=np.array([point, point]))
        front.add_seeds(*ignition.source_seeds(source, grid, centres, slowness, radius))
    advance(front, kernel, centres, slowness, np.inf)
    return np.where(grid.unpad(front.ignited), grid.unpad(front.arrival), np.inf)
