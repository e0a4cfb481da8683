"""Forces on the control vertices (eqs. 9-12): springs, gravity, buoyancy, wind, damping.

Every function works on flat vertex arrays ``x`` (V, 3) [m] and returns (V, 3) [N]
unless it says otherwise; springs are (S, 2) vertex pairs.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit


@njit(cache=True, error_model="numpy", fastmath=True)
def add_spring_forces(x, springs, rest_length, stiffness, force):
    """Add the Hooke springs' forces ``k (l - l0) e`` (S springs) to ``force`` (V, 3) [N] in
    place: a compiled loop (the compiled substeps run the same springs grouped by offset,
    :mod:`burnsim.shell.stencil`)."""
    for s in range(springs.shape[0]):
        a, b = springs[s, 0], springs[s, 1]
        dx, dy, dz = x[b, 0] - x[a, 0], x[b, 1] - x[a, 1], x[b, 2] - x[a, 2]
        length = math.sqrt(dx * dx + dy * dy + dz * dz)
        pull = stiffness[s] * (length - rest_length[s]) / max(length, 1e-300)
        force[a, 0] += pull * dx
        force[a, 1] += pull * dy
        force[a, 2] += pull * dz
        force[b, 0] -= pull * dx
        force[b, 1] -= pull * dy
        force[b, 2] -= pull * dz


def spring_forces(x: np.ndarray, springs: np.ndarray, rest_length: np.ndarray,
                  stiffness: np.ndarray) -> np.ndarray:
    """Hooke springs (eq. 10's F_spring): ``k (l - l0) e`` on the first end, opposite on the other.

    ``rest_length`` (S,) [m], ``stiffness`` (S,) [N/m]. A compiled loop over the springs.
    """
    force = np.zeros_like(x, dtype=np.float64)
    add_spring_forces(x, springs, np.asarray(rest_length, dtype=np.float64),
                      np.asarray(stiffness, dtype=np.float64), force)
    return force


@njit(cache=True, error_model="numpy")
def _spring_strain(x, springs, rest_length):
    strain = np.empty(springs.shape[0])
    for s in range(springs.shape[0]):
        a, b = springs[s, 0], springs[s, 1]
        dx, dy, dz = x[b, 0] - x[a, 0], x[b, 1] - x[a, 1], x[b, 2] - x[a, 2]
        strain[s] = (math.sqrt(dx * dx + dy * dy + dz * dz) - rest_length[s]) / rest_length[s]
    return strain


def spring_strain(x: np.ndarray, springs: np.ndarray, rest_length: np.ndarray) -> np.ndarray:
    """Strain ``(l - l0) / l0`` [1] per spring (S,), in one compiled pass over the springs."""
    return _spring_strain(np.asarray(x, np.float64), np.asarray(springs, np.int64),
                          np.asarray(rest_length, np.float64))


def gravity_force(mass: np.ndarray, gravity: np.ndarray) -> np.ndarray:
    """``m g`` per vertex; ``mass`` (V,) [kg], ``gravity`` (3,) [m/s^2]."""
    return mass[:, None] * gravity[None, :]


def buoyancy_force(heat_rate: np.ndarray, couple_area: np.ndarray, coefficient: float,
                   gravity: np.ndarray) -> np.ndarray:
    """Eq. (11)'s buoyancy: upward (against gravity) ``coefficient * heat_rate * area`` per
    vertex (V, 3) [N], from the heat it receives per second ``heat_rate`` (V,) and the
    sheet's area its couple stands for ``couple_area`` (C,) [m^2]: the hot gas pushes on
    the sheet as a pressure, the heat on either face over the couple's area, so a finer
    lattice's vertices each take their area's share and the sheet's push does not depend
    on the lattice (``coefficient`` [N s / (heat m^2)])."""
    norm = np.linalg.norm(gravity)
    up = -gravity / norm if norm > 0 else np.array([0.0, 0.0, 1.0])
    area = np.tile(couple_area, heat_rate.size // couple_area.size)
    return coefficient * (heat_rate * area)[:, None] * up[None, :]


def vertex_normals(x: np.ndarray) -> np.ndarray:
    """Unit normals (V,): each couple's bottom-to-top direction, for both of its vertices."""
    layers = x.reshape(2, -1, 3)
    up = layers[1] - layers[0]
    up /= np.maximum(np.linalg.norm(up, axis=1, keepdims=True), 1e-300)
    return np.concatenate([up, up])


def wind_force(x: np.ndarray, v: np.ndarray, area: np.ndarray, wind: np.ndarray,
               pressure: float) -> tuple[np.ndarray, np.ndarray]:
    """Quasi-steady pressure drag of the relative wind across the sheet on each vertex's
    area, and its velocity derivative.

    ``F = k A ((w - v).n) |(w - v).n| n`` (V, 3) [N] with ``k = rho C_d / 2`` (``pressure``
    [kg/m^3]: a flat plate's drag ``rho C_d A w^2 / 2`` across the flow), and ``-dF/dv =
    2 k A |(w - v).n| n n^T`` (V, 3, 3) [kg/s], the drag the relative wind puts on a moving
    vertex (an implicit scheme takes it into its step; explicitly, a light sheet in a
    strong wind overshoots); ``area`` (V,) [m^2] (a face's vertex carries half its couple's
    area, so the sheet takes the pressure once), ``wind`` (3,) [m/s].
    """
    normal = vertex_normals(x)
    relative = np.sum((wind[None, :] - v) * normal, axis=1)
    force = (pressure * area * relative * np.abs(relative))[:, None] * normal
    blocks = (2.0 * pressure * area * np.abs(relative))[:, None, None] * (
        normal[:, :, None] * normal[:, None, :])
    return force, blocks


def damping_force(v: np.ndarray, damping: np.ndarray) -> np.ndarray:
    """Eq. (12): ``-C v`` with ``damping`` (V,) [kg/s]."""
    return -damping[:, None] * v


def ground_contact(x: np.ndarray, height: float | None) -> None:
    """Lift every couple that reaches below the ground plane ``z = height`` [m] (in place).

    Both vertices of a couple move up together, so the couple keeps its
    thickness; none if ``height`` is None.
    """
    if height is None:
        return
    layers = x.reshape(2, -1, 3)
    lowest = np.minimum(layers[0, :, 2], layers[1, :, 2])
    lift = np.maximum(height - lowest, 0.0)
    layers[:, :, 2] += lift[None, :]


@njit(cache=True, error_model="numpy")
def _limit_stretch(x, springs, rest_length, limit, inverse_mass, passes):
    count = x.shape[0]
    correction = np.zeros_like(x)
    held = np.zeros(count)
    for _ in range(passes):
        correction[:] = 0.0
        held[:] = 0.0
        over = 0
        for s in range(springs.shape[0]):
            a, b = springs[s, 0], springs[s, 1]
            share = inverse_mass[a] + inverse_mass[b]
            dx, dy, dz = x[b, 0] - x[a, 0], x[b, 1] - x[a, 1], x[b, 2] - x[a, 2]
            length = math.sqrt(dx * dx + dy * dy + dz * dz)
            excess = length - (1.0 + limit) * rest_length[s]
            if not (excess > 0.0 and share > 0.0):
                continue
            over += 1
            amount = excess / (length * share)
            held[a] += 1.0
            held[b] += 1.0
            wa, wb = amount * inverse_mass[a], amount * inverse_mass[b]
            correction[a, 0] += wa * dx
            correction[a, 1] += wa * dy
            correction[a, 2] += wa * dz
            correction[b, 0] -= wb * dx
            correction[b, 1] -= wb * dy
            correction[b, 2] -= wb * dz
        if over == 0:
            return
        for v in range(count):
            if held[v] > 0.0:
                for axis in range(3):
                    x[v, axis] += correction[v, axis] / held[v]


def limit_stretch(x: np.ndarray, springs: np.ndarray, rest_length: np.ndarray, limit: float,
                  inverse_mass: np.ndarray, passes: int = 4) -> None:
    """Provot's deformation constraint: shorten springs strained past ``limit`` (in place).

    Each pass moves both ends of every over-stretched spring toward each other,
    split by inverse mass (pinned vertices do not move), averaged over the
    springs that pull a vertex: a Jacobi projection (a vertex held by many springs
    moves by the mean of their corrections, not the sum, which overshoots and
    diverges).
    """
    _limit_stretch(x, np.ascontiguousarray(springs), np.asarray(rest_length, np.float64),
                   float(limit), np.asarray(inverse_mass, np.float64), int(passes))


@njit(cache=True, error_model="numpy", inline="always")
def add_midsurface_wind(x, v, columns, rows, area, inverse_mass, wind, pressure, force):
    """Add the wind's pressure drag ``k A ((w - v).n) |(w - v).n| n`` (as :func:`wind_force`)
    on the mid-surface's couples, the first ``columns * rows`` of ``x`` and ``v`` (C, 3) [m,
    m/s], into ``force`` [N], with each couple's normal taken now from its neighbours
    (``d/dx x d/dy`` by central differences, one-sided at the edges, the bottom-to-top
    direction at rest) and its sheet area ``area`` (C,) [m^2]: a sheet that turns within a
    step turns its wind with it."""
    for j in range(rows):
        for i in range(columns):
            c = j * columns + i
            if inverse_mass[c] == 0.0:
                continue
            left, right = (c - 1 if i > 0 else c), (c + 1 if i < columns - 1 else c)
            below, above = (c - columns if j > 0 else c), (c + columns if j < rows - 1 else c)
            ax, ay, az = (x[right, 0] - x[left, 0], x[right, 1] - x[left, 1],
                          x[right, 2] - x[left, 2])
            bx, by, bz = (x[above, 0] - x[below, 0], x[above, 1] - x[below, 1],
                          x[above, 2] - x[below, 2])
            nx, ny, nz = ay * bz - az * by, az * bx - ax * bz, ax * by - ay * bx
            size = math.sqrt(nx * nx + ny * ny + nz * nz)
            if size == 0.0:
                continue
            nx, ny, nz = nx / size, ny / size, nz / size
            relative = ((wind[0] - v[c, 0]) * nx + (wind[1] - v[c, 1]) * ny
                        + (wind[2] - v[c, 2]) * nz)
            push = pressure * area[c] * relative * abs(relative)
            force[c, 0] += push * nx
            force[c, 1] += push * ny
            force[c, 2] += push * nz
