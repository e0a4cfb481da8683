"""Self-contact: where the sheet meets itself, it does not pass through it.

A curling flap rolls onto its own sheet, and a draping cloth folds onto itself. The
lattice's couples (each couple's midpoint on the mid-surface) keep a contact
distance ``d`` [m] from every couple that lies far from them on the sheet at rest
(at least ``REST_APART * d`` away): neighbours on the sheet are held apart by the
springs, not by contact. Burnt areas touch too: their char and ash lie on the sheet
rather than sink through it where they meet it far from where they grew; next to it, a
couple burnt through (its springs pull but no longer push) can crumple through the live
sheet late in a burn, in blocks the recording does not draw (tests/test_scenes.py).

``d`` is set in lattice spacings (:attr:`burnsim.config.Lattice.self_contact`): a
couple passes through a flat cell of four others only where it comes within
``spacing / sqrt(2)`` of one of them, so at ``d >= spacing / sqrt(2)`` no couple
slips through a flat layer of the sheet.

At the start of a step the pairs that may touch within it are found (k-d trees): those
closer than ``REACH * d``, and as much farther as the pair's two couples move off the
sheet's median velocity in the step (``SWEEP`` times it), at their speeds now. The midsurface scheme
steps them in rounds of substeps, each taking those closer than ``REACH * d`` at its start,
so short that no pair closes more than ``(REACH - 1) d`` in one at ``SWEEP`` times its speed
now; pairs found within ``REACH * d`` at the step's start alone missed the fold of a curtain
thrown up by a gust, its cloth moving ten times that in a step. In every substep of the
symplectic and midsurface schemes, after the velocity update, each such pair closer than
``d`` gets at least the speed apart along the line between them that parts them to ``d``
within a step ``dt``, ``(d - |x_b - x_a|) / dt``, and at least ``e`` times the speed at
which it was closing (``e`` the restitution,
:attr:`burnsim.config.Lattice.contact_restitution`): at ``e = 0`` an approach stops (no
bounce) and an overlap opens over a step; at ``e = 1`` the pair parts as fast as it met, and
the contact takes no energy. Each impulse is shared by the couples' inverse masses, equal
and opposite, so momentum is kept; there is no friction. Only velocities change, and in
every substep: a couple moved in a jump, or pushed once a step, would set its stiff springs
ringing or be pulled back by them within the step.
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
#: it, if they close less than ``(REACH - 1) d`` in it: slower than that, every pair that
#: may touch is found.
REACH = 2.0
#: A sheet that moves faster has its pairs found out to this many times as far as two of
#: its couples close in a step at their speeds at its start: room for them to double within
#: the step (a curtain thrown up by a gust closes folds at 6 m/s, 20 cm a step).
SWEEP = 2.0


def candidate_pairs(mid: np.ndarray, rest_mid: np.ndarray, distance: float,
                    velocity: np.ndarray | None = None, dt: float = 0.0) -> np.ndarray:
    """Pairs (K, 2) int64 of couples at least ``REST_APART * distance`` apart at rest that
    may touch within a step ``dt`` [s]: closer now than ``REACH * distance`` [m] plus each
    couple's sweep, ``SWEEP`` times as far as it moves in the step at ``velocity`` (C, 3)
    [m/s] off the couples' median velocity (none without it). Two couples close at most
    the sum of their speeds off any common velocity, so every pair that closes in the step
    less than ``SWEEP`` times as fast as it does now is among them; the median (of each
    component) leaves the large sweeps to a piece that falls away, not to the sheet it
    leaves, as a mean between the two would. ``mid`` (C, 3) [m] the
    couples' midpoints, ``rest_mid`` (C, 3) [m] at rest.

    A piece cut loose and falling away keeps its pairs to the sheet it leaves only while
    it is within its sweep of it: the couples are searched in classes of sweep (up to the
    reach, then each class up to twice the last), each pair of classes out to the reach and
    both classes' widest sweeps, and the pairs found kept where they are within their own
    two sweeps."""
    reach = REACH * distance
    sweep = np.zeros(len(mid))
    if velocity is not None:
        speed = np.linalg.norm(velocity - np.median(velocity, axis=0), axis=1)
        # a couple gone non-finite (a run blowing up, which the step's check then stops)
        # is looked for within the reach alone
        sweep = SWEEP * np.where(np.isfinite(speed), speed, 0.0) * dt
    classes = np.ceil(np.log2(np.maximum(sweep, reach) / reach)).astype(np.int64)
    members = [np.flatnonzero(classes == k) for k in np.unique(classes)]
    trees = [cKDTree(mid[m]) for m in members]
    widest = [sweep[m].max() for m in members]
    found = []
    for k, (tree_k, members_k) in enumerate(zip(trees, members, strict=True)):
        for m in range(k + 1):
            radius = reach + widest[k] + widest[m]
            if m == k:
                near = tree_k.query_pairs(radius, output_type="ndarray").reshape(-1, 2)
            else:
                records = tree_k.sparse_distance_matrix(trees[m], radius,
                                                        output_type="ndarray")
                near = np.stack([records["i"], records["j"]], axis=1)
            found.append(np.stack([members_k[near[:, 0]], members[m][near[:, 1]]], axis=1))
    pairs = np.sort(np.concatenate(found).astype(np.int64), axis=1)
    return _apart_at_rest(rest_mid, _within_sweeps(mid, pairs, reach, sweep), distance)


@njit(cache=True, error_model="numpy")
def _within_sweeps(x, pairs, reach, sweep):
    """The ``pairs`` (K, 2) of rows of ``x`` (C, 3) [m] closer than ``reach`` [m] and both
    couples' ``sweep`` (C,) [m]."""
    keep = np.zeros(pairs.shape[0], np.bool_)
    for p in range(pairs.shape[0]):
        a, b = pairs[p, 0], pairs[p, 1]
        limit = reach + sweep[a] + sweep[b]
        keep[p] = ((x[b, 0] - x[a, 0]) ** 2 + (x[b, 1] - x[a, 1]) ** 2
                   + (x[b, 2] - x[a, 2]) ** 2) < limit * limit
    return pairs[keep]


@njit(cache=True, error_model="numpy")
def _apart_at_rest(rest, pairs, distance):
    """The ``pairs`` (K, 2) at least ``REST_APART * distance`` [m] apart at ``rest``."""
    keep = np.zeros(pairs.shape[0], np.bool_)
    apart = (REST_APART * distance) ** 2
    for p in range(pairs.shape[0]):
        a, b = pairs[p, 0], pairs[p, 1]
        keep[p] = ((rest[b, 0] - rest[a, 0]) ** 2 + (rest[b, 1] - rest[a, 1]) ** 2
                   + (rest[b, 2] - rest[a, 2]) ** 2) >= apart
    return pairs[keep]


def pairs_within(x: np.ndarray, pairs: np.ndarray, reach: float) -> np.ndarray:
    """The ``pairs`` (K, 2) of rows of ``x`` (C, 3) [m] closer than ``reach`` [m]."""
    return _within_sweeps(x, pairs, reach, np.zeros(len(x)))


@njit(cache=True, error_model="numpy")
def fastest_closing(v, pairs):
    """The largest speed apart [m/s] of the ``pairs`` (K, 2) at velocities ``v`` (C, 3)."""
    fastest = 0.0
    for p in range(pairs.shape[0]):
        a, b = pairs[p, 0], pairs[p, 1]
        fastest = max(fastest, math.sqrt((v[b, 0] - v[a, 0]) ** 2 + (v[b, 1] - v[a, 1]) ** 2
                                         + (v[b, 2] - v[a, 2]) ** 2))
    return fastest


@njit(cache=True, error_model="numpy", inline="always")
def parting_speed(parting, length, distance, restitution, rate):
    """The least speed apart [m/s] of a pair ``length`` [m] apart, closer than its contact
    ``distance`` [m], that parts at ``parting`` [m/s] now (negative: closing):
    ``max((d - l) rate, -e parting)`` (module docstring; ``rate`` [1/s] one over the step,
    ``e`` = ``restitution`` [1])."""
    return max((distance - length) * rate, -restitution * parting)


@njit(cache=True, error_model="numpy", fastmath=True)
def separate_couples(x, v, inverse_mass, pairs, distance, restitution, rate):
    """One Gauss-Seidel pass over the couple ``pairs`` (K, 2), in place on the velocities
    ``v`` (V, 3) [m/s] of the lattice at ``x`` (V, 3) [m] (bottom layer first): a pair
    closer than ``distance`` [m] gets at least the speed apart :func:`parting_speed`
    (``restitution`` [1], ``rate`` [1/s]). A couple moves as one, with its centre-of-mass
    velocity; ``inverse_mass`` (V,) [1/kg], 0 where held (a held couple does not move)."""
    half = x.shape[0] // 2
    for p in range(pairs.shape[0]):
        a, b = pairs[p, 0], pairs[p, 1]
        # a couple's inverse mass 1 / (m_bottom + m_top), 0 where either vertex is held
        free_a = inverse_mass[a] * inverse_mass[a + half]
        free_b = inverse_mass[b] * inverse_mass[b + half]
        inverse_a = free_a / (inverse_mass[a] + inverse_mass[a + half]) if free_a else 0.0
        inverse_b = free_b / (inverse_mass[b] + inverse_mass[b + half]) if free_b else 0.0
        if inverse_a + inverse_b == 0.0:
            continue
        gx = 0.5 * (x[b, 0] + x[b + half, 0] - x[a, 0] - x[a + half, 0])
        gy = 0.5 * (x[b, 1] + x[b + half, 1] - x[a, 1] - x[a + half, 1])
        gz = 0.5 * (x[b, 2] + x[b + half, 2] - x[a, 2] - x[a + half, 2])
        length = math.sqrt(gx * gx + gy * gy + gz * gz)
        if length >= distance or length == 0.0:
            continue
        nx, ny, nz = gx / length, gy / length, gz / length
        # the centre-of-mass velocities' speed apart, (m_b v_b + m_t v_t) / (m_b + m_t)
        parting = 0.0
        for side, inverse, sign in ((a, inverse_a, -1.0), (b, inverse_b, 1.0)):
            if inverse > 0.0:
                top = side + half
                weight_bottom = inverse / inverse_mass[side]
                weight_top = inverse / inverse_mass[top]
                parting += sign * (
                    nx * (weight_bottom * v[side, 0] + weight_top * v[top, 0])
                    + ny * (weight_bottom * v[side, 1] + weight_top * v[top, 1])
                    + nz * (weight_bottom * v[side, 2] + weight_top * v[top, 2]))
        wanted = parting_speed(parting, length, distance, restitution, rate)
        if parting >= wanted:
            continue
        impulse = (wanted - parting) / (inverse_a + inverse_b)
        for side, inverse, sign in ((a, inverse_a, -1.0), (b, inverse_b, 1.0)):
            kick = sign * impulse * inverse
            for vertex in (side, side + half):
                v[vertex, 0] += kick * nx
                v[vertex, 1] += kick * ny
                v[vertex, 2] += kick * nz


def rounds(v: np.ndarray, contacts, substeps: int, dt: float) -> tuple[int, float]:
    """Rounds of a step's ``substeps`` for the pairs that may touch (``contacts``, a
    :class:`burnsim.shell.solvers.Contacts` or None), each round taking those closer than
    ``REACH d`` [m] at its start (the second value): so many that no pair, at ``SWEEP``
    times its speed apart at the step's start (``v`` (C, 3) [m/s]), closes more than
    ``(REACH - 1) d`` in one; one without self-contact, at most one a substep."""
    if contacts is None:
        return 1, 0.0
    distance = contacts.distance
    closing = fastest_closing(np.ascontiguousarray(v), contacts.pairs)
    if not math.isfinite(closing):  # a run blowing up: the step's check stops it
        return 1, REACH * distance
    count = math.ceil(SWEEP * closing * dt / ((REACH - 1.0) * distance))
    return int(min(substeps, max(1, count))), REACH * distance
