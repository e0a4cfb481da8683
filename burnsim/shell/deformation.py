"""Deformation per couple (eqs. 4-6) and the crumple it drives (eqs. 7-8), as a rest shape.

Per couple ``(i, j)``, top vertex ``t`` and bottom vertex ``b``, the faces
received heat ``dT`` (eq. 2) and pyrolysis ``dP`` (eq. 3) in a step. The face
that received more chars and shrinks more; we read eq. (6) as that
difference of shrinkage:

    de = alpha (dT_t - dT_b) + beta (dP_t - dP_b)          (eqs. 4-6)  [1]

``alpha`` and ``beta`` are face strains per unit of heat and pyrolysis. Two
faces ``t`` apart whose free lengths differ by ``de`` bend with curvature
``de / t`` (a bimetal strip), so the couple's turn of eq. (6), the angle by
which its two neighbours across its line (a lattice spacing ``a`` away) turn
toward the shrinking face, is ``D = de a / (2 t)``; the curvature does not
depend on the lattice spacing. The line is parallel to X or Y, whichever is
closer to the nearest fire front (:func:`axis_along_y`: the front's normal is the
gradient of the signed distance to it, defined ahead of the front too).

**D is shape, not a kick.** Charred paper stays curled when the fire has gone,
so each step's turn accumulates into the couples' *rest curvature*
``kappa = (kappa_x, kappa_y)`` [1/m] (bending in the x-z and y-z planes), and
the springs' rest lengths follow from it (:func:`rest_lengths`): a spring at
height ``z`` above the mid-surface, with in-plane direction ``(e_x, e_y)``,
has its in-plane rest length scaled by ``exp(-z (kappa_x e_x^2 + kappa_y
e_y^2))`` (the faces of a shell bent to curvature ``kappa`` are shorter and
longer by ``1 -+ kappa t / 2`` to first order; the exponential keeps every
length positive however tight the curl), and, being straight, it is the chord of the
arc it spans in the curled shape, not the arc. The mid-surface keeps its size. The
crumple force of eqs. (7)-(8), which carries each turned vertex ``A`` to the
position ``B`` the turn gives it, is then the springs' own pull toward that
rest shape: no displacement or force is added on top, so the shape reached
depends on the heat received and not on ``dt``.
"""

from __future__ import annotations

import numpy as np
from scipy import ndimage, sparse


def face_strain_difference(heat: np.ndarray, pyrolysis: np.ndarray, alpha: float,
                           beta: float) -> np.ndarray:
    """Eqs. (4)-(6): ``de`` (C,) [1] from per-vertex heat and pyrolysis (2 C,) of a step.

    Vertices are ordered bottom layer then top layer; ``de > 0`` bends toward the top.
    """
    heat_top_minus_bottom = heat.reshape(2, -1)[1] - heat.reshape(2, -1)[0]
    pyro_top_minus_bottom = pyrolysis.reshape(2, -1)[1] - pyrolysis.reshape(2, -1)[0]
    return alpha * heat_top_minus_bottom + beta * pyro_top_minus_bottom


def turn_angle(strain_difference: np.ndarray, along_y: np.ndarray, spacing: tuple[float, float],
               thickness: float) -> np.ndarray:
    """The paper's ``D`` (C,) [rad]: ``de a / (2 t)``, ``a`` the spacing across the line.

    ``spacing`` is ``(ax, ay)`` [m]; ``along_y`` (C,) bool, the line direction.
    """
    across = np.where(along_y, spacing[0], spacing[1])
    return strain_difference * across / (2.0 * thickness)


#: Fine samples per lattice spacing on which :func:`axis_along_y` finds the front (a
#: numerical resolution, not physics). About a disc the normals it gives are off by 6.6 /
#: 4.9 / 3.6 degrees on average on 17^2 / 33^2 / 65^2, against 9.8 / 7.0 / 5.7 found on the
#: lattice itself, for 0.7 / 2.7 / 11 ms a step.
FRONT_REFINEMENT = 4


def axis_along_y(ignited_share: np.ndarray, spacing: tuple[float, float],
                 refinement: int = FRONT_REFINEMENT) -> np.ndarray:
    """True where the rotation line is parallel to Y: ``(ny + 1, nx + 1)`` bool.

    ``ignited_share`` (ny + 1, nx + 1) is the ignited share of each couple's cells and
    ``spacing`` ``(ax, ay)`` [m] the lattice's. The line runs along the fire front nearest
    the couple, so it is parallel to Y where the front's normal is closer to X. The front is
    where the share, interpolated bilinearly on ``refinement`` samples a spacing, is one
    half; its normal is the gradient of the signed distance [m] to it (an exact Euclidean
    distance transform), defined at every couple, those ahead of the front too, which the
    heat reaches before the fire does. Where the share has no front (nothing yet half
    ignited, or everything), the normal is the share's own gradient.

    Not the share's gradient everywhere: it is zero beyond a spacing or so of the front, and
    the tie there put the line of every couple the heat reached first along Y. The finer the
    lattice, the narrower the band in which the share had a gradient, and the more the sheet
    curled along X (6.4 times as much as along Y over the board of ``hard-paper`` at 10 s on
    65^2, 2.7 on 33^2).
    """
    rows, columns = ignited_share.shape
    if min(rows, columns) < 2:
        return np.ones((rows, columns), bool)
    fine = refinement  # samples a spacing
    field = _bilinear_samples(ignited_share.astype(float), fine)
    step = (spacing[1] / fine, spacing[0] / fine)
    front = field >= 0.5
    if front.any() and not front.all():
        field = (ndimage.distance_transform_edt(~front, sampling=step)
                 - ndimage.distance_transform_edt(front, sampling=step))
    along_y = _gradient_at_couples(field, step[0], fine, axis=0)
    along_x = _gradient_at_couples(field, step[1], fine, axis=1)
    return np.abs(along_x) >= np.abs(along_y)


def _bilinear_samples(values: np.ndarray, fine: int) -> np.ndarray:
    """``values`` (R, C) interpolated bilinearly at ``fine`` samples a spacing:
    ``((R - 1) fine + 1, (C - 1) fine + 1)``, the couples at every ``fine``-th sample."""
    share = np.arange(fine) / fine
    for axis in (1, 0):
        moved = np.moveaxis(values, axis, -1)
        between = (moved[..., :-1, None] * (1.0 - share)
                   + moved[..., 1:, None] * share).reshape(*moved.shape[:-1], -1)
        values = np.moveaxis(np.concatenate([between, moved[..., -1:]], axis=-1), -1, axis)
    return values


def _gradient_at_couples(field: np.ndarray, step: float, fine: int, axis: int) -> np.ndarray:
    """``field``'s derivative along ``axis`` at every ``fine``-th sample of both axes (the
    couples): central differences over ``step`` [m], one-sided at the borders."""
    moved = np.moveaxis(field, axis, 0)[:, ::fine]
    at = np.arange(0, len(moved), fine)
    ahead, behind = np.minimum(at + 1, len(moved) - 1), np.maximum(at - 1, 0)
    derivative = (moved[ahead] - moved[behind]) / ((ahead - behind) * step)[:, None]
    return np.moveaxis(derivative, 0, axis)


def accumulate_curvature(curvature: np.ndarray, strain_difference: np.ndarray,
                         along_y: np.ndarray, thickness: float,
                         max_curvature: float | None) -> None:
    """Add ``de / t`` to each couple's rest curvature (C, 2) [1/m], in place.

    A line along Y bends the sheet in the x-z plane (``kappa_x``), along X in
    y-z (``kappa_y``). ``max_curvature`` [1/m], when set, bounds each component
    (a material property: how tight a char can curl).
    """
    bend = strain_difference / thickness
    curvature[:, 0] += np.where(along_y, bend, 0.0)
    curvature[:, 1] += np.where(along_y, 0.0, bend)
    if max_curvature is not None:
        np.clip(curvature, -max_curvature, max_curvature, out=curvature)


def rest_lengths(curvature: np.ndarray, span: sparse.spmatrix, planar: np.ndarray,
                 rise: np.ndarray, height: np.ndarray, direction2: np.ndarray) -> np.ndarray:
    """Rest lengths (S,) [m] of the springs of a lattice with rest curvature (C, 2) [1/m].

    Per spring: the curvature along it, ``kappa = kappa_x e_x^2 + kappa_y e_y^2``, its mean
    over the spring's span (``span``, the (S, C) weights of
    :func:`burnsim.shell.lattice.span_weights`). Its in-plane rest length ``planar`` (S,) [m]
    is an arc of the mid-surface, which bent to radius ``1 / kappa`` turns by
    ``theta = planar kappa``; the spring is the chord across it, at height ``height`` (S,)
    [m] above the mid-surface (its midpoint's), so its rest length is

        planar |sin(theta / 2) / (theta / 2)| exp(-height kappa)

    (``1 - height kappa`` to first order: the faces' difference that bends the shell), and
    its rise across the faces ``rise`` (S,) [m] is kept. Without the chord's factor a curl
    tight for the lattice (``theta`` near 1 for a spacing, 2 for a flexion spring) asks
    every spring along it to be the arc's length, longer than the bent lattice can give it,
    and the lattice holds the curl flatter the coarser it is.
    """
    bend = direction2[:, 0] * (span @ curvature[:, 0]) + direction2[:, 1] * (
        span @ curvature[:, 1])
    chord = planar * np.abs(np.sinc(0.5 * planar * bend / np.pi))  # sin(x) / x, x = theta / 2
    scaled = chord * np.exp(-height * bend)
    return np.sqrt(scaled**2 + rise**2)
