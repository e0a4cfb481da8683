"""Time integration of the lattice (eqs. 13-15 and the stable schemes of docs/design.md):
the steps on arrays that the solvers of :mod:`burnsim.shell.solvers` take.

- ``explicit``: the paper's eqs. (13)-(15), ``v = v0 + a dt``,
  ``x = x0 + v dt + a dt^2 / 2``, damping explicit; stable only for
  ``dt < 2 / omega_max`` and ``dt < 2 m / c`` (kept for comparison).
- ``symplectic``: semi-implicit Euler with implicit damping
  ``v = (v + h F / m) / (1 + h c / m)``, ``x += h v``, in substeps ``h``
  chosen from the lattice's highest frequency, estimated by power iteration and raised by
  UNDERESTIMATE (:func:`auto_substeps`); the stiffness bound ``2 / sqrt(2 sum(k) / m)``
  caps the estimate and sizes a config's fixed substeps.
- ``implicit``: linearised backward Euler (:mod:`burnsim.shell.implicit`), CG with
  a cached LU preconditioner; stable at any step and converged, so statics
  (droop, a held curl) are the springs' true equilibrium.

:func:`constrain` applies the position constraints after any of them.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numba import njit

from burnsim.shell.contact import separate_couples
from burnsim.shell.forces import (
    damping_force,
    ground_contact,
    limit_stretch,
    spring_forces,
)
from burnsim.shell.ground import friction
from burnsim.shell.stencil import SpringStencil, add_stencil_forces

#: The share of symplectic Euler's stable step (``h omega < 2``) a substep takes by default.
SAFETY = 0.9
#: Power iterations of :func:`highest_frequency` from the broadband start alone, and from it
#: with the last step's mode (warm: the iteration goes on from step to step), and the factor
#: its estimate is raised by (it converges from below: on the scenes' lattices 30 iterations
#: come within 2%; the rest is room for the frequency to rise within a step as the springs
#: turn and stretch: at 1.1, a coarse 9^2 lattice strained by 60% blows up in 3 s).
POWER_ITERATIONS = 30
WARM_ITERATIONS = 8
UNDERESTIMATE = 1.25
#: The power iteration's start, cos(GOLDEN_ANGLE k) over the flat DOF index k: a fixed
#: vector with a share of every mode (the golden angle [rad] repeats no period).
GOLDEN_ANGLE = math.pi * (3.0 - math.sqrt(5.0))


@dataclass
class Dynamics:
    """What the integrators need besides positions and velocities.

    Attributes:
        mass: (V,) float64 [kg].
        inverse_mass: (V,) float64 [1/kg], 0 for pinned vertices.
        damping: (V,) float64 [kg/s] of eq. (12).
        springs: (S, 2) int64.
        rest_length: (S,) float64 [m].
        stiffness: (S,) float64 [N/m], weakened where material burnt away.
        stencil: the springs grouped for the symplectic substeps
            (:mod:`burnsim.shell.stencil`), built once with the lattice.
        ground: height of the ground plane [m] or None.
        friction: its static and kinetic friction coefficients [1] (0, 0: none).
        stretch_limit: Provot's largest strain, or None.
        stretch_passes: most Jacobi passes of its projection per step.
        live_springs: (S,) bool, springs that still have material (the stretch limit
            holds them only; burnt springs are gone, not constraints).
        drag_blocks: (V, 3, 3) [kg/s] ``-dF/dv`` of the outer forces (the wind's drag),
            taken into the step by the implicit scheme; None if there is none.
        contact_pairs: (K, 2) int64 couples that may touch within the step
            (:mod:`burnsim.shell.contact`), held ``contact_distance`` [m] apart in every
            symplectic substep, parting with ``contact_restitution`` [1] of their approach
            speed; None without self-contact.
    """

    mass: np.ndarray
    inverse_mass: np.ndarray
    damping: np.ndarray
    springs: np.ndarray
    rest_length: np.ndarray
    stiffness: np.ndarray
    stencil: SpringStencil
    ground: float | None = None
    friction: tuple[float, float] = (0.0, 0.0)
    stretch_limit: float | None = None
    stretch_passes: int = 4
    live_springs: np.ndarray | None = None
    drag_blocks: np.ndarray | None = None
    contact_pairs: np.ndarray | None = None
    contact_distance: float = 0.0
    contact_restitution: float = 0.0


def stiffness_per_vertex(dyn: Dynamics) -> np.ndarray:
    """Sum of the stiffness of each vertex's springs (V,) [N/m]."""
    count = len(dyn.mass)
    return (np.bincount(dyn.springs[:, 0], weights=dyn.stiffness, minlength=count)
            + np.bincount(dyn.springs[:, 1], weights=dyn.stiffness, minlength=count))


def frequency_bound(dyn: Dynamics) -> float:
    """An upper bound of the lattice's highest angular frequency [rad/s]:
    ``max sqrt(2 sum(k) / m)`` over the free vertices (Gershgorin's)."""
    free = dyn.inverse_mass > 0
    return float(np.sqrt(2.0 * stiffness_per_vertex(dyn)[free] * dyn.inverse_mass[free]).max())


@njit(cache=True, error_model="numpy", fastmath=True)
def _subtract_stiffness_times(x, springs, rest_length, stiffness, p, out):
    """``out -= K p`` for the springs' stiffness ``K`` at ``x`` (the blocks of
    :func:`burnsim.shell.implicit.spring_blocks`, applied without storing them)."""
    for s in range(springs.shape[0]):
        a, b = springs[s, 0], springs[s, 1]
        ex, ey, ez = x[b, 0] - x[a, 0], x[b, 1] - x[a, 1], x[b, 2] - x[a, 2]
        length = max(math.sqrt(ex * ex + ey * ey + ez * ez), 1e-300)
        ex, ey, ez = ex / length, ey / length, ez / length
        transverse = max(0.0, 1.0 - rest_length[s] / length)
        dx, dy, dz = p[b, 0] - p[a, 0], p[b, 1] - p[a, 1], p[b, 2] - p[a, 2]
        along = (1.0 - transverse) * (ex * dx + ey * dy + ez * dz)
        k = stiffness[s]
        fx = k * (along * ex + transverse * dx)
        fy = k * (along * ey + transverse * dy)
        fz = k * (along * ez + transverse * dz)
        out[a, 0] += fx
        out[a, 1] += fy
        out[a, 2] += fz
        out[b, 0] -= fx
        out[b, 1] -= fy
        out[b, 2] -= fz


@njit(cache=True, error_model="numpy", fastmath=True)
def _power_iteration(x, springs, rest_length, stiffness, scale, vector, iterations):
    """The Rayleigh quotient of ``M^-1/2 K M^-1/2`` after ``iterations`` power iterations
    from ``vector`` (V, 3), which is left holding the last iterate (unit norm)."""
    image = np.empty_like(vector)
    scaled = np.empty_like(vector)
    largest = 0.0
    for _ in range(iterations):
        norm2 = 0.0
        for i in range(vector.shape[0]):
            for axis in range(3):
                scaled[i, axis] = scale[i] * vector[i, axis]
                norm2 += vector[i, axis] * vector[i, axis]
                image[i, axis] = 0.0
        if norm2 == 0.0:
            return 0.0
        # K p is minus the springs' force change: image = -(-K p), summed the force's way
        _subtract_stiffness_times(x, springs, rest_length, stiffness, scaled, image)
        quotient, size = 0.0, 0.0
        for i in range(vector.shape[0]):
            for axis in range(3):
                image[i, axis] *= -scale[i]
                quotient += vector[i, axis] * image[i, axis]
                size += image[i, axis] * image[i, axis]
        largest = quotient / norm2
        size = max(math.sqrt(size), 1e-300)
        for i in range(vector.shape[0]):
            for axis in range(3):
                vector[i, axis] = image[i, axis] / size
    return largest


def highest_frequency(x: np.ndarray, dyn: Dynamics, mode: np.ndarray | None = None) -> float:
    """The lattice's highest angular frequency [rad/s] at positions ``x`` (V, 3) [m]:
    ``sqrt(lambda_max)`` of ``M^-1/2 K M^-1/2`` over the free vertices (``K`` the springs'
    stiffness there, :func:`burnsim.shell.implicit.spring_blocks`), by power iteration (a
    compiled loop) from a fixed broadband start. The Rayleigh quotient converges from
    below, so the estimate is raised by UNDERESTIMATE, and never exceeds
    :func:`frequency_bound`.

    ``mode`` (V, 3), when given, carries the iteration on from one call to the next: the
    start is the broadband vector plus the last call's mode (each at unit norm), so a mode
    that rises elsewhere is still seeded, and WARM_ITERATIONS suffice once the mode is held
    (POWER_ITERATIONS while it is zero); it is left holding this call's mode.
    """
    scale = np.sqrt(dyn.inverse_mass)  # zero at pinned vertices
    index = np.arange(x.size, dtype=np.float64).reshape(x.shape)
    vector = np.cos(GOLDEN_ANGLE * index) * scale[:, None]
    vector /= max(float(np.linalg.norm(vector)), 1e-300)
    iterations = POWER_ITERATIONS
    held = 0.0 if mode is None else float(np.linalg.norm(mode))
    if held > 0.0:
        vector += mode / held
        iterations = WARM_ITERATIONS
    largest = _power_iteration(np.ascontiguousarray(x, np.float64), dyn.springs,
                               np.asarray(dyn.rest_length, np.float64),
                               np.asarray(dyn.stiffness, np.float64), scale, vector, iterations)
    if mode is not None:
        mode[...] = vector
    return min(UNDERESTIMATE * math.sqrt(max(largest, 0.0)), frequency_bound(dyn))


def auto_substeps(dyn: Dynamics, dt: float, most: int, x: np.ndarray | None = None,
                  fraction: float = SAFETY, mode: np.ndarray | None = None) -> int:
    """Substeps that keep ``h omega < 2 fraction``: ``omega`` the lattice's highest frequency
    at positions ``x`` (:func:`highest_frequency`, warm from ``mode`` if given), or its upper
    bound
    (:func:`frequency_bound`) when ``x`` is not given, and at least the outer forces' drag
    rate ``D / m``."""
    if not (dyn.inverse_mass > 0).any():
        return 1
    omega = frequency_bound(dyn) if x is None else highest_frequency(x, dyn, mode)
    if dyn.drag_blocks is not None:
        # the drag taken explicitly in each substep needs h D / m < 2 too (trace D >= its
        # largest eigenvalue: D is positive semi-definite)
        rate = np.trace(dyn.drag_blocks, axis1=1, axis2=2) * dyn.inverse_mass
        omega = max(omega, float(rate.max()))
    return int(min(most, max(1, math.ceil(dt * omega / (2.0 * fraction)))))


def constrain(x, v, dyn, h):
    """Position constraints after an update; velocities take up the corrections / h,
    but never gain speed from them (a constraint only takes energy out)."""
    x_before = x.copy()
    speed = np.linalg.norm(v, axis=1)
    if dyn.stretch_limit is not None:
        live = dyn.live_springs if dyn.live_springs is not None else slice(None)
        limit_stretch(x, dyn.springs[live], dyn.rest_length[live], dyn.stretch_limit,
                      dyn.inverse_mass, passes=dyn.stretch_passes)
    ground_contact(x, dyn.ground)
    v += (x - x_before) / h
    faster = np.linalg.norm(v, axis=1)
    v *= np.minimum(1.0, speed / np.maximum(faster, 1e-300))[:, None]


def explicit_step(x, v, external, dyn: Dynamics, dt: float) -> None:
    """Eqs. (13)-(15), in place: the paper's explicit update (unstable past its bound)."""
    force = external + spring_forces(x, dyn.springs, dyn.rest_length, dyn.stiffness)
    acceleration = (force + damping_force(v, dyn.damping)) * dyn.inverse_mass[:, None]
    v += acceleration * dt
    x += v * dt + 0.5 * acceleration * dt**2
    constrain(x, v, dyn, dt)


@njit(cache=True, error_model="numpy", inline="always")
def _stop_on_ground(v, inverse_mass, bottom, top, friction_static, friction_kinetic):
    """The ground stops couple ``(bottom, top)``'s fall as a whole (velocities (3, V)) and
    its friction acts on the couple's tangential momentum with the normal impulse it gave
    (:mod:`burnsim.shell.ground`); the faces keep their velocity relative to each other."""
    mass = impulse = px = py = 0.0
    for i in (bottom, top):
        if inverse_mass[i] > 0.0:
            m = 1.0 / inverse_mass[i]
            impulse += m * max(-v[2, i], 0.0)
            v[2, i] = max(v[2, i], 0.0)
            mass += m
            px += m * v[0, i]
            py += m * v[1, i]
    if mass > 0.0:
        vx, vy = px / mass, py / mass
        fx, fy = friction(vx, vy, impulse / mass, friction_static, friction_kinetic)
        for i in (bottom, top):
            if inverse_mass[i] > 0.0:
                v[0, i] += fx - vx
                v[1, i] += fy - vy


@njit(cache=True, error_model="numpy", fastmath=True)
def _symplectic_substeps(x, v, external, offsets, stiffness, rest_length, inverse_mass,
                         damping_factor, h, substeps, ground, friction_static,
                         friction_kinetic, drag, contact_pairs, contact_distance,
                         contact_restitution, contact_rate):
    """The substeps on positions, velocities and outer forces stored by coordinate, (3, V),
    the springs as :mod:`burnsim.shell.stencil` slots (G, V)."""
    count = x.shape[1]
    half = count // 2
    force = np.empty_like(x)
    pull = np.empty_like(x)
    start = v.copy()
    for _ in range(substeps):
        force[:] = external
        # the outer forces' change with the velocity since the step began, -D (v - v0)
        for i in range(drag.shape[0]):
            for a in range(3):
                for b in range(3):
                    force[a, i] -= drag[i, a, b] * (v[b, i] - start[b, i])
        add_stencil_forces(x, offsets, stiffness, rest_length, force, pull)
        for axis in range(3):
            for i in range(count):
                v[axis, i] = (v[axis, i] + h * inverse_mass[i] * force[axis, i]) * (
                    damping_factor[i])
        if contact_pairs.shape[0]:
            separate_couples(x.T, v.T, inverse_mass, contact_pairs, contact_distance,
                             contact_restitution, contact_rate)
        # A couple lying on the table stops moving into it before it drifts, with the
        # table's friction (resting contact at velocity level: a held sheet never creeps).
        for c in range(half):
            if min(x[2, c], x[2, c + half]) <= ground:
                _stop_on_ground(v, inverse_mass, c, c + half, friction_static,
                                friction_kinetic)
        for axis in range(3):
            for i in range(count):
                x[axis, i] += h * v[axis, i]
        # The table pushes every couple that reaches below it back up as a whole (its
        # faces keep their distance) and stops its fall, with its friction
        # (:mod:`burnsim.shell.ground`), in every substep.
        for c in range(half):
            low = min(x[2, c], x[2, c + half])
            if low < ground:
                for i in (c, c + half):
                    x[2, i] += ground - low
                _stop_on_ground(v, inverse_mass, c, c + half, friction_static,
                                friction_kinetic)


def symplectic_step(x, v, external, dyn: Dynamics, dt: float, substeps: int) -> None:
    """Semi-implicit Euler with implicit damping in ``substeps`` equal substeps, in place:
    per substep ``h``, ``v = (v + h F(x) / m) / (1 + h c / m)``, ``x += h v`` (a compiled
    loop over the substeps, the springs taken as a stencil, :mod:`burnsim.shell.stencil`:
    the cost is substeps x springs). The ground
    plane acts in every substep, so a sheet on a table never sinks into it within a step,
    and the outer forces follow the velocity through their derivative ``-dF/dv``
    (``dyn.drag_blocks``, the wind's drag): ``F = F0 - D (v - v0)`` in every substep, so a
    light sheet in a strong wind does not overshoot. Where the sheet meets itself
    (``dyn.contact_pairs``), every substep stops the couples' approach
    (:func:`burnsim.shell.contact.separate_couples`).

    The position constraints act once, at the end of the step.
    """
    h = dt / substeps
    damping = 1.0 / (1.0 + h * dyn.damping * dyn.inverse_mass)
    positions = np.ascontiguousarray(x.T, np.float64)
    velocities = np.ascontiguousarray(v.T, np.float64)
    _symplectic_substeps(positions, velocities, np.ascontiguousarray(external.T, np.float64),
                         dyn.stencil.offsets, dyn.stencil.slots(dyn.stiffness, 0.0),
                         dyn.stencil.slots(dyn.rest_length, 1.0),
                         np.asarray(dyn.inverse_mass, np.float64), damping, float(h),
                         int(substeps), -np.inf if dyn.ground is None else float(dyn.ground),
                         float(dyn.friction[0]), float(dyn.friction[1]),
                         np.zeros((0, 3, 3)) if dyn.drag_blocks is None
                         else np.ascontiguousarray(dyn.drag_blocks, np.float64),
                         np.zeros((0, 2), np.int64) if dyn.contact_pairs is None
                         else np.ascontiguousarray(dyn.contact_pairs, np.int64),
                         float(dyn.contact_distance), float(dyn.contact_restitution),
                         1.0 / dt)
    x[...] = positions.T
    v[...] = velocities.T
    constrain(x, v, dyn, dt)
