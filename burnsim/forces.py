"""Forces on the control vertices (eqs. 9-12): springs, gravity, buoyancy, wind, damping.

Every function works on flat vertex arrays ``x`` (V, 3) [m] and returns (V, 3) [N]
unless it says otherwise; springs are (S, 2) vertex pairs.
"""

from __future__ import annotations

import numpy as np


def scatter(index: np.ndarray, values: np.ndarray, count: int) -> np.ndarray:
    """Sum rows of ``values`` (K, 3) into ``count`` bins by ``index`` (K,): (count, 3)."""
    flat = (index[:, None] * 3 + np.arange(3)[None, :]).ravel()
    return np.bincount(flat, weights=values.ravel(), minlength=3 * count).reshape(count, 3)


def spring_forces(x: np.ndarray, springs: np.ndarray, rest_length: np.ndarray,
                  stiffness: np.ndarray) -> np.ndarray:
    """Hooke springs (eq. 10's F_spring): ``k (l - l0) e`` on the first end, opposite on the other.

    ``rest_length`` (S,) [m], ``stiffness`` (S,) [N/m].
    """
    delta = x[springs[:, 1]] - x[springs[:, 0]]
    length = np.sqrt(np.einsum("ij,ij->i", delta, delta))
    pull = (stiffness * (length - rest_length) / np.maximum(length, 1e-300))[:, None] * delta
    ends = np.concatenate([springs[:, 0], springs[:, 1]])
    return scatter(ends, np.concatenate([pull, -pull]), len(x))


def spring_strain(x: np.ndarray, springs: np.ndarray, rest_length: np.ndarray) -> np.ndarray:
    """Strain ``(l - l0) / l0`` [1] per spring (S,)."""
    length = np.linalg.norm(x[springs[:, 1]] - x[springs[:, 0]], axis=1)
    return (length - rest_length) / rest_length


def gravity_force(mass: np.ndarray, gravity: np.ndarray) -> np.ndarray:
    """``m g`` per vertex; ``mass`` (V,) [kg], ``gravity`` (3,) [m/s^2]."""
    return mass[:, None] * gravity[None, :]


def buoyancy_force(heat_rate: np.ndarray, coefficient: float,
                   gravity: np.ndarray) -> np.ndarray:
    """Upward (against gravity) force ``coefficient * heat received per second`` per vertex."""
    norm = np.linalg.norm(gravity)
    up = -gravity / norm if norm > 0 else np.array([0.0, 0.0, 1.0])
    return coefficient * heat_rate[:, None] * up[None, :]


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


def limit_stretch(x: np.ndarray, springs: np.ndarray, rest_length: np.ndarray, limit: float,
                  inverse_mass: np.ndarray, passes: int = 4) -> None:
    """Provot's deformation constraint: shorten springs strained past ``limit`` (in place).

    Each pass moves both ends of every over-stretched spring toward each other,
    split by inverse mass (pinned vertices do not move), averaged over the
    springs that pull a vertex.
    """
    count = len(x)
    w0, w1 = inverse_mass[springs[:, 0]], inverse_mass[springs[:, 1]]
    share = w0 + w1
    movable = share > 0
    for _ in range(passes):
        delta = x[springs[:, 1]] - x[springs[:, 0]]
        length = np.linalg.norm(delta, axis=1)
        excess = length - (1.0 + limit) * rest_length
        over = (excess > 0) & movable
        if not over.any():
            return
        direction = delta[over] / length[over, None]
        amount = excess[over, None] * direction / share[over, None]
        # Jacobi projection averaged per vertex: a vertex held by many springs moves by
        # the mean of their corrections, not the sum (the sum overshoots and diverges).
        ends = np.concatenate([springs[over, 0], springs[over, 1]])
        held = np.maximum(np.bincount(ends, minlength=count), 1)[:, None]
        x += scatter(springs[over, 0], amount * w0[over, None], count) / held
        x -= scatter(springs[over, 1], amount * w1[over, None], count) / held
