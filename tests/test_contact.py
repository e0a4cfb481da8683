"""Self-contact (burnsim.shell.contact): a sheet that meets itself does not pass through."""

import numpy as np
import pytest

from burnsim.config.files import validate
from burnsim.run.cases import lattice_config, lattice_scene
from burnsim.shell import contact, deformation
from burnsim.shell.geometry import crossings, mesh_edges, mid_triangles
from burnsim.shell.solvers import Control, make_solver
from burnsim.shell.step import touching_candidates

#: A 30 cm sheet on a 24 x 24 lattice whose rest shape curls it along x to a 20 cm
#: circumference: 1.5 turns, so without contact the roll passes through itself.
TURN = 0.2  # m


def rolled_sheet(self_contact):
    extra = {} if self_contact is None else {"self_contact": self_contact}
    config = lattice_config(n=24, thickness=0.002, scale=1000.0, damping=1.8,
                            Kbetween=250.0, **extra)
    model, state, _ = lattice_scene(config)
    lattice, ls = model.lattice, state.lattice
    ls.curvature[:, 0] = 2 * np.pi / TURN
    ls.rest_length = deformation.rest_lengths(
        ls.curvature, lattice.spring_span, lattice.spring_planar, lattice.spring_rise,
        lattice.spring_height, lattice.spring_direction2)
    return config, lattice, ls


def midpoints(lattice, ls):
    return 0.5 * (ls.positions[:lattice.couples] + ls.positions[lattice.couples:])


def roll(self_contact):
    """Crossings of the mid-surface every 10 steps of 3 s, and the lattice at the end."""
    config, lattice, ls = rolled_sheet(self_contact)
    triangles = mid_triangles(lattice.nx, lattice.ny)
    edges = mesh_edges(triangles)
    found = []
    solver = make_solver(lattice)
    for step in range(90):
        solver.step(ls, ls, Control(np.zeros_like(ls.positions)),
                    touching_candidates(lattice, ls), config.dt)
        if step % 10 == 9:
            found.append(len(crossings(midpoints(lattice, ls), triangles, edges)))
    return found, lattice, ls


def test_a_sheet_curled_past_a_full_turn_rolls_into_a_spiral_not_through_itself():
    alone, lattice, ls = roll(None)
    assert alone[-1] > 0  # the curl alone closes into a circle, 1.5 times round
    circle = np.ptp(midpoints(lattice, ls)[:, 0])
    assert circle < 0.5 * TURN  # a roll, the sheet's 30 cm within about 8 cm
    found, lattice, ls = roll(0.75)
    assert found == [0] * len(found)
    # the layers of the spiral keep the contact distance, so it stands wider than the circle
    distance = lattice.physics.contact_distance
    assert distance == pytest.approx(0.75 * 0.3 / 24)
    mid = midpoints(lattice, ls)
    rest = 0.5 * (lattice.rest[:lattice.couples] + lattice.rest[lattice.couples:])
    gap = np.linalg.norm(mid[:, None] - mid[None], axis=2)
    far = np.linalg.norm(rest[:, None] - rest[None], axis=2) >= contact.REST_APART * distance
    assert gap[far].min() >= 0.98 * distance
    assert np.ptp(mid[:, 0]) > circle + distance


def two_couples(gap, speed, held=False):
    """Couples 0 and 1 (bottom vertices 0, 1; top 2, 3) ``gap`` apart along x, closing
    at ``speed``; the second held if ``held``."""
    x = np.array([[0.0, 0, 0], [gap, 0, 0], [0.0, 0, 1e-3], [gap, 0, 1e-3]])
    v = np.array([[speed, 0.1, 0], [0.0, 0, 0.2], [speed, 0.1, 0], [0.0, 0, 0.2]])
    inverse = np.array([1 / 2e-3, 1 / 3e-3, 1 / 2e-3, 1 / 3e-3])
    if held:
        inverse[[1, 3]] = 0.0
    return x, v, inverse


def momentum(v, inverse):
    free = inverse > 0
    return (v[free] / inverse[free, None]).sum(axis=0)


def test_touching_couples_part_with_momentum_kept_and_no_sideways_kick():
    distance, rate = 0.01, 30.0
    x, v, inverse = two_couples(0.006, 0.5)
    before = momentum(v, inverse)
    contact.separate_couples(x, v, inverse, np.array([[0, 1]]), distance, rate)
    assert momentum(v, inverse) == pytest.approx(before, abs=1e-15)
    # each couple moves as one, and they now part at the speed that reopens the gap in 1/rate
    assert np.allclose(v[0], v[2]) and np.allclose(v[1], v[3])
    assert v[1, 0] - v[0, 0] == pytest.approx((distance - 0.006) * rate)
    assert v[0, 1] == 0.1 and v[1, 2] == 0.2  # nothing changes across the line between them


def test_couples_apart_or_parting_fast_enough_are_left_alone():
    for gap, speed in ((0.012, 0.5), (0.006, -1.0)):  # beyond reach; already parting fast
        x, v, inverse = two_couples(gap, speed)
        unchanged = v.copy()
        contact.separate_couples(x, v, inverse, np.array([[0, 1]]), 0.01, 30.0)
        assert np.array_equal(v, unchanged)


def test_a_held_couple_stays_and_the_free_one_takes_the_whole_impulse():
    x, v, inverse = two_couples(0.006, 0.5, held=True)
    contact.separate_couples(x, v, inverse, np.array([[0, 1]]), 0.01, 30.0)
    assert v[1, 0] == 0.0 and v[3, 0] == 0.0
    assert v[0, 0] == pytest.approx(-(0.01 - 0.006) * 30.0)


def test_candidates_leave_out_neighbours_on_the_sheet():
    rest = np.array([[0.0, 0, 0], [0.01, 0, 0], [0.05, 0, 0]])
    mid = np.array([[0.0, 0, 0], [0.005, 0, 0], [0.004, 0, 0.003]])  # the third folded back
    pairs = contact.candidate_pairs(mid, rest, 0.01)
    assert sorted(map(tuple, pairs.tolist())) == [(0, 2), (1, 2)]


def test_self_contact_needs_the_symplectic_scheme():
    raw = lattice_config(n=4).model_dump(exclude_none=True)
    raw["lattice"]["self_contact"] = 0.75
    raw["integrator"]["scheme"] = "implicit"
    with pytest.raises(Exception, match="lattice.self_contact acts in the substeps"):
        validate(raw, "test")
    raw["integrator"]["scheme"] = "symplectic"
    raw["lattice"]["self_contact"] = 0.5
    with pytest.raises(Exception, match="self_contact"):
        validate(raw, "test")
