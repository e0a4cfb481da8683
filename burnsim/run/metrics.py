"""Observables: pure functions of (model, state), shared by tests, benchmarks and recordings."""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np
from numba import njit

from burnsim.fire import cells
from burnsim.run.model import Model
from burnsim.run.state import State
from burnsim.shell import ffd
from burnsim.shell.burnout import LIVE_SPRING, material_share
from burnsim.shell.forces import spring_strain
from burnsim.shell.geometry import crossings, mesh_edges, mid_triangles, sheet_normals
from burnsim.shell.lattice import LatticeModel
from burnsim.shell.state import LatticeState

Metric = Callable[[Model, State], float]
#: Several metrics that share one computation, by name.
MetricGroup = Callable[[Model, State], dict[str, float]]


def burnt_fraction(model: Model, state: State) -> float:
    """Share of cells burnt [1]."""
    return state.cells.burnt_count / model.grid.size


def burning_fraction(model: Model, state: State) -> float:
    """Share of cells burning [1]."""
    return state.cells.burning.size / model.grid.size


def ignited_fraction(model: Model, state: State) -> float:
    """Share of cells that have caught fire, burning or burnt [1]."""
    return (state.cells.burnt_count + state.cells.burning.size) / model.grid.size


def fringe_length(model: Model, state: State) -> float:
    """Fringe cells times the cell size [m]: the length of the burning edge."""
    return cells.fringe(state.cells, state.front.band, model.kernel.offsets).size * (
        model.grid.spacing)


def front_radius(model: Model, state: State) -> float:
    """Radius [m] of the disk with the ignited area, ``sqrt(A / pi)`` (one point source)."""
    area = (state.cells.burnt_count + state.cells.burning.size) * model.grid.spacing**2
    return math.sqrt(area / math.pi)


#: Strain above which a spring counts as overstretched [1].
OVERSTRETCH = 0.10


def strain_statistics(model: Model, state: State) -> dict[str, float]:
    """All strain metrics from one strain evaluation of ``state.lattice`` [1]."""
    return lattice_strain(model.lattice, state.lattice)


def lattice_strain(lattice: LatticeModel, ls: LatticeState) -> dict[str, float]:
    """Strain metrics of one lattice [1].

    Of the springs, against their rest lengths now (the elastic strain they
    carry; a curl changes the rest lengths, see :mod:`burnsim.shell.deformation`):
    ``strain_max``, ``strain_mean`` and ``strain_p95`` (the largest, mean and 95th
    percentile of the absolute strain, stretched or compressed) and
    ``overstretched`` (share stretched past 10%). Of the sheet
    itself, its mid-surface's edges between neighbouring couples against their
    initial lengths (what the embedded mesh sees, curl and creep included; the
    measure a comparison of models uses): ``sheet_strain_max``,
    ``sheet_strain_mean``, ``sheet_strain_p95``, ``sheet_overstretched``, and
    over the edges in the corner quarters ``corner_strain_max`` and
    ``corner_overstretched``. Springs and edges of burnt material (weight below
    LIVE_SPRING) are left out.
    """
    strain = spring_strain(ls.positions, lattice.springs, ls.rest_length)
    every = strain[ls.spring_weight >= LIVE_SPRING]
    if every.size == 0:
        return dict.fromkeys(STRAIN_METRICS, 0.0)
    size = np.abs(every)
    sheet, live = sheet_strain(lattice, ls)
    corner = sheet[live & lattice.corner_edges]
    sheet = sheet[live]
    return {
        "strain_max": float(size.max()),
        "strain_mean": float(size.mean()),
        "strain_p95": percentile95(size),
        "overstretched": float(np.mean(every > OVERSTRETCH)),
        **_strain_summary("sheet_", sheet),
        "corner_strain_max": _or_zero(np.abs(corner), np.max),
        "corner_overstretched": float(np.mean(corner > OVERSTRETCH)) if corner.size else 0.0,
    }


def live_strain_size(lattice: LatticeModel, ls: LatticeState) -> np.ndarray:
    """|strain| (S,) [1] of the lattice's springs, -1 where burnt through (weight below
    LIVE_SPRING)."""
    strain = np.abs(spring_strain(ls.positions, lattice.springs, ls.rest_length))
    strain[ls.spring_weight < LIVE_SPRING] = -1.0
    return strain


def largest_live_strain(model: Model, state: State) -> float:
    """The largest |strain| [1] of the lattice's live springs, 0 if none: ``strain_max``
    alone, which the run checks after every step against ``lattice.tear_strain``."""
    return max(0.0, float(live_strain_size(model.lattice, state.lattice).max()))


def most_stretched_spring(model: Model, state: State) -> tuple[int, np.ndarray]:
    """The live spring of the lattice with the largest |strain|, and its middle (3,) [m]."""
    lattice, ls = model.lattice, state.lattice
    spring = int(np.argmax(live_strain_size(lattice, ls)))
    return spring, ls.positions[lattice.springs[spring]].mean(axis=0)


def percentile95(values: np.ndarray) -> float:
    """The 95th percentile of ``values`` (N,), N > 0, interpolated linearly between the
    closest ranks as ``np.percentile`` does, found by a partition instead of a sort."""
    position = 0.95 * (values.size - 1)
    below = int(position)
    above = min(below + 1, values.size - 1)
    ranked = np.partition(values, (below, above))
    return float(ranked[below] + (ranked[above] - ranked[below]) * (position - below))


def _strain_summary(prefix: str, strain: np.ndarray) -> dict[str, float]:
    size = np.abs(strain)
    if not size.size:
        return {f"{prefix}{key}": 0.0 for key in ("strain_max", "strain_mean", "strain_p95",
                                                  "overstretched")}
    return {f"{prefix}strain_max": float(size.max()),
            f"{prefix}strain_mean": float(size.mean()),
            f"{prefix}strain_p95": percentile95(size),
            f"{prefix}overstretched": float(np.mean(strain > OVERSTRETCH))}


def sheet_strain(lattice: LatticeModel, ls: LatticeState) -> tuple[np.ndarray, np.ndarray]:
    """Strain (E,) [1] of the mid-surface's edges against their initial lengths, and
    which of them (E,) bool still have material at both ends."""
    layers = ls.positions.reshape(2, -1, 3)
    mid = 0.5 * (layers[0] + layers[1])
    edges = lattice.mid_edges
    length = np.linalg.norm(mid[edges[:, 1]] - mid[edges[:, 0]], axis=1)
    share = material_share(ls.couple_burnt_cells, lattice.couple_cells)[:lattice.couples]
    live = np.minimum(share[edges[:, 0]], share[edges[:, 1]]) >= LIVE_SPRING
    return (length - lattice.mid_edge_length) / lattice.mid_edge_length, live


STRAIN_METRICS = ("strain_max", "strain_mean", "strain_p95", "overstretched",
                  "sheet_strain_max", "sheet_strain_mean", "sheet_strain_p95",
                  "sheet_overstretched", "corner_strain_max", "corner_overstretched")


def kinetic_energy(model: Model, state: State) -> float:
    """Kinetic energy of the lattice ``sum m v^2 / 2`` [J]."""
    ls = state.lattice
    return float(0.5 * np.sum(ls.mass * np.sum(ls.velocities**2, axis=1)))


def normal_displacement(model: Model, centres: np.ndarray) -> np.ndarray:
    """Displacement ``(N, M)`` [m] of cell centres ``(N, M, 3)`` along their rest normals."""
    return np.einsum("...k,...k->...", centres - model.rest_centres, model.rest_normals)


def comparison(model: Model, state: State) -> dict[str, float]:
    """``ours/...`` and ``melek/...``: strain statistics and max out-of-plane of each sheet."""
    lattice = model.lattice
    found = {}
    for name, ls in (("ours", state.lattice), ("melek", state.baseline)):
        centres = ffd.deform(*lattice.centre_weights, ls.positions.reshape(lattice.grid_shape()))
        values = lattice_strain(lattice, ls)
        present = model.grid.unpad(state.cells.state) != cells.BURNT
        moved = np.abs(normal_displacement(model, centres))[present]
        values["max_out_of_plane"] = _or_zero(moved, np.max)
        found.update({f"{name}/{key}": value for key, value in values.items()})
    return found


@njit(cache=True, error_model="numpy")
def _displacement_summary(centres, rest_centres, rest_normals, present):
    farthest, highest, total, count = 0.0, -np.inf, 0.0, 0
    for r in range(centres.shape[0]):
        for c in range(centres.shape[1]):
            if not present[r, c]:
                continue
            moved = ((centres[r, c, 0] - rest_centres[r, c, 0]) * rest_normals[r, c, 0]
                     + (centres[r, c, 1] - rest_centres[r, c, 1]) * rest_normals[r, c, 1]
                     + (centres[r, c, 2] - rest_centres[r, c, 2]) * rest_normals[r, c, 2])
            farthest = max(farthest, abs(moved))
            highest = max(highest, moved)
            total += moved
            count += 1
    if count == 0:
        return 0.0, 0.0, 0.0
    return farthest, highest, total / count


def displacement_statistics(model: Model, state: State) -> dict[str, float]:
    """From one pass over the cells' displacement along their rest normals (cells not
    burnt, :func:`normal_displacement`; 0 once all have burnt) [m]: ``max_out_of_plane``,
    the largest either way; ``lift``, the largest rise of the material still on the sheet
    (how far a curl lifts it); ``mean_height``, the mean. A compiled loop: it runs after
    every step."""
    grid = model.grid
    farthest, highest, mean = _displacement_summary(
        grid.unpad(state.centres), model.rest_centres, model.rest_normals,
        grid.unpad(state.cells.state) != cells.BURNT)
    return {"max_out_of_plane": farthest, "lift": highest, "mean_height": mean}


def _or_zero(values: np.ndarray, reduce: Callable[[np.ndarray], float]) -> float:
    return float(reduce(values)) if values.size else 0.0


def evaluate(model: Model, state: State) -> dict[str, float]:
    """Every metric defined for the scene, by name (groups share their computation)."""
    values = {name: fn(model, state) for name, fn in scene_metrics(model).items()}
    if model.lattice is not None:
        moved = displacement_statistics(model, state)
        if state.baseline is not None:
            del moved["max_out_of_plane"]  # per sheet, in comparison()
        values.update(moved)
    if state.baseline is not None:
        values.update(comparison(model, state))
    elif model.lattice is not None:
        values.update(strain_statistics(model, state))
    return values


def inverted_couples(model: Model, state: State) -> float:
    """Free couples whose faces have swapped sides [1]: the couple's vector from its bottom
    to its top vertex points against the mid-surface normal there (``d/dx x d/dy`` of the
    couples' midpoints, by central differences, one-sided at the edges:
    :func:`burnsim.shell.geometry.sheet_normals`). At rest every
    couple's top lies along the normal; a shell whose faces cross has turned a bend or a
    clamp into a hinge, which a sheet of paper or cloth never does. Pinned couples are held
    as the clamp holds them and are not counted (where a floppy strip leaves its clamp
    straight down, the one-sided normal there turns with the strip, not with the clamp);
    nor are couples with less than LIVE_SPRING of their material left, as in the strain
    statistics (ash has no faces to swap). The sheet ends where its material does: the
    differences take only couples with material (a couple on the rim of a burnt hole has a
    one-sided normal, as on the sheet's edge, not one from the ash beyond it), and a couple
    with no such neighbour along x or along y has no normal and is not counted."""
    lattice, ls = model.lattice, state.lattice
    bottom, top = ls.positions.reshape(lattice.grid_shape())
    mid = 0.5 * (bottom + top)
    free = ~lattice.pinned.reshape(lattice.grid_shape()[:3]).all(axis=0)
    share = material_share(ls.couple_burnt_cells, lattice.couple_cells)[:lattice.couples]
    live = share.reshape(free.shape) >= LIVE_SPRING
    normal, defined = sheet_normals(mid, live)
    counted = free & live & defined
    turned = np.einsum("ijk,ijk->ij", top - bottom, normal) <= 0.0
    return float(np.count_nonzero(turned & counted))


#: A rest curvature within this share of ``max_curvature`` is at it [1] (the clip sets it to
#: the cap exactly; the tolerance is round-off).
CAP_TOLERANCE = 1e-12


def curvature_at_cap(model: Model, state: State) -> float:
    """The share [1] of the curled couples whose rest curvature (eqs. 4-8, accumulated)
    sits at ``lattice.max_curvature`` along x or y: how much of the curl the cap sets
    rather than the heat. A couple is curled where its rest curvature is not zero; 0 where
    none is. Defined where the lattice has a cap."""
    cap = model.lattice.physics.max_curvature
    curvature = np.abs(state.lattice.curvature)
    curled = np.count_nonzero((curvature > 0.0).any(axis=1))
    at_cap = np.count_nonzero((curvature >= cap * (1.0 - CAP_TOLERANCE)).any(axis=1))
    return at_cap / curled if curled else 0.0


def sheet_crossings(model: Model, state: State) -> float:
    """Crossings of the live sheet through itself [1]: edges of the mesh of the lattice's
    mid-surface (the couples' midpoints, two triangles a cell) through a triangle of it that
    shares no couple with the edge (:func:`burnsim.shell.geometry.crossings`), over the
    triangles whose couples all keep at least LIVE_SPRING of their material (char burnt
    through may pass through the sheet, as ash would). A sheet of paper or cloth never
    passes through itself; a pass over every edge and triangle, so it is not among the
    metrics of every step."""
    lattice, ls = model.lattice, state.lattice
    triangles = mid_triangles(lattice.nx, lattice.ny)
    mid = ls.positions.reshape(2, lattice.couples, 3).mean(axis=0)
    share = material_share(ls.couple_burnt_cells, lattice.couple_cells)[:lattice.couples]
    live = triangles[(share[triangles] >= LIVE_SPRING).all(axis=1)]
    return float(len(crossings(mid, live, mesh_edges(live))))


def particle_count(model: Model, state: State) -> float:
    """Live fire particles [1]."""
    return float(np.count_nonzero(state.particles.alive))


def particle_temperature(model: Model, state: State) -> float:
    """Mean temperature of the live particles [K] (ambient when there are none)."""
    pool = state.particles
    return float(pool.temperature[pool.alive].mean()) if pool.alive.any() else (
        model.particles.ambient)


def heat_delivered(model: Model, state: State) -> float:
    """Heat the lattice received in the last step, summed over its vertices (eq. 2)."""
    return float(state.lattice.heat.sum())


def scene_metrics(model: Model) -> dict[str, Metric]:
    """The single-valued metrics defined for this scene, by name (see also :func:`evaluate`)."""
    chosen: dict[str, Metric] = {
        "burnt_fraction": burnt_fraction,
        "burning_fraction": burning_fraction,
        "ignited_fraction": ignited_fraction,
        "fringe_length": fringe_length,
    }
    if model.point_source is not None:
        chosen["front_radius"] = front_radius
    if model.lattice is not None:
        chosen["kinetic_energy"] = kinetic_energy
        chosen["heat_delivered"] = heat_delivered
        chosen["inverted_couples"] = inverted_couples
        if model.lattice.physics.max_curvature is not None:
            chosen["curvature_at_cap"] = curvature_at_cap
    if model.particles is not None:
        chosen["particle_count"] = particle_count
        chosen["particle_temperature"] = particle_temperature
    return chosen
