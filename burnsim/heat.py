"""Heat (eq. 2) and pyrolysis (eq. 3) received by the control vertices during a step.

Both are sums over the sources and the vertices, evaluated as one distance
matrix (``scipy.spatial.distance.cdist``): cost grows with sources x
vertices. :func:`bin_sources` makes them cheaper: sources in one cube of
side ``s`` act as one, of their summed strength at their strength-weighted
centre. A cluster of size ``s`` seen from ``d + dmin`` changes a ``1 / r^2``
sum by about ``(s / (d + dmin))^2 / 4`` at worst; with ``s <= dmin / 2`` the
heat of every vertex stays within 2% of the exact sum (measured on random
configurations by the tests).
"""

from __future__ import annotations

import numpy as np
from scipy.spatial.distance import cdist


def heat_received(sources: np.ndarray, temperature: np.ndarray, vertices: np.ndarray,
                  Ct: float, dmin: float, dt: float) -> np.ndarray:
    """Eq. (2): ``T_v = sum_s Ct T_s / (4 pi (d_sv + dmin)^2) dt`` per vertex (V,).

    ``sources`` (K, 3) [m] at temperatures (K,) [K]; ``vertices`` (V, 3) [m];
    ``dmin`` [m] > 0 keeps the sum finite as ``d -> 0``; ``dt`` [s].
    """
    if len(sources) == 0:
        return np.zeros(len(vertices))
    falloff = 1.0 / (4.0 * np.pi * (cdist(vertices, sources) + dmin) ** 2)
    return Ct * dt * (falloff @ temperature)


def pyrolysis_received(ignitions: np.ndarray, vertices: np.ndarray, Cp: float, dmin: float,
                       dt: float, count: np.ndarray | None = None) -> np.ndarray:
    """Eq. (3) per step: ``P_v = sum_i Cp / max(dis_iv, dmin) dt`` per vertex (V,).

    ``ignitions`` (K, 3) [m] are the burning cells (``count`` (K,) of them at each
    point when binned, default 1); the paper's ``Cp / dis`` is read as a rate, so
    the pyrolysis of a scene does not depend on ``dt`` [s].
    """
    if len(ignitions) == 0:
        return np.zeros(len(vertices))
    distance = np.maximum(cdist(vertices, ignitions), dmin)
    weight = np.ones(len(ignitions)) if count is None else count
    return Cp * dt * ((1.0 / distance) @ weight)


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
