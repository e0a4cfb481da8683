"""A bound of the mid-surface's highest frequency, which sets its substeps
(:mod:`burnsim.shell.midsurface`).

Velocity Verlet is stable for ``h omega < 2`` with ``omega`` the highest angular frequency
of the forces, ``sqrt(max |y^T K y| / y^T M y)`` over the couples' moves ``y`` (``K`` the
forces' Jacobian, ``M`` the masses). :func:`frequency_bound` bounds it from above at any
state, so a substep kept below ``2 / omega_bound`` is stable there, within a few per cent
of the true limit on the scenes' sheets.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from burnsim.shell.midsurface import MidSurface


@njit(cache=True, error_model="numpy")
def _largest_eigenvalue(a00, a01, a02, a11, a12, a22):
    """The largest eigenvalue of the symmetric 3 x 3 matrix of those entries (Smith's
    closed form: ``q + 2 p cos(acos(det(B) / 2) / 3)``, ``B = (A - q I) / p``)."""
    off = a01 * a01 + a02 * a02 + a12 * a12
    q = (a00 + a11 + a22) / 3.0
    if off == 0.0:
        return max(a00, a11, a22)
    p = math.sqrt(((a00 - q) ** 2 + (a11 - q) ** 2 + (a22 - q) ** 2 + 2.0 * off) / 6.0)
    b00, b11, b22 = (a00 - q) / p, (a11 - q) / p, (a22 - q) / p
    b01, b02, b12 = a01 / p, a02 / p, a12 / p
    det = (b00 * (b11 * b22 - b12 * b12) - b01 * (b01 * b22 - b12 * b02)
           + b02 * (b01 * b12 - b11 * b02))
    return q + 2.0 * p * math.cos(math.acos(min(1.0, max(-1.0, 0.5 * det))) / 3.0)


@njit(cache=True, error_model="numpy")
def _split(points, weights, share, rest_share, scale):
    """Into ``scale`` (P,): ``|c_i| / (m_i s_i) sum_j |c_j| s_j`` over the term's
    ``points`` (P,) with ``|c_j|`` = ``weights``, ``s_j = m_j^-power`` (``share``, zero for
    a held point) and ``1 / (m_i s_i)`` (``rest_share``, zero for a held point)
    (:func:`frequency_bound`)."""
    total = 0.0
    for j in range(points.shape[0]):
        total += weights[j] * share[points[j]]
    for j in range(points.shape[0]):
        scale[j] = weights[j] * rest_share[points[j]] * total


@njit(cache=True, error_model="numpy")
def _bound(x, springs, rest, stiffness, slack, triples, triple_stiffness, cells,
           twist_stiffness, inverse_mass, power):
    """``max_i lambda_max(Q_i) / m_i`` [1/s^2] for the split ``m^-power``
    (:func:`frequency_bound`)."""
    points = x.shape[0]
    share, rest_share = np.zeros(points), np.zeros(points)
    for i in range(points):
        if inverse_mass[i] > 0.0:
            share[i] = inverse_mass[i] ** power
            rest_share[i] = inverse_mass[i] ** (1.0 - power)
    tensor = np.zeros((points, 6))  # Q_i / m_i: xx, xy, xz, yy, yz, zz
    scale = np.empty(4)
    ends = np.ones(2)
    for e in range(springs.shape[0]):
        a, b = springs[e, 0], springs[e, 1]
        dx, dy, dz = x[b, 0] - x[a, 0], x[b, 1] - x[a, 1], x[b, 2] - x[a, 2]
        length = max(math.sqrt(dx * dx + dy * dy + dz * dz), 1e-300)
        ex, ey, ez = dx / length, dy / length, dz / length
        across = 1.0 - rest[e] / length
        across = min(max(across, 0.0), 1.0) if slack[e] else abs(across)
        k = stiffness[e]
        _split(springs[e], ends, share, rest_share, scale)
        for end in range(2):
            i, c = springs[e, end], k * scale[end]
            if c == 0.0:
                continue
            tensor[i, 0] += c * (across + (1.0 - across) * ex * ex)
            tensor[i, 1] += c * (1.0 - across) * ex * ey
            tensor[i, 2] += c * (1.0 - across) * ex * ez
            tensor[i, 3] += c * (across + (1.0 - across) * ey * ey)
            tensor[i, 4] += c * (1.0 - across) * ey * ez
            tensor[i, 5] += c * (across + (1.0 - across) * ez * ez)
    diagonal = np.zeros(points)
    middle = np.array([1.0, 2.0, 1.0])
    for t in range(triples.shape[0]):
        _split(triples[t], middle, share, rest_share, scale)
        for end in range(3):
            diagonal[triples[t, end]] += triple_stiffness[t] * scale[end]
    corners = np.ones(4)
    for q in range(cells.shape[0]):
        _split(cells[q], corners, share, rest_share, scale)
        for corner in range(4):
            diagonal[cells[q, corner]] += twist_stiffness[q] * scale[corner]
    highest = 0.0
    for i in range(points):
        if inverse_mass[i] > 0.0:
            t = tensor[i]
            highest = max(highest, diagonal[i] + _largest_eigenvalue(
                t[0], t[1], t[2], t[3], t[4], t[5]))
    return highest


def frequency_bound(mid: MidSurface, x: np.ndarray, rest: np.ndarray, stiffness: np.ndarray,
                    slack: np.ndarray, triple_stiffness: np.ndarray,
                    twist_stiffness: np.ndarray, inverse_mass: np.ndarray) -> float:
    """An upper bound [rad/s] of the highest angular frequency of the forces at positions
    ``x`` (C + G, 3) [m] (the couples, then the anchors), with inverse masses
    ``inverse_mass`` (C + G,) [1/kg] (zero where held), springs of ``rest`` (E,) [m] and
    ``stiffness`` (E,) [N/m] (``slack`` ones pull only), ``triple_stiffness`` (T,) and
    ``twist_stiffness`` (Q,) [N/m] as weighted now: ``sqrt(max |y^T K y| / y^T M y)``.

    Each term of the energy is ``k (sum_j c_j . y_j)^2`` in the points' moves ``y``: a
    triple's ``c = (1, -2, 1)`` along each axis, a twist cell's ``(1, -1, -1, 1)``, and a
    spring's ``(1, -1)`` along each eigenvector of its Hessian's block ``k (e e^T + (1 -
    l0 / l)(I - e e^T))`` (taken by absolute value; a slack spring's at most ``k``).
    Cauchy-Schwarz, ``(sum_j c_j y_j)^2 <= (sum_j |c_j| s_j) (sum_j |c_j| y_j^2 / s_j)``
    for any ``s_j > 0`` (a held point has ``y = 0`` and takes no share), splits each term
    into one per point, so ``|y^T K y| <= sum_i y_i^T Q_i y_i`` with ``Q_i`` (3, 3) a sum of
    the springs' blocks and the triples' and cells' ``I``, and the frequency is at most
    ``sqrt(max_i lambda_max(Q_i) / m_i)``. That holds at every state for any choice of
    ``s``: with ``s = 1`` a term splits evenly, with ``s = m^-1/2`` by the points' masses,
    which is tighter where a light corner couple meets heavier neighbours; the smaller of
    the two is taken. On a uniform lattice it is ``4 (k_s + k_d) / m`` for the springs
    (``k_s``, ``k_d`` a structural and a shear spring), half Gershgorin's row sum."""
    return math.sqrt(min(
        _bound(x, mid.springs, rest, stiffness, slack, mid.triples, triple_stiffness,
               mid.cells, twist_stiffness, inverse_mass, power) for power in (0.0, 0.5)))
