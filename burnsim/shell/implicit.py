"""Linearised backward Euler for the lattice (Baraff-Witkin), solved by preconditioned CG.

One step of ``h`` solves, for the velocity change ``dv`` of the free vertices,

    (M + h C + h D + h^2 K) dv = h (f(x) - h K v)

with ``M`` the masses, ``C`` the damping of eq. (12), ``D = -df/dv`` of the
outer forces (the wind's drag), ``f`` every force at the start of the step and
``K = -df/dx`` the springs' stiffness matrix, then sets
``v += dv``, ``x += h v``. Per spring, with ``e`` the unit direction, ``l`` its
length and ``l0`` its rest length, the 3 x 3 block is

    K_s = k (e e^T + max(0, 1 - l0 / l) (I - e e^T))

(the transverse term of a compressed spring is dropped, so ``K`` stays positive
semi-definite and the system positive definite: stable at any step).

The system is solved matrix-free (compiled loops over the springs) by
conjugate gradients from the last step's ``dv``, preconditioned with a sparse
LU factorisation of the same system taken at an earlier step. The sheet's
shape, masses and stiffness change slowly, so an old factor stays a good
preconditioner; it is rebuilt when CG needs more than ``refactor_after``
iterations (and on the first step, or when ``h`` or the pinned set changes):
each CG iteration applies the factor (about 0.5 ms for a 17 x 17 x 2 lattice),
a factorisation costs some 40 of them.
Contact with the ground is part of the solve (as in Baraff and Witkin's
filtered CG): a vertex resting on the ground plane has its vertical velocity
held at zero within the step, unless the table would have to pull it down to
do so, in which case it is released and the step solved again. A table that
only pushed the sheet back after a step would let gravity press a light sheet
into it by ``g h^2`` every step and flatten a curl by an amount that depends
on ``h``.

The step converges
to the implicit Euler solution, so a static shape (a cantilever's droop, a
curl held against gravity) is the true equilibrium of the springs.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit
from scipy import sparse
from scipy.sparse.linalg import splu

from burnsim.errors import NotConvergedError
from burnsim.shell.forces import spring_forces

#: A vertex this close above the ground plane [m] rests on it (round-off of the
#: ground projection, which puts it exactly there).
GROUND_TOLERANCE = 1e-9


@njit(cache=True, error_model="numpy")
def _spring_blocks(x, springs, rest_length, stiffness):
    blocks = np.empty((springs.shape[0], 3, 3))
    for s in range(springs.shape[0]):
        a, b = springs[s, 0], springs[s, 1]
        e = (x[b, 0] - x[a, 0], x[b, 1] - x[a, 1], x[b, 2] - x[a, 2])
        length = max(math.sqrt(e[0] * e[0] + e[1] * e[1] + e[2] * e[2]), 1e-300)
        transverse = max(0.0, 1.0 - rest_length[s] / length)
        for i in range(3):
            for j in range(3):
                outer = e[i] * e[j] / (length * length)
                blocks[s, i, j] = stiffness[s] * (outer + transverse * ((i == j) - outer))
    return blocks


def spring_blocks(x: np.ndarray, springs: np.ndarray, rest_length: np.ndarray,
                  stiffness: np.ndarray) -> np.ndarray:
    """The springs' stiffness blocks ``K_s`` (S, 3, 3) [N/m] at positions ``x`` (V, 3)."""
    return _spring_blocks(x, springs, np.asarray(rest_length, np.float64),
                          np.asarray(stiffness, np.float64))


@njit(cache=True, error_model="numpy")
def _apply_blocks(blocks, springs, p):
    out = np.zeros_like(p)
    for s in range(springs.shape[0]):
        a, b = springs[s, 0], springs[s, 1]
        for i in range(3):
            pull = (blocks[s, i, 0] * (p[a, 0] - p[b, 0]) + blocks[s, i, 1] * (p[a, 1] - p[b, 1])
                    + blocks[s, i, 2] * (p[a, 2] - p[b, 2]))
            out[a, i] += pull
            out[b, i] -= pull
    return out


def apply_stiffness(blocks: np.ndarray, springs: np.ndarray, p: np.ndarray) -> np.ndarray:
    """``K p`` (V, 3) for a displacement-like field ``p`` (V, 3)."""
    return _apply_blocks(blocks, springs, np.ascontiguousarray(p, dtype=np.float64))


def assemble(blocks: np.ndarray, springs: np.ndarray, diagonal: np.ndarray,
             h: float, drag: np.ndarray | None = None) -> sparse.csc_matrix:
    """``M + h C + h D + h^2 K`` as a sparse (3V, 3V) matrix; ``diagonal`` (V,) is
    ``m + h c``, ``drag`` (V, 3, 3) the blocks of ``D`` or None."""
    count = len(diagonal)
    axis = np.arange(3)
    rows, cols, values = [], [], []
    if drag is not None:
        vertex = np.arange(count)
        rows.append(np.broadcast_to(3 * vertex[:, None, None] + axis[None, :, None],
                                    drag.shape).ravel())
        cols.append(np.broadcast_to(3 * vertex[:, None, None] + axis[None, None, :],
                                    drag.shape).ravel())
        values.append(h * drag.ravel())
    for r, c, sign in ((0, 0, 1.0), (1, 1, 1.0), (0, 1, -1.0), (1, 0, -1.0)):
        row = 3 * springs[:, r, None, None] + axis[None, :, None]
        col = 3 * springs[:, c, None, None] + axis[None, None, :]
        rows.append(np.broadcast_to(row, blocks.shape).ravel())
        cols.append(np.broadcast_to(col, blocks.shape).ravel())
        values.append(sign * h * h * blocks.ravel())
    stiffness = sparse.coo_matrix((np.concatenate(values),
                                   (np.concatenate(rows), np.concatenate(cols))),
                                  shape=(3 * count, 3 * count))
    return (stiffness + sparse.diags(np.repeat(diagonal, 3))).tocsc()


class BackwardEuler:
    """Backward Euler steps with a cached LU preconditioner (see the module docstring).

    The factor is of the system over the DOFs that were active (free, not held
    by the ground) when it was taken; DOFs that became active since are
    preconditioned by their diagonal.
    """

    def __init__(self, tolerance: float, max_iterations: int, refactor_after: int):
        self.tolerance = tolerance
        self.max_iterations = max_iterations
        self.refactor_after = refactor_after
        self.lu = None
        self.factored_h: float | None = None
        self.position_in_factor: np.ndarray | None = None
        self.stale = True
        self.factorisations = 0
        self.previous: np.ndarray | None = None  # the last step's dv (3V,)

    def _factor(self, system_of, active: np.ndarray, h: float) -> None:
        system = system_of()
        # The system is symmetric positive definite: no pivoting, a symmetric ordering.
        self.lu = splu(system[active][:, active].tocsc(), permc_spec="MMD_AT_PLUS_A",
                       diag_pivot_thresh=0.0, options={"SymmetricMode": True})
        self.factored_h = h
        self.position_in_factor = np.full(system.shape[0], -1)
        self.position_in_factor[active] = np.arange(len(active))
        self.stale = False
        self.factorisations += 1

    def advance(self, x: np.ndarray, v: np.ndarray, external: np.ndarray, dyn,
                h: float) -> None:
        """One backward Euler step of ``h`` [s] in place (position constraints are the
        caller's; resting contact with ``dyn.ground`` is solved here)."""
        free = dyn.inverse_mass > 0
        free_dofs = np.flatnonzero(np.repeat(free, 3))
        resting = np.zeros(len(x), bool)
        if dyn.ground is not None:
            resting = free & (x[:, 2] <= dyn.ground + GROUND_TOLERANCE)
            v[resting, 2] = np.maximum(v[resting, 2], 0.0)
        blocks = spring_blocks(x, dyn.springs, dyn.rest_length, dyn.stiffness)
        diagonal = dyn.mass + h * dyn.damping
        force = external + spring_forces(x, dyn.springs, dyn.rest_length, dyn.stiffness)
        # Backward Euler: (M + h C + h^2 K) dv = h (F - C v - h K v); the damping force
        # -C v of eq. (12) is part of the step's force, not only of the matrix.
        damping_force = -dyn.damping[:, None] * v
        rhs = (h * (force + damping_force - h * apply_stiffness(blocks, dyn.springs, v))).ravel()

        drag = dyn.drag_blocks

        def apply(p: np.ndarray) -> np.ndarray:
            field = p.reshape(-1, 3)
            out = diagonal[:, None] * field + h * h * apply_stiffness(blocks, dyn.springs, field)
            if drag is not None:
                out += h * np.einsum("vij,vj->vi", drag, field)
            return out.ravel()

        def system_of():
            return assemble(blocks, dyn.springs, diagonal, h, drag)

        # CG stops at tolerance x the step's impulse scale: the right-hand side, or the
        # outer forces' impulse where the sheet rests in balance and the right side is ~0.
        scale = max(float(np.linalg.norm(rhs[free_dofs])),
                    h * float(np.linalg.norm(external[free])))
        held = np.flatnonzero(resting) * 3 + 2
        refactored = False
        for _ in range(2):  # solve; release the vertices the table would pull down; again
            active = np.setdiff1d(free_dofs, held, assume_unique=True)
            if self.stale or self.factored_h != h:
                self._factor(system_of, active, h)
                refactored = True
            change, iterations, residual = self._solve(apply, rhs, active, diagonal, scale)
            if not residual <= self.tolerance and not refactored:  # an old factor: a fresh one
                self._factor(system_of, active, h)
                refactored = True
                change, iterations, residual = self._solve(apply, rhs, active, diagonal,
                                                           scale)
            if not residual <= self.tolerance:  # NaN too
                raise NotConvergedError(
                    f"the implicit solve did not converge: CG reached a relative residual "
                    f"of {residual:.3g} in integrator.max_iterations = {self.max_iterations}, "
                    f"above integrator.tolerance = {self.tolerance:g}",
                    "raise integrator.max_iterations or shorten dt")
            if held.size == 0:
                break
            pull = apply(change)[held] - rhs[held]  # the table's impulse on the held DOFs
            if (pull >= 0.0).all():
                break
            held = held[pull >= 0.0]
        # An old factor that no longer preconditions well is rebuilt for the next step.
        self.stale = iterations > self.refactor_after
        v += change.reshape(-1, 3)
        x += h * v

    def _solve(self, apply, rhs: np.ndarray, active: np.ndarray, diagonal: np.ndarray,
               scale: float) -> tuple[np.ndarray, int, float]:
        """CG over the ``active`` DOFs (the others do not change)."""
        size = len(rhs)
        position = self.position_in_factor[active]
        known = position >= 0
        local = 1.0 / np.repeat(diagonal, 3)[active]

        def matvec(p_active: np.ndarray) -> np.ndarray:
            p = np.zeros(size)
            p[active] = p_active
            return apply(p)[active]

        def precondition(r_active: np.ndarray) -> np.ndarray:
            r = np.zeros(self.lu.shape[0])
            r[position[known]] = r_active[known]
            z = r_active * local
            z[known] = self.lu.solve(r)[position[known]]
            return z

        # From the last step's change: the sheet's motion changes little in a step.
        start = None if self.previous is None else self.previous[active]
        solution, iterations, residual = conjugate_gradient(
            matvec, precondition, rhs[active], self.tolerance, self.max_iterations, scale, start)
        change = np.zeros(size)
        change[active] = solution
        self.previous = change
        return change, iterations, residual


def conjugate_gradient(matvec, precondition, b: np.ndarray, tolerance: float,
                       max_iterations: int, scale: float | None = None,
                       start: np.ndarray | None = None) -> tuple[np.ndarray, int, float]:
    """Preconditioned CG from ``start`` (default zero) until ``|r| <= tolerance * scale``
    (default ``|b|``): ``(solution, iterations, residual / scale)``."""
    norm_b = float(np.linalg.norm(b)) if scale is None else scale
    solution = np.zeros_like(b) if start is None else start.copy()
    residual = b - matvec(solution) if start is not None else b.copy()
    if norm_b == 0.0 or float(np.linalg.norm(residual)) <= tolerance * norm_b:
        return solution, 0, 0.0
    z = precondition(residual)
    direction = z.copy()
    rz = float(residual @ z)
    relative = 1.0
    for iteration in range(1, max_iterations + 1):
        a_direction = matvec(direction)
        step = rz / float(direction @ a_direction)
        solution += step * direction
        residual -= step * a_direction
        relative = float(np.linalg.norm(residual)) / norm_b
        if relative <= tolerance:
            return solution, iteration, relative
        z = precondition(residual)
        rz_next = float(residual @ z)
        direction = z + (rz_next / rz) * direction
        rz = rz_next
    return solution, max_iterations, relative
