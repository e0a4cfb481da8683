"""Compiled kernels of the front: fast marching over the band, one step at a time.

The front solver is a Dijkstra / fast-marching loop (a binary heap of the
band cells by tentative arrival time): a loop whose order matters, which NumPy
cannot express, so it is compiled with Numba. :mod:`burnsim.fire.spread` holds the
front's data and documents the local updates; this module is only the loop.

All arrays are the padded flat arrays of :mod:`burnsim.fire.grid` (a border of 2
cells that never burns, so ``c +- 2 * offset`` needs no bounds check).
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numba import njit

from burnsim.fire import heap

#: ``method`` codes of :func:`march`.
EIKONAL, GRAPH = 0, 1
#: An edge shorter than this fraction of the rest spacing is compressed (round-off of a
#: sheet at rest is not) [1].
COMPRESSED = 1.0 - 1e-9


# A Numba function that takes an array counts references to it on every call (atomic
# operations that cost more than the update itself), so the helpers that read the grid's
# arrays are inlined into :func:`march` (``inline="always"``: no call at all), and the
# update's own arithmetic takes numbers.


@njit(cache=True, error_model="numpy")
def _factor(x, a, b, slowness, start):
    """``T0 = start + slowness * d`` [s] at ``x``, ``d`` the distance to the segment
    ``a``-``b`` [m] (3-tuples), and its gradient (3-tuple) [s/m]."""
    sx, sy, sz = b[0] - a[0], b[1] - a[1], b[2] - a[2]
    dx, dy, dz = x[0] - a[0], x[1] - a[1], x[2] - a[2]
    length2 = sx * sx + sy * sy + sz * sz
    if length2 > 0.0:
        along = min(max((dx * sx + dy * sy + dz * sz) / length2, 0.0), 1.0)
        dx, dy, dz = dx - along * sx, dy - along * sy, dz - along * sz
    distance = math.sqrt(dx * dx + dy * dy + dz * dz)
    if distance == 0.0:
        return start, (0.0, 0.0, 0.0)
    scale = slowness / distance
    return start + slowness * distance, (scale * dx, scale * dy, scale * dz)


@njit(cache=True, error_model="numpy")
def _difference(xc, xn, t1, xn2, t2, rest, factored, a, b, s0, t0, gradient):
    """Upwind data along one axis: ``(A, B, e)``. ``A tau - B`` is the directional
    difference of ``T`` along the edge ``e = x_c - x_n`` (stretched to at least ``rest``
    [m]): of ``tau = T - T0`` (first order ``tau - tau1``; second, where ``t2`` is
    finite, ``(3 tau - 4 tau1 + tau2) / 2``) plus ``grad T0 . e`` at the cell
    (``T0 = 0`` unless ``factored``)."""
    ex, ey, ez = xc[0] - xn[0], xc[1] - xn[1], xc[2] - xn[2]
    tau1, tau2 = t1, t2
    if factored:
        tau1 -= _factor(xn, a, b, s0, t0)[0]
        if t2 < math.inf:
            tau2 -= _factor(xn2, a, b, s0, t0)[0]
    if rest > 0.0:
        length = math.sqrt(ex * ex + ey * ey + ez * ez)
        if length < rest:
            scale = rest / max(length, 1e-300)
            ex, ey, ez = ex * scale, ey * scale, ez * scale
    big_a, big_b = 1.0, tau1
    if t2 < math.inf:
        big_a, big_b = 1.5, 2.0 * tau1 - 0.5 * tau2
    return big_a, big_b - (gradient[0] * ex + gradient[1] * ey + gradient[2] * ez), \
        (ex, ey, ez)


@njit(cache=True, error_model="numpy")
def _solve(s, t0c, ok_u, au, bu, tu, eu, ok_v, av, bv, tv, ev, burn, since):
    """The eikonal candidate [s] from the upwind data of both axes (see
    :mod:`burnsim.fire.spread`): the two-sided root where its characteristic lies inside
    the upwind cone, else the better one-sided one; none later than an upwind
    neighbour's burn-out, none before ``since``; inf for none."""
    guu = eu[0] * eu[0] + eu[1] * eu[1] + eu[2] * eu[2]
    gvv = ev[0] * ev[0] + ev[1] * ev[1] + ev[2] * ev[2]
    best = math.inf
    if ok_u:
        along = max(t0c + (bu + math.sqrt(guu) * s) / au, since)
        if along <= tu + burn:
            best = along
    if ok_v:
        along = max(t0c + (bv + math.sqrt(gvv) * s) / av, since)
        if along <= tv + burn:
            best = min(best, along)
    if not (ok_u and ok_v):
        return best
    guv = eu[0] * ev[0] + eu[1] * ev[1] + eu[2] * ev[2]
    det = guu * gvv - guv * guv
    if not det > 1e-12 * guu * gvv:
        return best
    # Solved for the shift from the earlier one-sided estimate, so the quadratic stays
    # well conditioned.
    m = min(bu / au, bv / av)
    bu_, bv_ = bu - au * m, bv - av * m
    p, q, r = gvv / det, -guv / det, guu / det
    qa = p * au * au + 2.0 * q * au * av + r * av * av
    qb = -2.0 * (p * au * bu_ + q * (au * bv_ + av * bu_) + r * av * bv_)
    qc = p * bu_ * bu_ + 2.0 * q * bu_ * bv_ + r * bv_ * bv_ - s * s
    disc = qb * qb - 4.0 * qa * qc
    if disc < 0.0:
        return best
    shift = (-qb + math.sqrt(disc)) / (2.0 * qa)
    du, dv = au * shift - bu_, av * shift - bv_
    if p * du + q * dv >= 0.0 and q * du + r * dv >= 0.0:  # characteristic inside the cone
        two = max(t0c + m + shift, since)
        if two <= max(tu, tv) + burn:
            best = min(best, two)
    return best


@njit(cache=True, error_model="numpy")
def factor_points(centres, factors):
    """Current 3D end points (F, 2, 3) [m] of the factors' sources:
    ``sum_k weights[k] centres[cells[k]]`` for each end."""
    cells, weights = factors[0], factors[1]
    points = np.zeros((cells.shape[0], 2, 3))
    for f in range(cells.shape[0]):
        for end in range(2):
            for k in range(4):
                for axis in range(3):
                    points[f, end, axis] += weights[f, end, k] * centres[cells[f, end, k], axis]
    return points


class FrontArrays(NamedTuple):
    """The front's padded flat arrays (P,) that :func:`march` updates in place."""

    arrival: np.ndarray  #: float64 [s], each cell's arrival time (inf: not yet)
    ignited: np.ndarray  #: bool, caught fire
    fixed: np.ndarray  #: bool, a start cell whose time its source set
    in_band: np.ndarray  #: bool, unburnt next to the fire: its time is tentative
    slot: np.ndarray  #: int64, each cell's place in the heap, -1 outside it
    origin: np.ndarray  #: int64, the factor (source) a cell's time is factored by, -1 none


class Stencil(NamedTuple):
    """What a step's march reads and never changes: the neighbours and the rule."""

    open_cells: np.ndarray  #: (P,) bool, cells that can burn (not the padding)
    offsets: np.ndarray  #: (K,) int64 flat offsets of the neighbours a cell spreads to
    updates: np.ndarray  #: (U,) int64 offsets of the cells whose time a new ignition moves
    rest_steps: np.ndarray  #: (K,) float64, each neighbour's distance in rest spacings
    method: int  #: EIKONAL or GRAPH
    order: int  #: eikonal upwind order, 1 or 2
    stride: int  #: flat offset of one row
    rest_spacing: float  #: [m], the cells' spacing at rest (0: edges taken as they are)
    burn: float  #: [s], how long a cell burns: no time later than a neighbour's burn-out


@njit(cache=True, error_model="numpy", inline="always")
def _graph_time(c, s, ignited, arrival, centres, slowness, offsets, rest_steps, rest_spacing,
                burn, since):
    """The paper's rule at cell ``c`` [s]: ``min_n T_n + |x_c - x_n| (s_c + s_n) / 2``
    over its ignited neighbours (edges at least their rest length), inf for none."""
    time = math.inf
    for k in range(offsets.size):
        n = c + offsets[k]
        if not ignited[n]:
            continue
        ex = centres[c, 0] - centres[n, 0]
        ey = centres[c, 1] - centres[n, 1]
        ez = centres[c, 2] - centres[n, 2]
        length = max(math.sqrt(ex * ex + ey * ey + ez * ez), rest_spacing * rest_steps[k])
        reached = max(arrival[n] + length * 0.5 * (s + slowness[n]), since)
        if reached <= arrival[n] + burn:
            time = min(time, reached)
    return time


@njit(cache=True, error_model="numpy", inline="always")
def _factored_by(c, ignited, arrival, origin, centres, stride, rest_spacing):
    """The factor cell ``c`` takes from its earliest ignited edge neighbour (set in
    ``origin``), and the upwind neighbour along each axis (-1 for none): ``(o,
    near)``, ``o`` -1 where the cell is not factored (no source, or an edge compressed
    below rest, which the straight-line ``T0`` does not know)."""
    o, earliest = -1, math.inf
    for offset in (-1, 1, -stride, stride):
        n = c + offset
        if ignited[n] and arrival[n] < earliest:
            o, earliest = origin[n], arrival[n]
    origin[c] = o
    factored = o >= 0
    near = (-1, -1)
    for axis, offset in enumerate((1, stride)):
        n, t1 = -1, math.inf
        if ignited[c - offset]:
            n, t1 = c - offset, arrival[c - offset]
        if ignited[c + offset] and arrival[c + offset] < t1:
            n = c + offset
        near = (n, near[1]) if axis == 0 else (near[0], n)
        if n >= 0 and factored and rest_spacing > 0.0:
            ex = centres[c, 0] - centres[n, 0]
            ey = centres[c, 1] - centres[n, 1]
            ez = centres[c, 2] - centres[n, 2]
            if ex * ex + ey * ey + ez * ez < (COMPRESSED * rest_spacing) ** 2:
                factored = False
    return (o if factored else -1), near


@njit(cache=True, error_model="numpy", inline="always")
def _eikonal_time(c, s, ignited, arrival, origin, centres, points, factor_start,
                  factor_slowness, stride, order, rest_spacing, burn, since):
    """The eikonal update at cell ``c`` [s] from the upwind neighbour along each axis,
    factored by the source of its earliest ignited edge neighbour (see
    :mod:`burnsim.fire.spread`), inf for none."""
    o, near = _factored_by(c, ignited, arrival, origin, centres, stride, rest_spacing)
    factored = o >= 0
    xc = (centres[c, 0], centres[c, 1], centres[c, 2])
    a = b = (0.0, 0.0, 0.0)
    s0 = t0 = t0c = 0.0
    gradient = (0.0, 0.0, 0.0)
    if factored:
        a = (points[o, 0, 0], points[o, 0, 1], points[o, 0, 2])
        b = (points[o, 1, 0], points[o, 1, 1], points[o, 1, 2])
        s0, t0 = factor_slowness[o], factor_start[o]
        t0c, gradient = _factor(xc, a, b, s0, t0)
    au = bu = av = bv = 1.0
    tu = tv = math.inf
    eu = ev = (0.0, 0.0, 0.0)
    for axis in range(2):  # its data, with the next cell beyond for order 2
        n = near[axis]
        if n < 0:
            continue
        t1, n2 = arrival[n], 2 * n - c
        t2 = math.inf
        if order == 2 and ignited[n2] and arrival[n2] <= t1:
            t2 = arrival[n2]
        data = _difference(xc, (centres[n, 0], centres[n, 1], centres[n, 2]), t1,
                           (centres[n2, 0], centres[n2, 1], centres[n2, 2]), t2,
                           rest_spacing, factored, a, b, s0, t0, gradient)
        if axis == 0:
            au, bu, eu = data
            tu = t1
        else:
            av, bv, ev = data
            tv = t1
    return _solve(s, t0c, tu < math.inf, au, bu, tu, eu, tv < math.inf, av, bv, tv, ev, burn,
                  since)


@njit(cache=True, error_model="numpy")
def march(front, factors, band, centres, slowness, stencil, since, until):
    """Move the front to ``until`` [s]; returns ``(newly ignited, band)`` index arrays.

    First every band cell that is not a fixed start cell gets its time afresh from
    its ignited neighbours on the current geometry (``centres`` (P, 3) [m],
    ``slowness`` (P,) [s/m]); then the band cell with the earliest time is ignited,
    while that time is at most ``until``, and the band cells at ``stencil.updates``
    offsets from it get their times anew, the unburnt ones among its
    ``stencil.offsets`` neighbours joining the band. The band is a binary heap by time
    whose entries move when a time changes (:mod:`burnsim.fire.heap`). ``front``
    (:class:`FrontArrays`) is updated in place; ``factors`` are the sources' factors
    (:class:`burnsim.fire.spread.Front`). A cell's candidate time is the paper's rule
    (:func:`_graph_time`) or the eikonal update (:func:`_eikonal_time`).
    """
    # Unpacked once: an array read out of a tuple is counted (referenced) at each read.
    arrival, ignited, fixed, in_band, slot, origin = front
    open_cells, offsets, updates, rest_steps, method, order, stride, rest_spacing, burn = stencil
    points = factor_points(centres, factors)
    factor_start, factor_slowness = factors[2], factors[3]
    capacity = max(64, 2 * band.size)
    keys = np.empty(capacity, np.float64)
    cells = np.empty(capacity, np.int64)
    members = np.empty(capacity, np.int64)
    newly = np.empty(capacity, np.int64)
    pending = np.empty(max(band.size, updates.size), np.int64)
    size = count = ignitions = waiting = 0
    for c in band:
        members[count] = c
        count += 1
        if not fixed[c]:
            pending[waiting] = c
            waiting += 1
        elif arrival[c] < math.inf:
            size = heap.set_key(keys, cells, slot, size, c, arrival[c])
    while True:
        for i in range(waiting):  # new times for the cells that a change can move
            c = pending[i]
            s = slowness[c]
            time = math.inf
            if not math.isfinite(s):
                pass
            elif method != EIKONAL:
                time = _graph_time(c, s, ignited, arrival, centres, slowness, offsets,
                                   rest_steps, rest_spacing, burn, since)
            else:
                time = _eikonal_time(c, s, ignited, arrival, origin, centres, points,
                                     factor_start, factor_slowness, stride, order,
                                     rest_spacing, burn, since)
            if time != arrival[c] or (slot[c] < 0 and time < math.inf):
                arrival[c] = time
                if size == keys.size:
                    keys, cells = heap.grown(keys, size), heap.grown(cells, size)
                size = heap.set_key(keys, cells, slot, size, c, time)
        waiting = 0
        if size == 0 or keys[0] > until:
            break
        c, size = heap.pop(keys, cells, slot, size)
        ignited[c] = True
        in_band[c] = False
        if ignitions == newly.size:
            newly = heap.grown(newly, ignitions)
        newly[ignitions] = c
        ignitions += 1
        for k in range(offsets.size):
            n = c + offsets[k]
            if open_cells[n] and not ignited[n] and not in_band[n]:
                in_band[n] = True
                if count == members.size:
                    members = heap.grown(members, count)
                members[count] = n
                count += 1
        for k in range(updates.size):
            n = c + updates[k]
            if in_band[n] and not fixed[n]:
                pending[waiting] = n
                waiting += 1
    for i in range(size):
        slot[cells[i]] = -1
    return newly[:ignitions].copy(), _still_in_band(members, count, in_band)


@njit(cache=True, error_model="numpy")
def _still_in_band(members, count, in_band):
    """The first ``count`` of ``members`` still in the band, in their order."""
    remaining = np.empty(count, np.int64)
    kept = 0
    for i in range(count):
        c = members[i]
        if in_band[c]:
            remaining[kept] = c
            kept += 1
    return remaining[:kept].copy()
