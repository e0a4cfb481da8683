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


def buoyancy_force(heat_rate: np.ndarray, area: np.ndarray, coefficient: float,
                   gravity: np.ndarray) -> np.ndarray:
    """Eq. (11)'s buoyancy: upward (against gravity) ``coefficient * heat_rate * area`` per
    vertex (V, 3) [N], from the heat it receives per second ``heat_rate`` (V,) and the
    sheet's area it stands for ``area`` (V,) [m^2]: the hot gas pushes on the sheet as a
    pressure, so a finer lattice's vertices each take their area's share and the sheet's
    push does not depend on the lattice (``coefficient`` [N s / (heat m^2)])."""
    norm = np.linalg.norm(gravity)
    up = -gravity / norm if norm > 0 else np.array([0.0, 0.0, 1.0])
    return coefficient * (heat_rate * area)[:, None] * up[None, :]


def vertex_normals(x: np.ndarray) -> np.ndarray:
    """Unit normals (V,): each couple's bottom-to-top direction, for both of its vertices."""
    layers = x.reshape(2, -1, 3)
    up = layers[1] - layers[0]
    up /= np.maximum(np.linalg.norm(up, axis=1, keepdims=True), 1e-300)
    return np.concatenate([up, up])


def wind_force(x: np.ndarray, v: np.ndarray, area: np.ndarray, wind: np.ndarray,
               drag: float) -> tuple[np.ndarray, np.ndarray]:
    """Quasi-steady normal pressure of the relative wind on each vertex's area, and its
    velocity derivative.

    ``F = drag A ((w - v).n) |(w - v).n| n`` (V, 3) [N], and ``-dF/dv =
    2 drag A |(w - v).n| n n^T`` (V, 3, 3) [kg/s], the drag the relative wind puts on
    a moving vertex (an implicit scheme takes it into its step; explicitly, a light
    sheet in a strong wind overshoots); ``area`` (V,) [m^2], ``wind`` (3,) [m/s],
    ``drag`` [kg/m^3].
    """
    normal = vertex_normals(x)
    relative = np.sum((wind[None, :] - v) * normal, axis=1)
    force = (drag * area * relative * np.abs(relative))[:, None] * normal
    blocks = (2.0 * drag * area * np.abs(relative))[:, None, None] * (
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
