"""The lattice as a shell: bending stiffness (cantilever), and the curl of a uniformly heated
strip, which must not depend on dt or the lattice size, and must stay when the heat stops."""

import numpy as np
import pytest

from burnsim.run.cases import lattice_config, lattice_scene, run_lattice
from burnsim.shell import deformation, forces
from burnsim.shell.lattice import bending_stiffness
from burnsim.shell.solvers import make_solver
from burnsim.shell.step import outer_forces, step_lattice

SIDE, THICKNESS, AREAL_MASS = 0.3, 0.02, 0.08  # m, m, kg/m^2 (80 g/m^2 paper)


def tip_droop(k: float, n: int = 16) -> float:
    mass = AREAL_MASS * SIDE**2
    config = lattice_config(mass=mass, damping=5 * mass, k=(k, k, k), n=n, scheme="implicit",
                            gravity=(0, 0, -9.81), pins=["left"], thickness=THICKNESS)
    x, v, dyn, _ = run_lattice(config, 3.0)
    assert 0.5 * np.sum(dyn.mass * np.sum(v**2, axis=1)) < 1e-12  # at rest: a static droop
    mid = x.reshape(2, n + 1, n + 1, 3).mean(axis=0)
    return -float(mid[:, -1, 2].mean())


def test_cantilever_droops_as_the_bending_stiffness_says():
    """Clamped along one edge under its weight: tip droop ``q l^4 / (8 B)`` (small droop),
    approached at first order in the spacing (the clamp and the free edge are a cell wide:
    20% over on 16^2, half that on 32^2)."""
    droops = {}
    for k in (50.0, 500.0):
        expected = AREAL_MASS * 9.81 * SIDE**4 / (8 * bending_stiffness(k, k, k, THICKNESS))
        coarse, fine = (tip_droop(k, n) / expected - 1.0 for n in (16, 32))
        assert 0.0 < fine < 0.6 * coarse < 0.15
        droops[k] = (1.0 + fine) * expected
    assert droops[500.0] <= 0.5 * droops[50.0]  # ten times stiffer: at most half the droop


def test_rest_lengths_follow_the_curvature():
    """Rest curvature 5 /m along x: every spring's rest length is its length in the sheet
    rolled onto a cylinder of radius 1/5 m, the top face inside (to second order in the
    thickness times the curvature: 0.05 here)."""
    model, state, _ = lattice_scene(lattice_config(n=4, thickness=THICKNESS))
    lattice = model.lattice
    curvature = np.zeros((lattice.couples, 2))
    curvature[:, 0] = 5.0  # bent in the x-z plane, toward the top face
    rest = deformation.rest_lengths(curvature, lattice.spring_span, lattice.spring_planar,
                                    lattice.spring_rise, lattice.spring_height,
                                    lattice.spring_direction2)
    radius, (x, y, z) = 1.0 / 5.0, lattice.rest.T
    angle = (x - 0.5 * SIDE) / radius
    rolled = np.stack([(radius - z) * np.sin(angle), y, radius - (radius - z) * np.cos(angle)],
                      axis=1)
    exact = np.linalg.norm(rolled[lattice.springs[:, 1]] - rolled[lattice.springs[:, 0]],
                           axis=1)
    np.testing.assert_allclose(rest, exact, rtol=3e-3)
    # the flexion springs along x (15 cm, 0.75 rad of the roll) are chords: 2.3% shorter
    # than the arc their face spans, which a sheet this curled cannot give them
    delta = lattice.rest[lattice.springs[:, 1]] - lattice.rest[lattice.springs[:, 0]]
    flexion = np.isclose(np.abs(delta[:, 0]), SIDE / 2) & (np.abs(delta[:, 2]) < 1e-12)
    arc = lattice.rest_length * np.exp(-5.0 * lattice.spring_height)
    assert (rest[flexion] < 0.98 * arc[flexion]).all()


def circle_curvature(points: np.ndarray) -> float:
    """Curvature [1/m] of the least-squares circle through (K, 2) points."""
    design = np.c_[points, np.ones(len(points))]
    d, e, f = np.linalg.lstsq(design, -(points**2).sum(axis=1), rcond=None)[0]
    return 1.0 / np.sqrt(d * d / 4 + e * e / 4 - f)


def heated_strip(n: int, dt: float, alpha: float = 0.05, heat_rate: float = 1.0,
                 heating: float = 1.0, holding: float = 1.0):
    """A free sheet whose top face receives ``heat_rate`` per second more than its bottom
    for ``heating`` seconds, then nothing for ``holding`` seconds (no gravity, no fire).
    Returns the curvature of every row of couples (x-z plane) and of every column."""
    mass = AREAL_MASS * SIDE**2
    config = lattice_config(mass=mass, damping=5 * mass, k=(50, 50, 50), n=n, dt=dt,
                            scheme="implicit", thickness=THICKNESS, alpha=alpha)
    model, state, _ = lattice_scene(config)
    lattice, ls = model.lattice, state.lattice
    solver = make_solver(lattice)
    heated = int(round(heating / dt))
    for k in range(heated + int(round(holding / dt))):
        ls.heat = np.zeros(len(ls.positions))
        if k < heated:
            ls.heat[lattice.couples:] = heat_rate * dt
        step_lattice(lattice, ls, solver, k * dt, dt)
    mid = ls.positions.reshape(2, n + 1, n + 1, 3).mean(axis=0)
    rows = np.array([circle_curvature(mid[j][:, [0, 2]]) for j in range(n + 1)])
    return rows, mid


@pytest.mark.parametrize("dt", [1 / 15, 1 / 30, 1 / 60])
def test_uniform_heat_difference_gives_uniform_curvature_at_any_dt(dt):
    rows, mid = heated_strip(8, dt)
    expected = 0.05 * 1.0 * 1.0 / THICKNESS  # alpha dT / t, with dT the heat received
    assert rows == pytest.approx(expected, rel=0.05)
    assert rows.std() < 0.01 * expected  # uniform
    assert (mid[:, [0, -1], 2] > mid[:, [4], 2]).all()  # the edges rise toward the hot top
    # No bend across: each column of couples stays straight (to 1% of the bend along).
    assert np.ptp(mid[:, :, 2], axis=0).max() < 0.01 * np.ptp(mid[:, :, 2])


@pytest.mark.parametrize("n", [16, 32])
def test_curvature_does_not_depend_on_the_lattice(n):
    coarse, _ = heated_strip(8, 1 / 30)
    fine, _ = heated_strip(n, 1 / 30)
    assert fine.mean() == pytest.approx(coarse.mean(), rel=0.1)


def curled_sheet(n: int, curvature: float) -> np.ndarray:
    """A free sheet (no gravity) given the rest curvature ``curvature`` [1/m] along x at
    every couple, settled: the curvature of each row of couples (x-z plane)."""
    mass = AREAL_MASS * SIDE**2
    config = lattice_config(mass=mass, damping=5 * mass, k=(50, 50, 50), n=n,
                            scheme="implicit", thickness=0.002)
    model, state, _ = lattice_scene(config)
    lattice, ls = model.lattice, state.lattice
    solver = make_solver(lattice)
    ls.curvature[:, 0] = curvature
    ls.rest_length = deformation.rest_lengths(ls.curvature, lattice.spring_span,
                                              lattice.spring_planar, lattice.spring_rise,
                                              lattice.spring_height, lattice.spring_direction2)
    for k in range(90):  # no heat: the rest shape stays as set
        step_lattice(lattice, ls, solver, k * config.dt, config.dt)
    mid = ls.positions.reshape(2, n + 1, n + 1, 3).mean(axis=0)
    return np.array([circle_curvature(mid[j][:, [0, 2]]) for j in range(n + 1)])


@pytest.mark.slow
@pytest.mark.parametrize("n", [16, 32])
def test_a_curl_tight_for_the_lattice_is_reached_on_it(n):
    """15 /m over 0.3 m is a 4.5 rad roll; on 16^2 a flexion spring spans 0.56 rad of it.
    The springs' rest lengths are the chords of the curled shape, so the sheet reaches the
    curvature it is given on a coarse lattice as on a fine one (with arcs for rest lengths,
    longer than the bent lattice can give them, 16^2 held the roll 17% flatter, 12.5 /m,
    and 32^2 1.4%)."""
    rows = curled_sheet(n, 15.0)
    assert rows == pytest.approx(15.0, rel=0.02)


def test_curvature_is_proportional_to_alpha_and_stays_when_the_heat_stops():
    full, _ = heated_strip(8, 1 / 30, alpha=0.05, holding=0.5)
    quarter, _ = heated_strip(8, 1 / 30, alpha=0.0125, holding=0.5)
    held, _ = heated_strip(8, 1 / 30, alpha=0.05, holding=3.0)
    assert quarter.mean() == pytest.approx(0.25 * full.mean(), rel=0.02)
    assert held.mean() == pytest.approx(full.mean(), rel=0.01)  # the curl is shape: it stays


@pytest.mark.parametrize("dt", [1 / 15, 1 / 60])
def test_heated_sheet_on_a_table_lifts_its_edges_the_same_at_any_dt(dt):
    """Curvature kappa over a sheet resting on its middle line lifts the edges by about
    kappa L^2 / 8, whatever the step (contact is part of the implicit solve)."""
    def lift(step):
        mass = 0.05 * SIDE**2  # 50 g/m^2
        config = lattice_config(mass=mass, damping=3.8 * mass, k=(50, 50, 50), n=8, dt=step,
                                scheme="implicit", thickness=THICKNESS, alpha=0.01,
                                gravity=(0, 0, -9.81))
        config.environment.ground = -THICKNESS / 2
        model, state, _ = lattice_scene(config)
        lattice, ls = model.lattice, state.lattice
        solver = make_solver(lattice)
        for k in range(int(round(3.0 / step))):
            ls.heat = np.zeros(len(ls.positions))
            if k * step < 2.0:
                ls.heat[lattice.couples:] = step
            step_lattice(lattice, ls, solver, k * step, step)
        return ls.positions[:, 2].max() - THICKNESS / 2

    curvature = 0.01 * 2.0 / THICKNESS
    reference = lift(1 / 30)
    assert reference == pytest.approx(curvature * SIDE**2 / 8, rel=0.1)
    assert lift(dt) == pytest.approx(reference, rel=0.02)


def test_inverted_couples_counts_faces_that_swapped_sides_and_nothing_else():
    """At rest none; a sheet bent into a half cylinder (faces still on their sides) none; the
    same sheet turned upside down none; one couple whose top and bottom vertices swap: 1,
    but not once it has burnt, and a swapped couple in a clamp is not counted."""
    from burnsim.run.metrics import inverted_couples

    model, state, _ = lattice_scene(lattice_config(n=8))
    assert inverted_couples(model, state) == 0
    bottom, top = state.lattice.positions.reshape(model.lattice.grid_shape()).copy()
    half = 0.5 * (top[..., 2] - bottom[..., 2])
    radius = SIDE / np.pi  # the sheet's width rolled into a trough, half a cylinder about
    angle = bottom[..., 0] / radius - np.pi / 2  # a line along y above it: the top face
    centre = np.stack([radius * np.sin(angle), bottom[..., 1], -radius * np.cos(angle)], -1)
    inward = -centre * np.array([1.0, 0.0, 1.0]) / radius  # inside, toward the axis
    state.lattice.positions = np.concatenate([
        (centre - half[..., None] * inward).reshape(-1, 3),  # bottom, outside
        (centre + half[..., None] * inward).reshape(-1, 3)])  # top, inside
    assert inverted_couples(model, state) == 0
    upside_down = state.lattice.positions * np.array([1.0, -1.0, -1.0])  # 180 deg about x
    state.lattice.positions = upside_down
    assert inverted_couples(model, state) == 0
    layers = upside_down.reshape(model.lattice.grid_shape()).copy()
    layers[0, 4, 4], layers[1, 4, 4] = layers[1, 4, 4].copy(), layers[0, 4, 4].copy()
    state.lattice.positions = layers.reshape(-1, 3)
    assert inverted_couples(model, state) == 1
    # ... unless that couple's material has burnt away (ash has no faces to swap)
    couple = 4 * (model.lattice.nx + 1) + 4
    state.lattice.couple_burnt_cells[couple] = model.lattice.couple_cells[couple]
    assert inverted_couples(model, state) == 0
    # and a pinned couple is the clamp's, not counted
    state.lattice.couple_burnt_cells[couple] = 0.0
    pinned = lattice_scene(lattice_config(n=8, pins=["left"]))[0]
    assert inverted_couples(pinned, state) == 1
    layers[0, 4, 0], layers[1, 4, 0] = layers[1, 4, 0].copy(), layers[0, 4, 0].copy()
    state.lattice.positions = layers.reshape(-1, 3)
    assert inverted_couples(pinned, state) == 1


def test_a_couple_on_the_rim_of_a_burnt_hole_is_inverted_by_its_faces_not_by_the_ash():
    """The normal on the rim of a hole comes from the sheet left, as on the sheet's edge: ash
    blown back over the rim (which turns a central difference through it) inverts nothing;
    the rim couple's own faces swapped do."""
    from burnsim.run.metrics import inverted_couples

    model, state, _ = lattice_scene(lattice_config(n=8))
    lattice, ls = model.lattice, state.lattice
    ash = 4 * (lattice.nx + 1) + 5  # couple (i=5, j=4); its neighbour (i=4, j=4) is the rim
    ls.couple_burnt_cells[ash] = lattice.couple_cells[ash]
    layers = ls.positions.reshape(lattice.grid_shape()).copy()
    layers[:, 4, 5, 0] -= 3 * lattice.spacing[0]  # the ash lies beyond the rim's other side
    ls.positions = layers.reshape(-1, 3)
    assert inverted_couples(model, state) == 0
    layers[0, 4, 4], layers[1, 4, 4] = layers[1, 4, 4].copy(), layers[0, 4, 4].copy()
    ls.positions = layers.reshape(-1, 3)
    assert inverted_couples(model, state) == 1


def test_crossings_find_a_sheet_folded_through_itself_and_nothing_else():
    """A flat sheet and one rolled 0.9 of a turn: no crossing; the right half folded back
    over the left in a wave that passes through it: crossings."""
    from burnsim.shell.geometry import crossings, mesh_edges, mid_triangles

    n = 8
    triangles = mid_triangles(n, n)
    edges = mesh_edges(triangles)
    x, y = np.meshgrid(np.linspace(0, SIDE, n + 1), np.linspace(0, SIDE, n + 1))
    flat = np.stack([x, y, np.zeros_like(x)], -1).reshape(-1, 3)
    assert len(crossings(flat, triangles, edges)) == 0
    turn = 2 * np.pi * 0.9 * x / SIDE
    rolled = np.stack([0.05 * np.cos(turn), y, 0.05 * np.sin(turn)], -1).reshape(-1, 3)
    assert len(crossings(rolled, triangles, edges)) == 0
    back = x > SIDE / 2
    folded = np.stack([np.where(back, SIDE - x, x), y,
                       np.where(back, 0.02 * np.sin(4 * np.pi * (x - SIDE / 2) / SIDE), 0.0)],
                      -1).reshape(-1, 3)
    assert len(crossings(folded, triangles, edges)) > 0


@pytest.mark.parametrize("n", [8, 32])
def test_buoyancy_pushes_the_sheet_the_same_on_any_lattice(n):
    """Eq. (11)'s buoyancy is a pressure: under the same heat everywhere the sheet's whole
    push, and the push per unit of mass (what lifts a piece), are those of the 16^2
    lattice on a coarser or finer one."""
    def push(cells):
        config = lattice_config(n=cells, gravity=(0.0, 0.0, -9.81), buoyancy=1e-8)
        model, state, _ = lattice_scene(config)
        lattice, ls = model.lattice, state.lattice
        ls.heat[:] = 1e3  # the same heat at every vertex in the step
        total = outer_forces(lattice, ls, 0.0, config.dt).external
        weight = forces.gravity_force(ls.mass, lattice.physics.gravity)
        lift = (total - weight)[:, 2]
        return lift.sum(), (lift / ls.mass).max()
    whole, per_mass = push(n)
    assert whole > 0
    assert whole == pytest.approx(push(16)[0], rel=1e-9)
    assert per_mass == pytest.approx(push(16)[1], rel=1e-9)


@pytest.mark.parametrize("cap_share, expected", [(2.0, 0.0), (0.5, 4 / 7), (0.2, 1.0)])
def test_curvature_at_cap_is_the_share_of_curled_couples_the_cap_holds(cap_share, expected):
    """The strip's top face heated for 1 s, its left four columns of couples at 1 /s, the
    next three at a quarter of that and the last two not at all: they curl to ``alpha dT /
    t``, a quarter of it, and not. Of the seven curled columns, a cap at twice the hot
    curvature holds none, at half of it the hot four, at a fifth of it every one."""
    from burnsim.run.metrics import evaluate

    n, dt, alpha = 8, 1 / 30, 0.05
    hot = alpha * 1.0 / THICKNESS
    mass = AREAL_MASS * SIDE**2
    config = lattice_config(mass=mass, damping=5 * mass, k=(50, 50, 50), n=n, dt=dt,
                            scheme="implicit", thickness=THICKNESS, alpha=alpha,
                            max_curvature=cap_share * hot)
    model, state, _ = lattice_scene(config)
    lattice, ls = model.lattice, state.lattice
    solver = make_solver(lattice)
    column = np.arange(lattice.couples) % (n + 1)
    for k in range(round(1.0 / dt)):
        ls.heat = np.zeros(len(ls.positions))
        ls.heat[lattice.couples:] = np.select([column < 4, column < 7], [1.0, 0.25]) * dt
        step_lattice(lattice, ls, solver, k * dt, dt)
    assert evaluate(model, state)["curvature_at_cap"] == pytest.approx(expected, abs=1e-12)
