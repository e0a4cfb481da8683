"""The lattice's dynamics on its mid-surface: a discrete shell stepped in small steps.

The two faces of the lattice are ``t`` apart, with ``t`` (a millimetre or less) far below
the spacing (two centimetres): springs that short, and between springs that barely tilt, hold the
couples normal to the sheet only weakly, and stepping both faces costs the stiffness of
the stiffest spring. Here the couples' midpoints ``X`` (C, 3) [m] carry the dynamics, and
the faces follow as ``X -+ t n / 2`` (``n`` the mid-surface's unit normal), so the FFD,
the heat, the metrics and the recording see the same two-face lattice, no couple can
turn over, and ``t`` no longer sets a stiffness.

Energies, with ``B`` [N m] the bending and ``S`` [N/m] the stretch stiffness of the sheet,
``ax, ay`` [m] the spacing:

- **Bending** along each line of couples, per triple ``(a, b, c)`` along x (and alike
  along y): ``k_b |x_a - 2 x_b + x_c - ax^2 kappa_b n_b|^2 / 2`` with
  ``k_b = B ay / ax^3``: the second difference is ``ax^2`` times the curvature vector, so
  the triple stores ``B kappa^2 / 2`` over its couple's ``ax ay`` of sheet, and its target
  is the rest curvature ``kappa_b`` (eqs. 4-8's, accumulated from D) toward the normal
  (taken at the step's start). **Twist** per lattice cell: ``k_t |x_00 - x_10 - x_01 +
  x_11|^2 / 2``, ``k_t = 2 B / (ax ay)``: the plate's ``B kappa_xy^2`` (Poisson's ratio
  0). Both are quadratic in ``X`` with a constant operator.
- **Stretch** of the mid-surface's structural and shear springs, ``k (l - l0)^2 / 2``, with
  ``k`` sharing ``S`` between them in the material's proportions (a square of structural
  springs ``k_s`` and diagonals ``k_d`` stretches at ``S = k_s + k_d``), each a spring's
  share of sheet as the faces' springs are (half along the border); ``l0`` is the mean of
  the two faces' springs between the same couples (the mid-surface's chord in the curled
  rest shape).

Each step is ``n`` substeps ``h`` of velocity Verlet (symplectic: it neither pumps nor
damps a swing), with the air's damping implicit at each half kick (``v / (1 + h c /
m)``) and the wind taken at each substep's shape and velocity. Before each drift the
couples that may touch get the speed apart that opens them to ``d`` within a step, and
after it the couples are kept above the ground (inelastic: no bounce). The substep keeps
``h omega < 2 fraction``, ``omega`` a bound of the forces' highest frequency at the step's
start that holds at every state (:func:`burnsim.shell.frequency.frequency_bound`: the
bending operator is constant, a spring's Hessian block is bounded by its absolute value, a
slack one's by ``k``), and the wind's drag rate.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from burnsim.shell.lattice import FLEXION, SHEAR, STRUCTURAL, LatticeModel, area_share
from burnsim.shell.midsurface_kernel import MidSurfaceStencil, stencil_forces


@dataclass(frozen=True)
class MidSurface:
    """The mid-surface's springs, bending triples and twist cells (built once).

    Attributes:
        springs: (E, 2) int64 couple pairs: structural and shear springs of the sheet.
        bottom_spring, top_spring: (E,) int64, the lattice's face springs between the same
            couples (their weights and rest lengths give this spring's).
        stiffness: (E,) float64 [N/m].
        triples: (T, 3) int64 couples ``(a, b, c)`` in a line along x or y; an index ``C +
            g`` is the fixed anchor ``g``.
        triple_axis: (T,) int64, 0 along x, 1 along y (which rest curvature is its target).
        triple_spring: (T,) int64, the lattice's bottom flexion spring from ``a`` to ``c``
            (its weight is the triple's; an anchored triple's, the structural spring from
            ``b`` to ``c``).
        triple_stiffness: (T,) float64 [N/m] ``k_b``, a half along the border.
        spacing2: (T,) float64 [m^2], the triple's spacing squared.
        cells: (Q, 4) int64 couples ``(i, j), (i + 1, j), (i, j + 1), (i + 1, j + 1)``.
        cell_springs: (Q, 2) int64, the lattice's bottom shear springs across each cell.
        twist_stiffness: float [N/m] ``k_t``.
        anchors: (G, 3) float64 [m] fixed points: where a held stretch of the border has
            each couple's mirror across the border (the rest position of its inward
            neighbour reflected), so the triple through them clamps the sheet's slope there
            as a held edge does (a held row of couples alone would be a hinge); a couple
            held alone (a corner) pivots. The held couple's curvature is then the pull of
            its neighbour from rest, where a mirror that moved with the neighbour would
            double it (the clamped beam's ``w_-1 = w_1``): its triple takes four times its
            share's stiffness for the same energy.
    """

    springs: np.ndarray
    bottom_spring: np.ndarray
    top_spring: np.ndarray
    stiffness: np.ndarray
    triples: np.ndarray
    triple_axis: np.ndarray
    triple_spring: np.ndarray
    triple_stiffness: np.ndarray
    spacing2: np.ndarray
    cells: np.ndarray
    cell_springs: np.ndarray
    twist_stiffness: float
    anchors: np.ndarray
    stencil: MidSurfaceStencil

    def layout(self, stiffness: np.ndarray, rest: np.ndarray, slack: np.ndarray,
               triple_stiffness: np.ndarray, twist_stiffness: np.ndarray,
               targets: np.ndarray) -> tuple:
        """The forces' arrays, as weighted now, in the compiled substeps' slots
        (:meth:`MidSurfaceStencil.lay_out`)."""
        return self.stencil.lay_out(self.triples, stiffness, rest, slack, triple_stiffness,
                                    twist_stiffness, targets)


def build_midsurface(lattice: LatticeModel, bending: float, stretch: float,
                     shear_share: float) -> MidSurface:
    """The mid-surface of ``lattice`` for a sheet of bending stiffness ``bending`` [N m] and
    stretch stiffness ``stretch`` [N/m], ``shear_share`` [1] of it in the shear springs."""
    couples = lattice.couples
    nx, ny = lattice.nx, lattice.ny
    ax, ay = lattice.spacing
    springs, kind = lattice.springs, lattice.kind
    bottom = (springs < couples).all(axis=1)
    top = (springs >= couples).all(axis=1)
    key = {(int(a), int(b)): s for s, (a, b) in enumerate(springs % couples)
           if top[s]}

    def top_of(indices: np.ndarray) -> np.ndarray:
        return np.array([key[(int(a), int(b))] for a, b in springs[indices]], np.int64)

    planar = np.flatnonzero(bottom & ((kind == STRUCTURAL) | (kind == SHEAR)))
    share = area_share(springs[planar], nx, ny)
    per_kind = np.where(kind[planar] == SHEAR, stretch * shear_share,
                        stretch * (1.0 - shear_share))
    flexion = np.flatnonzero(bottom & (kind == FLEXION))
    ends = springs[flexion]
    middle = (ends[:, 0] + ends[:, 1]) // 2
    along_y = (ends[:, 1] - ends[:, 0]) == 2 * (nx + 1)
    i, j = middle % (nx + 1), middle // (nx + 1)
    on_border = np.where(along_y, (i == 0) | (i == nx), (j == 0) | (j == ny))
    along, across = np.where(along_y, ay, ax), np.where(along_y, ax, ay)
    triple_stiffness = bending * across / along**3 * np.where(on_border, 0.5, 1.0)
    triples = np.stack([ends[:, 0], middle, ends[:, 1]], axis=1).astype(np.int64)
    grid = np.arange(couples).reshape(ny + 1, nx + 1)
    held = lattice.pinned.reshape(2, couples).any(axis=0)
    rest = lattice.rest.reshape(2, couples, 3).mean(axis=0)
    structural = {(int(a), int(b)): s for s, (a, b) in enumerate(springs)
                  if bottom[s] and kind[s] == STRUCTURAL}
    clamps = []  # (held couple, inward neighbour, axis, spacing along, across, share)
    for border, inward, axis, spacing, width in (
            (grid[:, 0], grid[:, 1], 0, ax, ay), (grid[:, -1], grid[:, -2], 0, ax, ay),
            (grid[0, :], grid[1, :], 1, ay, ax), (grid[-1, :], grid[-2, :], 1, ay, ax)):
        ends_too = np.r_[True, np.zeros(len(border) - 2, bool), True]
        # a held stretch of the border clamps; a couple held alone (a corner's clip) pivots
        beside = np.zeros(len(border), bool)
        beside[1:] |= held[border[:-1]]
        beside[:-1] |= held[border[1:]]
        clamped = held[border] & beside
        for b, c, end in zip(border[clamped], inward[clamped], ends_too[clamped],
                             strict=True):
            clamps.append((b, c, axis, spacing, width, 0.25 if end else 0.5))
    anchors = np.array([2.0 * rest[b] - rest[c] for b, c, *_ in clamps]).reshape(-1, 3)
    if clamps:
        clamp_b = np.array([b for b, *_ in clamps], np.int64)
        clamp_c = np.array([c for _, c, *_ in clamps], np.int64)
        triples = np.concatenate([triples, np.stack(
            [couples + np.arange(len(clamps)), clamp_b, clamp_c], axis=1)])
        along_y = np.r_[along_y, [axis == 1 for _, _, axis, *_ in clamps]]
        flexion = np.r_[flexion, [structural[(min(b, c), max(b, c))] for b, c, *_ in clamps]]
        triple_stiffness = np.r_[triple_stiffness, [
            4.0 * bending * width / spacing**3 * share
            for *_, spacing, width, share in clamps]]
        along = np.r_[along, [spacing for *_, spacing, _, _ in clamps]]
    cells = np.stack([grid[:-1, :-1].ravel(), grid[:-1, 1:].ravel(), grid[1:, :-1].ravel(),
                      grid[1:, 1:].ravel()], axis=1)
    shear = {(int(a), int(b)): s for s, (a, b) in enumerate(springs)
             if bottom[s] and kind[s] == SHEAR}
    cell_springs = np.array([[shear[(int(c[0]), int(c[3]))],
                              shear.get((int(c[1]), int(c[2])), shear.get((int(c[2]),
                                                                          int(c[1]))))]
                             for c in cells], np.int64).reshape(-1, 2)
    mid_springs = springs[planar].astype(np.int64)
    return MidSurface(
        springs=mid_springs, bottom_spring=planar.astype(np.int64),
        top_spring=top_of(planar), stiffness=per_kind * share,
        triples=triples, triple_axis=along_y.astype(np.int64),
        triple_spring=flexion.astype(np.int64),
        triple_stiffness=triple_stiffness, spacing2=along**2,
        cells=cells.astype(np.int64), cell_springs=cell_springs,
        twist_stiffness=2.0 * bending / (ax * ay), anchors=anchors,
        stencil=MidSurfaceStencil.build(mid_springs, triples, cells.astype(np.int64),
                                        couples, nx + 1))


def bending_energy(x: np.ndarray, mid: MidSurface, triple_stiffness: np.ndarray,
                   twist_stiffness: np.ndarray, targets: np.ndarray) -> float:
    """The bending and twist energy [J] at mid-surface positions ``x`` (C, 3) [m], with the
    triples' target second differences ``targets`` (T, 3) [m]."""
    a, b, c = mid.triples.T
    second = x[a] - 2.0 * x[b] + x[c] - targets
    q = mid.cells.T
    mixed = x[q[0]] - x[q[1]] - x[q[2]] + x[q[3]]
    return float(0.5 * np.sum(triple_stiffness * np.sum(second**2, axis=1))
                 + 0.5 * np.sum(twist_stiffness * np.sum(mixed**2, axis=1)))


#: The wind of a sheet without one (:func:`wind_arrays`).
NO_WIND = (0, 0, np.zeros(0), np.zeros(0), np.zeros(3), 0.0)


def wind_arrays(lattice: LatticeModel, inverse_mass: np.ndarray, wind: np.ndarray | None,
                pressure: float) -> tuple:
    """What the substeps need of the wind: the lattice's columns and rows of couples, their
    areas (C,) [m^2], the inverse masses (C + G,) [1/kg], the step's wind (3,) [m/s] and
    its pressure per squared speed ``rho C_d / 2`` [kg/m^3]; :data:`NO_WIND` without one."""
    if wind is None or pressure == 0.0:
        return NO_WIND
    return (lattice.nx + 1, lattice.ny + 1, lattice.couple_area, inverse_mass,
            np.asarray(wind, np.float64), float(pressure))


def wind_rate(lattice: LatticeModel, wind: np.ndarray, velocity: np.ndarray,
              inverse_mass: np.ndarray) -> float:
    """The fastest the wind's drag pulls a couple toward the wind's velocity [1/s]: its
    derivative ``2 k A (|w| + |v|) / m`` at the largest relative speed a couple moving at
    ``velocity`` (C, 3) [m/s] meets, a bound the substeps keep as they keep the forces'
    frequency (a light char follows the wind within a fraction of a millisecond)."""
    couples = lattice.couples
    speed = np.linalg.norm(wind) + np.linalg.norm(velocity, axis=1)
    return float((2.0 * lattice.physics.wind_pressure * lattice.couple_area * speed
                  * inverse_mass[:couples]).max())


def shell_forces(x: np.ndarray, mid: MidSurface, rest: np.ndarray, stiffness: np.ndarray,
                 slack: np.ndarray, triple_stiffness: np.ndarray,
                 twist_stiffness: np.ndarray, targets: np.ndarray) -> np.ndarray:
    """The bending, twist and stretch forces (C + G, 3) [N] at positions ``x`` (C + G, 3)
    [m] (the couples, then the anchors), minus the gradient of :func:`bending_energy` and
    the springs' ``k (l - l0)^2 / 2`` (for a ``slack`` spring, only where it is stretched)."""
    position = np.ascontiguousarray(x.T)
    force = np.zeros_like(position)
    stencil_forces(position, position, np.zeros_like(position), NO_WIND,
                   mid.layout(stiffness, rest, slack, triple_stiffness, twist_stiffness,
                              targets), force, np.empty_like(position))
    return np.ascontiguousarray(force.T)
