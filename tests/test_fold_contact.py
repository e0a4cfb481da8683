"""Folds within a cell or two (burnsim.shell.fold_contact): the mid-surface's faces and
edges near each other on the sheet do not pass through each other."""

import numpy as np
import pytest

from burnsim.shell import contact
from burnsim.shell.fold_contact import (
    GAP,
    FoldPairs,
    _between_segments,
    _on_triangle,
    _weights,
    fresh_memory,
    part,
)
from burnsim.shell.geometry import crossings, mesh_edges, mid_triangles


def flat_grid(n, spacing):
    corner = np.stack(np.meshgrid(np.arange(n + 1), np.arange(n + 1)), -1).reshape(-1, 2)
    return np.c_[spacing * corner, np.zeros(len(corner))]


def separation(x, row, face):
    """The vector (3,) between a pair's closest points, and its corners' weights."""
    weight = np.array(_weights(np.ascontiguousarray(x.T), row, face))
    return weight @ x[row], weight


def test_the_closest_points_are_the_elements_nearest_points():
    """Against the nearest of a dense sampling of each triangle and pair of segments."""
    rng = np.random.default_rng(4)
    for _ in range(200):
        corners = rng.normal(size=(4, 3))
        columns = np.ascontiguousarray(corners.T)
        u, v, w = _on_triangle(columns, 0, 1, 2, 3)
        p, a, b, c = corners
        assert min(u, v, w) >= 0.0 and u + v + w == pytest.approx(1.0)
        sample = rng.random((4000, 2))
        sample = sample[sample.sum(axis=1) <= 1.0]
        points = a + np.outer(sample[:, 0], b - a) + np.outer(sample[:, 1], c - a)
        assert np.linalg.norm(p - (u * a + v * b + w * c)) <= (
            np.linalg.norm(points - p, axis=1).min() + 1e-12)
        s, t = _between_segments(columns, 0, 1, 2, 3)
        grid = np.linspace(0.0, 1.0, 201)[:, None]
        first, second = p + grid * (a - p), b + grid * (c - b)
        nearest = np.linalg.norm(first[:, None] - second[None], axis=2).min()
        assert np.linalg.norm(p + s * (a - p) - b - t * (c - b)) <= nearest + 1e-12


def test_the_pairs_are_the_near_elements_sharing_no_couple_and_clear_of_the_gap_at_rest():
    """On a flat 4 x 4 lattice: every element pair near at rest (corners closer than the
    point contact's ``REST_APART d``) and sharing no couple is there, once; none shares a
    couple; the nearest lie 1/sqrt(2) spacing apart, ten times the gap's 0.1."""
    spacing, distance = 0.02, 0.015
    rest = flat_grid(4, spacing)
    triangles = mid_triangles(4, 4)
    edges = mesh_edges(triangles)
    pairs = FoldPairs.build(triangles, rest, distance, spacing)
    near = np.linalg.norm(rest[:, None] - rest[None], axis=2) < contact.REST_APART * distance
    faces = {(p, *t) for p in range(len(rest)) for t in map(tuple, triangles)
             if p not in t and near[p, list(t)].any()}
    couples = {(*e, *f) for e in map(tuple, edges) for f in map(tuple, edges)
               if e[0] < f[0] and not set(e) & set(f) and near[np.ix_(e, f)].any()}
    assert set(map(tuple, pairs.faces)) == faces and len(pairs.faces) == len(faces)
    assert set(map(tuple, pairs.edges)) == couples and len(pairs.edges) == len(couples)
    nearest = min(np.linalg.norm(separation(rest, row, face)[0])
                  for rows, face in ((pairs.faces, True), (pairs.edges, False)) for row in rows)
    assert nearest == pytest.approx(spacing / np.sqrt(2))
    assert pairs.gap == pytest.approx(GAP * spacing)


@pytest.mark.parametrize("face", [True, False])
@pytest.mark.parametrize("restitution", [0.0, 1.0])
def test_a_pair_within_the_gap_parts_with_its_momentum_kept(face, restitution):
    """A couple closing on a triangle, an edge on an edge, inside the gap: after the pass
    the pair parts at least as fast as the contact asks, the momentum is what it was, and
    elastic, so is the kinetic energy."""
    rng = np.random.default_rng(7 if face else 8)
    gap, rate = 0.01, 30.0
    for _ in range(50):
        x = rng.normal(scale=0.01, size=(4, 3))
        row = np.arange(4)
        between, _ = separation(x, row, face)
        # along the line between the closest points, which stay the closest
        shift = (1.0 - 0.6 * gap / np.linalg.norm(between)) * between
        if face:
            x[0] -= shift
        else:
            x[:2] += shift
        between, weight = separation(x, row, face)
        length = np.linalg.norm(between)
        assert length < gap
        normal = between / length
        mass = rng.uniform(1e-3, 3e-3, 4)
        v = rng.normal(size=(4, 3))
        v[: 1 if face else 2] -= 5.0 * normal * (1.0 if face else -1.0)
        closing = normal @ (weight @ v)  # the speed apart: negative, closing
        assert closing < 0.0
        momentum, energy = mass @ v, 0.5 * mass @ np.sum(v**2, axis=1)
        velocity = np.ascontiguousarray(v.T)
        part(np.ascontiguousarray(x.T), velocity, np.zeros((3, 4)), 1.0 / mass, row[None],
             face, gap, restitution, rate, fresh_memory(1), 0.0, np.zeros(1, np.int64))
        v = velocity.T
        parting = normal @ (weight @ v)
        assert parting == pytest.approx(max((gap - length) * rate, -restitution * closing))
        assert mass @ v == pytest.approx(momentum, abs=1e-15)
        if restitution == 1.0 and -closing > (gap - length) * rate:
            assert 0.5 * mass @ np.sum(v**2, axis=1) == pytest.approx(energy, rel=1e-12)


@pytest.mark.parametrize("how", ["thrown", "pushed"])
@pytest.mark.parametrize("face", [True, False])
def test_a_couple_thrown_through_a_triangle_and_an_edge_across_an_edge_stop_at_the_gap(face,
                                                                                      how):
    """Through the midsurface substeps with no springs, in calls of ten substeps (as rounds
    are): a couple flies at 3 m/s through a triangle of three others, or an edge across
    another edge, momentum kept; or, from rest, a force accelerates it at 900 m/s^2 onto
    the held other (a pair at rest with no speed apart is due again as its acceleration
    could close it, not never). Without the pair they pass through each other; with it
    they stop, no closer than half the gap."""
    from burnsim.shell.midsurface import NO_WIND
    from burnsim.shell.midsurface_kernel import MidSurfaceStencil, midsurface_substeps

    gap, h, substeps, every = 0.002, 1e-4, 200, 10
    if face:
        x = np.array([[0.003, 0.003, 0.02], [0.0, 0.0, 0.0], [0.01, 0.0, 0.0], [0.0, 0.01, 0.0]])
    else:
        x = np.array([[-0.01, 0.0, 0.02], [0.01, 0.0, 0.02], [0.0, -0.01, 0.0], [0.0, 0.01, 0.0]])
    start = x.copy()
    row = np.arange(4)[None]
    moving = slice(0, 1 if face else 2)
    none = np.zeros((0, 2), np.int64)
    stencil = MidSurfaceStencil.build(none, np.zeros((0, 3), np.int64),
                                      np.zeros((0, 4), np.int64), couples=4, columns=4)
    layout = stencil.lay_out(np.zeros((0, 3), np.int64), np.zeros(0), np.zeros(0),
                             np.zeros(0, bool), np.zeros(0), np.zeros(0), np.zeros((0, 3)))
    mass = np.array([1.5e-3, 1.5e-3, 1e-3, 1e-3])  # the first edge's ends alike: it stays level
    external, inverse = np.zeros((4, 3)), 1.0 / mass
    if how == "pushed":
        external[moving, 2] = -900.0 * mass[moving]
        inverse[moving.stop:] = 0.0
    closest, last = {}, {}
    for folded in (False, True):
        x = start.copy()
        v = np.zeros((4, 3))
        if how == "thrown":
            v[moving, 2] = -3.0
        faces = row if face and folded else np.zeros((0, 4), np.int64)
        edges = row if folded and not face else np.zeros((0, 4), np.int64)
        memory = fresh_memory(len(faces) + len(edges))
        distances = []
        for done in range(0, substeps, every):
            midsurface_substeps(x, v, external, inverse, np.ones(4), NO_WIND, layout,
                                none, 0.0, 0.0, 1.0 / (h * substeps), faces, edges, gap,
                                memory, -np.inf, 0.0, 0.0, h, every, done * h)
            # the couple above the triangle, the edge below the first: the side each began
            distances.append((1.0 if face else -1.0) * separation(x, row[0], face)[0][2])
        closest[folded], last[folded] = min(distances), distances[-1]
        if how == "thrown":
            assert (mass @ v)[2] == pytest.approx(-3.0 * mass[moving].sum())
    assert last[False] < 0.0          # passed through
    assert 0.5 * gap < closest[True] < gap


def test_the_curtain_flapping_in_a_20_m_s_wind_folds_no_cell_through_its_neighbour():
    """The curtain's free edge in a 20 m/s wind (seed 2) flaps at 10 m/s and, held by the
    couples' point contact alone, folded a cell over its neighbour and through it at 0.8 s
    (edge (0,3)-(1,4) through triangle (1,3),(2,3),(2,4)): with the mesh's near faces and
    edges kept apart it does not, at any step to 1.2 s."""
    from burnsim.config.files import load_experiment
    from burnsim.run.metrics import sheet_crossings
    from burnsim.run.model import build_model, lattice_solver
    from burnsim.run.state import initial_state
    from burnsim.run.step import step

    config = load_experiment("curtain", ["sheet.cells=32", "seed=2",
                                         "environment.wind.velocity=[0.0, 0.0, 20.0]"],
                             steps=36)
    rng = np.random.default_rng(config.seed)  # as burnsim.simulate draws it
    model = build_model(config, rng)
    state, solver = initial_state(model, rng), lattice_solver(model)
    for _ in range(config.total_steps):
        step(model, state, solver)
        assert sheet_crossings(model, state) == 0, f"crossed at {state.time:.2f} s"
    lattice = model.lattice
    mid = state.lattice.positions.reshape(2, lattice.couples, 3).mean(axis=0)
    triangles = mid_triangles(lattice.nx, lattice.ny)
    assert len(crossings(mid, triangles, mesh_edges(triangles))) == 0
