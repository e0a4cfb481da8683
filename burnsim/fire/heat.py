"""Heat (eq. 2) and pyrolysis (eq. 3) received by the control vertices during a step.

Both are sums over the sources and the vertices, evaluated pair by pair in
one compiled loop (no distance matrix is held): cost grows with sources x
vertices. :func:`bin_sources` makes them cheaper: sources in one cube of
side ``s`` act as one, of their summed strength at their strength-weighted
centre. A cluster of size ``s`` seen from ``d + dmin`` changes a ``1 / r^2``
sum by about ``(s / (d + dmin))^2 / 4`` at worst; with ``s <= dmin / 2`` the
heat of every vertex stays within 2% of the exact sum (measured on random
configurations by the tests).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit
from scipy.spatial.distance import cdist

#: The falloffs of :func:`_sums`: ``1 / (d + dmin)^2`` (eq. 2) and ``1 / max(d, dmin)`` (eq. 3).
INVERSE_SQUARE, INVERSE = 0, 1


@njit(cache=True, error_model="numpy", fastmath=True)
def _pair_sums(vertices, xs, ys, zs, weights, dmin, square):
    total = np.zeros(vertices.shape[0])
    for v in range(vertices.shape[0]):
        x, y, z = vertices[v, 0], vertices[v, 1], vertices[v, 2]
        acc = np.float32(0.0)
        for s in range(xs.size):  # in SIMD lanes (the falloff's branch is hoisted out)
            gap = math.sqrt((xs[s] - x) ** 2 + (ys[s] - y) ** 2 + (zs[s] - z) ** 2)
            acc += weights[s] / ((gap + dmin) * (gap + dmin) if square else max(gap, dmin))
        total[v] = acc
    return total


def _sums(vertices: np.ndarray, sources: np.ndarray, weights: np.ndarray, dmin: float,
          falloff: int) -> np.ndarray:
    """``sum_s falloff(d_vs) w_s`` per vertex (V,): a compiled loop over the pairs in
    single precision, the sources' coordinates as separate arrays, so that the inner
    loop runs 8 pairs at a time (6x the double-precision loop; within 1e-5 of the
    double-precision sum for up to 10,000 sources, a test checks)."""
    xs, ys, zs = (np.ascontiguousarray(sources[:, axis], dtype=np.float32) for axis in range(3))
    return _pair_sums(np.ascontiguousarray(vertices, dtype=np.float32), xs, ys, zs,
                      np.ascontiguousarray(weights, dtype=np.float32), np.float32(dmin),
                      falloff == INVERSE_SQUARE)


def heat_received(sources: np.ndarray, temperature: np.ndarray, vertices: np.ndarray,
                  Ct: float, dmin: float, dt: float) -> np.ndarray:
    """Eq. (2): ``T_v = sum_s Ct T_s / (4 pi (d_sv + dmin)^2) dt`` per vertex (V,).

    ``sources`` (K, 3) [m] at temperatures (K,) [K]; ``vertices`` (V, 3) [m];
    ``dmin`` [m] > 0 keeps the sum finite as ``d -> 0``; ``dt`` [s].
    """
    if len(sources) == 0:
        return np.zeros(len(vertices))
    return Ct * dt / (4.0 * np.pi) * _sums(vertices, sources, temperature, dmin,
                                           INVERSE_SQUARE)


def pyrolysis_received(ignitions: np.ndarray, vertices: np.ndarray, Cp: float, dmin: float,
                       dt: float, count: np.ndarray | None = None) -> np.ndarray:
    """Eq. (3) per step: ``P_v = sum_i Cp / max(dis_iv, dmin) dt`` per vertex (V,).

    ``ignitions`` (K, 3) [m] are the burning cells (``count`` (K,): how many at
    each point, in cells of the paper's resolution, default 1); the paper's
    ``Cp / dis`` is read as a rate, so the pyrolysis of a scene does not depend
    on ``dt`` [s].
    """
    if len(ignitions) == 0:
        return np.zeros(len(vertices))
    weight = np.ones(len(ignitions)) if count is None else np.asarray(count, float)
    return Cp * dt * _sums(vertices, ignitions, weight, dmin, INVERSE)


def bin_sources(points: np.ndarray, strength: np.ndarray,
                size: float | None) -> tuple[np.ndarray, np.ndarray]:
    """Merge sources (K, 3) [m] of ``strength`` (K,) in cubes of side ``size`` [m].

    Returns the cubes' strength-weighted centres (B, 3) and summed strengths (B,);
    ``size`` None (or no source) returns the input unchanged.
    """
    if size is None or len(points) == 0:
        return points, strength
    cell = np.floor(points / size).astype(np.int64)
    cell -= cell.min(axis=0)
    span = cell.max(axis=0) + 1
    key = (cell[:, 0] * span[1] + cell[:, 1]) * span[2] + cell[:, 2]
    _, cube = np.unique(key, return_inverse=True)
    total = np.bincount(cube, weights=strength)
    weight = np.where(total > 0, total, 1.0)
    centre = np.stack([np.bincount(cube, weights=strength * points[:, c]) / weight
                       for c in range(3)], axis=1)
    return centre, total


def flame_points(centres: np.ndarray, normals: np.ndarray, height: float) -> np.ndarray:
    """Points ``height`` [m] above cells along their normals: (K, 3) [m]."""
    return centres + height * normals


def near_far_heat(sources: np.ndarray, temperature: np.ndarray, vertices: np.ndarray,
                  Ct: float, dmin: float, dt: float, size: float,
                  reach: float = 2.0) -> np.ndarray:
    """Eq. (2) with a two-level sum: exact near a vertex, cube aggregates far from it.

    Sources are grouped in cubes of side ``size`` [m]; a cube whose centre is at
    least ``reach * size`` from a vertex acts as one source of its summed
    temperature at its temperature-weighted centre, the others are summed
    exactly. The far error of a cube of radius ``r <= 0.87 size`` seen from
    ``d >= reach * size`` is of order ``(r / d)^2``, and near cubes dominate a
    ``1 / d^2`` sum, so the total stays within 1% for ``reach = 2`` (measured on
    random configurations by the tests). Cost: vertices x cubes plus the pairs
    of vertices and sources in near cubes, instead of vertices x sources.
    """
    if len(sources) == 0:
        return np.zeros(len(vertices))
    cell = np.floor(sources / size).astype(np.int64)
    cell -= cell.min(axis=0)
    span = cell.max(axis=0) + 1
    key = (cell[:, 0] * span[1] + cell[:, 1]) * span[2] + cell[:, 2]
    order = np.argsort(key, kind="stable")
    cubes, start, count = np.unique(key[order], return_index=True, return_counts=True)
    cube_of = np.repeat(np.arange(len(cubes)), count)
    strength = np.bincount(cube_of, weights=temperature[order])
    weight = np.where(strength > 0, strength, 1.0)
    centre = np.stack([np.bincount(cube_of, weights=(temperature * sources[:, c])[order])
                       for c in range(3)], axis=1) / weight[:, None]
    distance = cdist(vertices, centre)
    near = distance < reach * size
    far = np.where(near, 0.0, 1.0 / (4.0 * np.pi * (distance + dmin) ** 2)) @ strength
    vertex, cube = np.nonzero(near)
    pairs = count[cube]
    first = np.repeat(start[cube], pairs)
    within = np.arange(pairs.sum()) - np.repeat(np.cumsum(pairs) - pairs, pairs)
    source = order[first + within]
    vertex = np.repeat(vertex, pairs)
    gap = np.linalg.norm(vertices[vertex] - sources[source], axis=1)
    close = np.bincount(vertex, weights=temperature[source] / (4.0 * np.pi * (gap + dmin) ** 2),
                        minlength=len(vertices))
    return Ct * dt * (far + close)
