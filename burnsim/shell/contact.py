"""Self-contact: where the sheet meets itself, it does not pass through it.

A curling flap rolls onto its own sheet, and a draping cloth folds onto itself. The
lattice's couples (each couple's midpoint on the mid-surface) keep a contact
distance ``d`` [m] from every couple that lies far from them on the sheet at rest
(at least ``REST_APART * d`` away): neighbours on the sheet are held apart by the
springs, not by contact. Burnt areas touch too: their char and ash lie on the sheet
rather than sink through it.

``d`` is set in lattice spacings (:attr:`burnsim.config.Lattice.self_contact`): a
couple passes through a flat cell of four others only where it comes within
``spacing / sqrt(2)`` of one of them, so at ``d >= spacing / sqrt(2)`` no couple
slips through a flat layer of the sheet.

At the start of a step the pairs that may touch within it, those closer than
``REACH * d``, are found (a k-d tree). In every substep of the symplectic scheme, after
the velocity update, each such pair closer than ``d`` gets at least the speed apart
along the line between them that parts them to ``d`` within a step ``dt``,
``(d - |x_b - x_a|) / dt``: an approach stops (inelastically: no bounce) and an
overlap opens over a step. Each impulse is shared by the couples' inverse masses,
equal and opposite, so momentum is kept; there is no friction. Only velocities change,
and in every substep: a couple moved in a jump, or pushed once a step, would set its
stiff springs ringing or be pulled back by them within the step.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit
from scipy.spatial import cKDTree

#: Pairs closer than this many contact distances at rest are neighbours on the sheet,
#: held by its springs: they do not touch. (Two couples that far apart along the
#: sheet come within ``d`` only once it has folded back on itself between them.)
REST_APART = 2.0
#: Pairs closer than this many contact distances at the start of a step may touch within
#: it (a couple moves less than ``(REACH - 1) d`` in a step relative to another).
REACH = 2.0


def candidate_pairs(mid: np.ndarray, rest_mid: np.ndarray, distance: float) -> np.ndarray:
    """Pairs (K, 2) int64 of couples closer than ``REACH * distance`` [m] now that are at
    least ``REST_APART * distance`` apart at rest; ``mid`` (C, 3) [m] the couples'
    midpoints, ``rest_mid`` (C, 3) [m] at rest."""
    near = cKDTree(mid).query_pairs(REACH * distance, output_type="ndarray")
    pairs = near.astype(np.int64).reshape(-1, 2)
    apart = np.linalg.norm(rest_mid[pairs[:, 1]] - rest_mid[pairs[:, 0]], axis=1)
    return pairs[apart >= REST_APART * distance]


@njit(cache=True, error_model="numpy", fastmath=True)
def separate_couples(x, v, inverse_mass, pairs, distance, rate):
    """One Gauss-Seidel pass over the couple ``pairs`` (K, 2), in place on the velocities
    ``v`` (V, 3) [m/s] of the lattice at ``x`` (V, 3) [m] (bottom layer first): a pair
    closer than ``distance`` [m] gets at least the speed apart ``(distance - l) rate``
    (``rate`` [1/s], one over the step). A couple moves as one, with its centre-of-mass
    velocity; ``inverse_mass`` (V,) [1/kg], 0 where held (a held couple does not move)."""
    half = x.shape[0] // 2
    for p in range(pairs.shape[0]):
        a, b = pairs[p, 0], pairs[p, 1]
        ia, ib = a + half, b + half
        if (inverse_mass[a] == 0.0 or inverse_mass[ia] == 0.0) and (
                inverse_mass[b] == 0.0 or inverse_mass[ib] == 0.0):
            continue
        gap = np.empty(3)
        for axis in range(3):
            gap[axis] = 0.5 * (x[b, axis] + x[ib, axis] - x[a, axis] - x[ia, axis])
        length = math.sqrt(gap[0] ** 2 + gap[1] ** 2 + gap[2] ** 2)
        if length >= distance or length == 0.0:
            continue
        # couple masses m = m_bottom + m_top, centre-of-mass velocities
        free_a = inverse_mass[a] > 0.0 and inverse_mass[ia] > 0.0
        free_b = inverse_mass[b] > 0.0 and inverse_mass[ib] > 0.0
        mass_a = 1.0 / inverse_mass[a] + 1.0 / inverse_mass[ia] if free_a else math.inf
        mass_b = 1.0 / inverse_mass[b] + 1.0 / inverse_mass[ib] if free_b else math.inf
        parting = 0.0
        for axis in range(3):
            va = (v[a, axis] / inverse_mass[a] + v[ia, axis] / inverse_mass[ia]) / mass_a \
                if free_a else 0.0
            vb = (v[b, axis] / inverse_mass[b] + v[ib, axis] / inverse_mass[ib]) / mass_b \
                if free_b else 0.0
            parting += (vb - va) * gap[axis] / length
        wanted = (distance - length) * rate
        if parting >= wanted:
            continue
        impulse = (wanted - parting) / (1.0 / mass_a + 1.0 / mass_b)
        for axis in range(3):
            kick = impulse * gap[axis] / length
            if free_a:
                v[a, axis] -= kick / mass_a
                v[ia, axis] -= kick / mass_a
            if free_b:
                v[b, axis] += kick / mass_b
                v[ib, axis] += kick / mass_b
