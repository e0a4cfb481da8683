"""Burnt cells take their mass and their springs with them, gradually (docs/design.md §1).

Each couple keeps count of its cells (weighted) that caught fire and that burnt
out. Its material share ``r = 1 - burnt / cells`` sets targets: vertex mass
``m0 (residual + (1 - residual) r)`` and spring weight the least ``r`` along the spring
(a spring of burnt material fades out, and so does one that spans a burnt couple).
Masses and weights move toward their targets over ``weakening_time`` (first-order lag),
never in a jump.
"""

from __future__ import annotations

import numpy as np
from scipy import sparse

#: A spring with less material left than this share [1] is burnt through: the stretch limit no
#: longer holds it, and strain statistics leave it out.
LIVE_SPRING = 0.5


def count_in_couples(counts: np.ndarray, cell_couples: np.ndarray,
                     cell_couple_weights: np.ndarray, cells: np.ndarray) -> None:
    """Add the padded ``cells`` (K,) to the per-couple ``counts`` (C,) in place.

    Each cell counts for its four couples with its bilinear weights
    (``cell_couples``, ``cell_couple_weights``: (P, 4)).
    """
    if cells.size:
        counts += np.bincount(cell_couples[cells].ravel(),
                              weights=cell_couple_weights[cells].ravel(), minlength=counts.size)


def material_share(couple_burnt_cells: np.ndarray, couple_cells: np.ndarray) -> np.ndarray:
    """Share of each couple's material left, per vertex (2 C,) [1]."""
    share = 1.0 - couple_burnt_cells / np.maximum(couple_cells, 1.0)
    return np.tile(share, 2)


def ramp(value: np.ndarray, target: np.ndarray, dt: float, time_constant: float) -> None:
    """Move ``value`` toward ``target`` by ``1 - exp(-dt / time_constant)`` of the gap, in place."""
    value += (target - value) * (1.0 - np.exp(-dt / time_constant))


def target_mass(base_mass: np.ndarray, share: np.ndarray, residual: float) -> np.ndarray:
    """Vertex masses (V,) [kg] once the burnt material is gone."""
    return base_mass * (residual + (1.0 - residual) * share)


def target_weight(share: np.ndarray, span: sparse.csr_matrix) -> np.ndarray:
    """Spring weights (S,) in [0, 1]: the least material left along each spring, over the
    couples it spans (``span``, the (S, C) weights of
    :func:`burnsim.shell.lattice.span_weights`: a flexion spring's ends and the couple it
    passes over, a shear spring's whole cell), from each couple's share ``share`` (C,)."""
    along = share[span.indices]
    return np.minimum.reduceat(along, span.indptr[:-1])
