"""Fire spread over the cells: the speed of eq. (1) and the moving front.

The front is an arrival-time field ``T`` [s]. A cell is *ignited* once the
simulation time passes its arrival time; the *band* holds the cells next to
the fire whose arrival time is still tentative. Each step relaxes the band
(Jacobi sweeps of a local update, to a fixed point) and ignites every band
cell whose converged arrival time falls inside the step, so arrival times
keep sub-step precision and do not depend on ``dt``.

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

Cost: each step touches the band and the cells ignited in it, i.e. it grows
with the front's length times the cells it crosses per step, not with N^2.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import ndimage

from burnsim.grid import PAPER_CELLS, Grid

METHODS = ("eikonal", "moore", "von_neumann")
_MAX_SWEEPS = 1000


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


def cell_normals(centres: np.ndarray) -> np.ndarray:
    """Unit normals ``(N, M, 3)`` of a sheet from its cell centres ``(N, M, 3)`` [m].

    ``n = x_u x x_v`` with central differences (one-sided at the edges).
    """
    along_x = np.gradient(centres, axis=1)
    along_y = np.gradient(centres, axis=0)
    normal = np.cross(along_x, along_y)
    length = np.linalg.norm(normal, axis=-1, keepdims=True)
    return normal / np.maximum(length, 1e-300)


def slope_squared(normals: np.ndarray, rest_normals: np.ndarray) -> np.ndarray:
    """``grad^2 = tan^2`` of the angle between each normal and its rest normal [1].

    Shapes ``(N, M, 3)`` in, ``(N, M)`` out; capped at 1e12 where the sheet stands
    on edge (so ``Cv = 0`` still gives ``V0``, never NaN).
    """
    cos = np.abs(np.sum(normals * rest_normals, axis=-1))
    sin2 = np.clip(1.0 - cos**2, 0.0, 1.0)
    with np.errstate(divide="ignore"):
        return np.minimum(sin2 / cos**2, 1e12)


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
    """The fire front; every array is padded flat (see :mod:`burnsim.grid`), length P.

    Attributes:
        arrival: (P,) float64 [s] — final arrival time of ignited cells, the
            tentative one of band cells, inf elsewhere.
        ignited: (P,) bool — the cell has caught fire.
        fixed: (P,) bool — start cells near an ignition whose time is exact, not relaxed.
        in_band: (P,) bool — marks the cells of ``band``.
        band: (B,) int64 — padded indices of the cells with a tentative time.
    """

    arrival: np.ndarray
    ignited: np.ndarray
    fixed: np.ndarray
    in_band: np.ndarray
    band: np.ndarray

    @classmethod
    def empty(cls, grid: Grid) -> Front:
        size = grid.padded_shape[0] * grid.padded_shape[1]
        return cls(np.full(size, np.inf), np.zeros(size, bool), np.zeros(size, bool),
                   np.zeros(size, bool), np.empty(0, np.int64))

    def add_seeds(self, index: np.ndarray, times: np.ndarray) -> None:
        """Start the fire at ``times`` [s] on cells ``index``.

        These cells keep ``min(time, tentative time)`` from now on (exact start
        values are not relaxed: near a point source the upwind stencil's error
        is large, and it would be carried downstream). Ignited cells are kept.
        """
        fresh = ~self.ignited[index]
        index, times = index[fresh], times[fresh]
        np.minimum.at(self.arrival, index, times)
        self.fixed[index] = True
        new = np.unique(index[~self.in_band[index]])
        self.in_band[new] = True
        self.band = np.concatenate([self.band, new])


@dataclass(frozen=True)
class SpreadKernel:
    """A local arrival-time update over one grid.

    Attributes:
        method: one of :data:`METHODS`.
        order: 1 or 2 (eikonal only).
        stride: flat offset between rows of the padded grid.
        offsets: (K,) neighbour offsets used for expansion and graph updates.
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
    open_cells: np.ndarray
    burn_duration: float = np.inf
    rest_spacing: float = 0.0

    @classmethod
    def build(cls, grid: Grid, method: str = "eikonal", order: int = 2,
              burn_duration: float = np.inf, rest_spacing: float = 0.0) -> SpreadKernel:
        if method not in METHODS:
            raise ValueError(f"method must be one of {METHODS}, got {method!r}")
        if order not in (1, 2):
            raise ValueError(f"order must be 1 or 2, got {order!r}")
        if not burn_duration > 0:
            raise ValueError(f"burn_duration must be > 0, got {burn_duration!r}")
        neighbours = 8 if method == "moore" else 4
        return cls(method, order, grid.stride, grid.offsets(neighbours), grid.interior_mask(),
                   float(burn_duration), float(rest_spacing))

    def update(self, arrival: np.ndarray, centres: np.ndarray, slowness: np.ndarray,
               index: np.ndarray, since: float = -np.inf) -> np.ndarray:
        """New arrival times [s] of cells ``index`` from their neighbours' current ones,
        none before ``since`` [s], and none after the neighbours it comes from burnt out."""
        with np.errstate(invalid="ignore", over="ignore", divide="ignore"):
            if self.method == "eikonal":
                return _eikonal(arrival, centres, slowness, index, self.stride, self.order,
                                self.burn_duration, since, self.rest_spacing)
            return _graph(arrival, centres, slowness, index, self.offsets, self.burn_duration,
                          since, self.rest_spacing * self.rest_steps)

    @property
    def rest_steps(self) -> np.ndarray:
        """Length of each neighbour offset at rest, in cells (1, or sqrt 2 diagonally)."""
        straight = np.isin(np.abs(self.offsets), (1, self.stride))
        return np.where(straight, 1.0, np.sqrt(2.0))


def _graph(arrival, centres, slowness, index, offsets, burn_duration, since, rest_length):
    """Paper's rule: ``min_n T_n + |x_c - x_n| (s_c + s_n) / 2`` over the neighbours
    still burning then (``|x_c - x_n|`` at least ``rest_length`` (K,) [m])."""
    nbr = index[:, None] + offsets[None, :]
    length = np.maximum(np.linalg.norm(centres[index][:, None, :] - centres[nbr], axis=-1),
                        rest_length)
    travel = length * 0.5 * (slowness[index][:, None] + slowness[nbr])
    times = np.maximum(arrival[nbr] + travel, since)
    times = np.where(times <= arrival[nbr] + burn_duration, times, np.inf)
    best = np.nanmin(np.where(np.isnan(times), np.inf, times), axis=1)
    return best


def _upwind(arrival, centres, index, offset, order, rest_spacing):
    """Upwind data along one axis: ``delta = a T - b``, the edge vector (no shorter than
    ``rest_spacing``), and ``T1``."""
    t_minus, t_plus = arrival[index - offset], arrival[index + offset]
    backward = t_minus <= t_plus
    step = np.where(backward, -offset, offset)
    t1 = np.minimum(t_minus, t_plus)
    edge = centres[index] - centres[index + step]
    if rest_spacing > 0:
        length = np.sqrt(np.einsum("ij,ij->i", edge, edge))
        edge = edge * np.maximum(1.0, rest_spacing / np.maximum(length, 1e-300))[:, None]
    if order == 1:
        return np.ones_like(t1), t1, edge, t1
    t2 = arrival[index + 2 * step]
    second = np.isfinite(t2) & (t2 <= t1)
    a = np.where(second, 1.5, 1.0)
    b = np.where(second, 2.0 * t1 - 0.5 * t2, t1)
    return a, b, edge, t1


def _eikonal(arrival, centres, slowness, index, stride, order, burn_duration, since,
             rest_spacing):
    """Upwind eikonal update on the surface (see the module docstring); a candidate
    (never before ``since``) later than its upwind neighbours' burn-out is dropped."""
    s = slowness[index]
    au, bu, eu, tu = _upwind(arrival, centres, index, 1, order, rest_spacing)
    av, bv, ev, tv = _upwind(arrival, centres, index, stride, order, rest_spacing)
    guu = np.einsum("ij,ij->i", eu, eu)
    gvv = np.einsum("ij,ij->i", ev, ev)
    guv = np.einsum("ij,ij->i", eu, ev)
    along_u = np.maximum((bu + np.sqrt(guu) * s) / au, since)
    along_v = np.maximum((bv + np.sqrt(gvv) * s) / av, since)
    one_d = np.minimum(np.where(along_u <= tu + burn_duration, along_u, np.inf),
                       np.where(along_v <= tv + burn_duration, along_v, np.inf))

    # Two-sided update, solved for tau = T - m so the quadratic stays well conditioned.
    m = np.minimum(tu, tv)
    bu_, bv_ = bu - au * m, bv - av * m
    det = guu * gvv - guv**2
    p, q, r = gvv / det, -guv / det, guu / det
    qa = p * au**2 + 2 * q * au * av + r * av**2
    qb = -2.0 * (p * au * bu_ + q * (au * bv_ + av * bu_) + r * av * bv_)
    qc = p * bu_**2 + 2 * q * bu_ * bv_ + r * bv_**2 - s**2
    disc = qb**2 - 4.0 * qa * qc
    tau = (-qb + np.sqrt(disc)) / (2.0 * qa)
    du, dv = au * tau - bu_, av * tau - bv_
    causal = (p * du + q * dv >= 0.0) & (q * du + r * dv >= 0.0)
    valid = (np.isfinite(tu) & np.isfinite(tv) & (det > 1e-12 * guu * gvv) & (disc >= 0.0)
             & causal & np.isfinite(s))
    two_d = np.maximum(m + tau, since)
    two_d = np.where(valid & (two_d <= np.maximum(tu, tv) + burn_duration), two_d, np.inf)
    best = np.fmin(one_d, two_d)
    return np.where(np.isnan(best), np.inf, best)


def advance(front: Front, kernel: SpreadKernel, centres: np.ndarray, slowness: np.ndarray,
            until: float, since: float = -np.inf) -> np.ndarray:
    """Move the front from time ``since`` to ``until`` [s]; returns the padded indices it
    ignited. A relaxed (not start) time is never set before ``since``.

    Relaxes the band to a fixed point of ``kernel``: cells whose arrival time
    is at most ``until`` spread the band to their neighbours, and every cell
    reached by then is ignited with its converged (sub-step) arrival time.
    The first sweep recomputes the band on the current geometry; later sweeps
    only lower a time, so the relaxation converges even where the second-order
    stencil on a crumpled sheet would cycle.
    ``centres`` (P, 3) [m] and ``slowness`` (P,) [s/m] are padded flat arrays.
    """
    open_ = front.band
    tolerance = 1e-10 * (1.0 + abs(until))
    expandable = kernel.open_cells
    for sweep in range(_MAX_SWEEPS):
        if open_.size == 0:
            break
        old = front.arrival[open_]
        new = np.where(front.fixed[open_], old,
                       kernel.update(front.arrival, centres, slowness, open_, since))
        if sweep > 0:  # after one fresh pass on the current geometry, only ever decrease
            new = np.minimum(new, old)
        front.arrival[open_] = new
        inside = (new <= until) | (old <= until)
        with np.errstate(invalid="ignore"):
            moved = inside & ~(np.abs(new - old) <= tolerance)
        reached = open_[new <= until]
        nbr = (reached[:, None] + kernel.offsets[None, :]).ravel()
        nbr = nbr[expandable[nbr] & ~front.ignited[nbr] & ~front.in_band[nbr]]
        if nbr.size == 0 and not moved.any():
            break
        nbr = np.unique(nbr)
        front.in_band[nbr] = True
        open_ = np.concatenate([open_, nbr])
    done = front.arrival[open_] <= until
    newly = open_[done]
    front.ignited[newly] = True
    front.in_band[newly] = False
    front.band = open_[~done]
    return newly


def mask_seeds(grid: Grid, centres: np.ndarray, slowness: np.ndarray, mask: np.ndarray,
               start: float, radius: float) -> tuple[np.ndarray, np.ndarray]:
    """Exact start times near the cells of ``mask`` ``(N, M)`` bool.

    Cells within ``radius`` cells of a masked cell get ``start + |x_c - x_s| / V_c``
    (``x_s`` the nearest masked cell, 3D distance); the masked cells ``start``.
    Returns padded indices and times [s].
    """
    if not mask.any():
        return np.empty(0, np.int64), np.empty(0)
    if radius <= 0.0:
        rows, cols = np.nonzero(mask)
        return grid.to_padded_index(rows, cols), np.full(rows.size, float(start))
    distance, (near_r, near_c) = ndimage.distance_transform_edt(~mask, return_indices=True)
    rows, cols = np.nonzero(distance <= radius)
    centres_2d = grid.unpad(centres)
    gap = np.linalg.norm(centres_2d[rows, cols] - centres_2d[near_r[rows, cols],
                                                            near_c[rows, cols]], axis=-1)
    index = grid.to_padded_index(rows, cols)
    with np.errstate(invalid="ignore"):
        times = start + np.where(gap > 0.0, gap * slowness[index], 0.0)
    return index, times


def arrival_times(speed: np.ndarray, ignited: np.ndarray, spacing: float, *,
                  method: str = "eikonal", surface: np.ndarray | None = None,
                  order: int = 2, start_radius: float = 4.0) -> np.ndarray:
    """Static solve: arrival times ``(N, M)`` [s] from sources ignited at t = 0.

    Args:
        speed: (N, M) float [m/s], finite and >= 0; 0 never burns.
        ignited: (N, M) bool, the cells burning at t = 0.
        spacing: cell size [m] of the flat grid (used when ``surface`` is None).
        method: ``eikonal`` (default), ``moore`` or ``von_neumann``.
        surface: optional (N, M, 3) cell-centre positions [m]; default the flat grid.
        order: eikonal upwind order, 1 or 2.
        start_radius: eikonal only: cells within this many cells of a source
            start from their exact straight-line time (0 for the graph rules).

    Returns inf where the fire never arrives. Runs the same kernels as the
    time-stepped simulation, in windows of about one cell of travel.
    """
    speed = np.asarray(speed, dtype=float)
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
    front.add_seeds(*mask_seeds(grid, centres, slowness, ignited, 0.0, radius))
    fastest = float(speed.max())
    window = spacing / fastest if fastest > 0 else np.inf
    now = 0.0
    while front.band.size:
        earliest = float(front.arrival[front.band].min())
        if not np.isfinite(earliest):
            break
        now = max(now + window, earliest)
        advance(front, kernel, centres, slowness, now)
    return np.where(grid.unpad(front.ignited), grid.unpad(front.arrival), np.inf)
