"""Heat (eq. 2) and pyrolysis (eq. 3) received by the control vertices during a step.

Both are exact sums over the sources and the vertices, evaluated as one
distance matrix (``scipy.spatial.distance.cdist``): cost grows with
sources x vertices.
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
                       dt: float) -> np.ndarray:
    """Eq. (3) per step: ``P_v = sum_i Cp / max(dis_iv, dmin) dt`` per vertex (V,).

    ``ignitions`` (K, 3) [m] are the burning cells; the paper's ``Cp / dis`` is
    read as a rate, so the pyrolysis of a scene does not depend on ``dt`` [s].
    """
    if len(ignitions) == 0:
        return np.zeros(len(vertices))
    distance = np.maximum(cdist(vertices, ignitions), dmin)
    return Cp * dt * np.sum(1.0 / distance, axis=1)


def flame_points(centres: np.ndarray, normals: np.ndarray, height: float) -> np.ndarray:
    """Points ``height`` [m] above cells along their normals: (K, 3) [m]."""
    return centres + height * normals
