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
                    touching_candidates(lattice, ls, config.dt), config.dt)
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
    contact.separate_couples(x, v, inverse, np.array([[0, 1]]), distance, 0.0, rate)
    assert momentum(v, inverse) == pytest.approx(before, abs=1e-15)
    # each couple moves as one, and they now part at the speed that reopens the gap in 1/rate
    assert np.allclose(v[0], v[2]) and np.allclose(v[1], v[3])
    assert v[1, 0] - v[0, 0] == pytest.approx((distance - 0.006) * rate)
    assert v[0, 1] == 0.1 and v[1, 2] == 0.2  # nothing changes across the line between them


def test_couples_apart_or_parting_fast_enough_are_left_alone():
    for gap, speed in ((0.012, 0.5), (0.006, -1.0)):  # beyond reach; already parting fast
        x, v, inverse = two_couples(gap, speed)
        unchanged = v.copy()
        contact.separate_couples(x, v, inverse, np.array([[0, 1]]), 0.01, 0.0, 30.0)
        assert np.array_equal(v, unchanged)


def test_a_held_couple_stays_and_the_free_one_takes_the_whole_impulse():
    x, v, inverse = two_couples(0.006, 0.5, held=True)
    contact.separate_couples(x, v, inverse, np.array([[0, 1]]), 0.01, 0.0, 30.0)
    assert v[1, 0] == 0.0 and v[3, 0] == 0.0
    assert v[0, 0] == pytest.approx(-(0.01 - 0.006) * 30.0)


@pytest.mark.parametrize("restitution", [0.0, 0.5, 1.0])
def test_two_couples_that_meet_part_at_the_restitution_s_share_of_their_closing_speed(
        restitution):
    """Two couples closing head-on at 2 m/s: the two-face scheme's contact parts them at
    ``e`` times that (an elastic pair keeps its kinetic energy, an inelastic one keeps only
    the centre of mass's), momentum kept."""
    x, v, inverse = two_couples(0.006, 0.5)
    v[[0, 2], 0], v[[1, 3], 0] = 1.0, -1.0
    before = momentum(v, inverse)
    contact.separate_couples(x, v, inverse, np.array([[0, 1]]), 0.01, restitution, 30.0)
    assert momentum(v, inverse) == pytest.approx(before, abs=1e-15)
    # at e = 0 the pair parts only at the speed that reopens its gap in a step
    assert v[1, 0] - v[0, 0] == pytest.approx(max(2.0 * restitution, 0.004 * 30.0))


@pytest.mark.parametrize("restitution", [0.0, 0.5, 1.0])
def test_the_midsurface_substeps_part_a_meeting_pair_at_the_restitution_s_share(restitution):
    """Two free couples 1.2 cm apart closing at 2 m/s through the midsurface substeps (no
    springs, no forces): they meet the contact's 1 cm once and leave it at ``e`` times
    their closing speed, momentum kept; elastic, their kinetic energy is what it was."""
    from burnsim.shell.midsurface import NO_WIND
    from burnsim.shell.midsurface_kernel import MidSurfaceStencil, midsurface_substeps

    x = np.array([[0.0, 0.0, 0.0], [0.012, 0.0, 0.0]])
    v = np.array([[1.0, 0.0, 0.0], [-1.0, 0.0, 0.0]])
    mass = np.array([2e-3, 3e-3])
    momentum_before = (mass[:, None] * v).sum(axis=0)
    energy_before = 0.5 * np.sum(mass * np.sum(v**2, axis=1))
    none = np.zeros((0, 2), np.int64)
    stencil = MidSurfaceStencil.build(none, np.zeros((0, 3), np.int64),
                                      np.zeros((0, 4), np.int64), couples=2, columns=2)
    layout = stencil.lay_out(np.zeros((0, 3), np.int64), np.zeros(0), np.zeros(0),
                             np.zeros(0, bool), np.zeros(0), np.zeros(0), np.zeros((0, 3)))
    midsurface_substeps(x, v, np.zeros((2, 3)), 1.0 / mass, np.ones(2), NO_WIND, layout,
                        np.array([[0, 1]]), 0.01, restitution, 30.0, np.zeros((0, 4), np.int64),
                        np.zeros((0, 4), np.int64), 0.0, np.zeros((0, 5)), -np.inf, 0.0, 0.0,
                        1e-4, 100, 0.0)
    assert (mass[:, None] * v).sum(axis=0) == pytest.approx(momentum_before, abs=1e-15)
    parting = v[1, 0] - v[0, 0]
    assert parting == pytest.approx(max(2.0 * restitution, (0.01 - 0.0098) * 30.0), rel=0.05)
    if restitution == 1.0:
        assert 0.5 * np.sum(mass * np.sum(v**2, axis=1)) == pytest.approx(energy_before,
                                                                         rel=1e-12)


def test_candidates_leave_out_neighbours_on_the_sheet():
    rest = np.array([[0.0, 0, 0], [0.01, 0, 0], [0.05, 0, 0]])
    mid = np.array([[0.0, 0, 0], [0.005, 0, 0], [0.004, 0, 0.003]])  # the third folded back
    pairs = contact.candidate_pairs(mid, rest, 0.01)
    assert sorted(map(tuple, pairs.tolist())) == [(0, 2), (1, 2)]


def test_candidates_reach_as_far_out_as_the_sheet_moves_in_the_step():
    """Couples 0 and 1 ten contact distances apart (and far apart at rest) are a pair that
    may touch within the step once two couples of the sheet close that far in it at the
    speeds they have (twice over, for room to speed up), and not before."""
    distance, dt = 0.01, 0.03
    rest = np.array([[0.0, 0, 0], [1.0, 0, 0], [2.0, 0, 0]])
    mid = np.array([[0.0, 0, 0], [0.1, 0, 0], [2.0, 0, 0]])
    assert len(contact.candidate_pairs(mid, rest, distance)) == 0  # beyond reach, no speeds
    gap = 0.1 - contact.REACH * distance  # to close, beyond reach
    for speed, found in ((1.02 * gap / (contact.SWEEP * dt), True),
                         (0.98 * gap / (contact.SWEEP * dt), False)):
        # 0 and 1 close at speed: +-speed / 2 off the sheet's mean (couple 2 at rest)
        velocity = np.array([[speed / 2, 0, 0], [-speed / 2, 0, 0], [0.0, 0, 0]])
        pairs = contact.candidate_pairs(mid, rest, distance, velocity, dt)
        assert ([0, 1] in pairs.tolist()) == found, speed


def test_candidates_are_the_pairs_within_their_two_sweeps():
    """A cloud of couples at speeds from 1 cm/s to 5 m/s: the candidates are exactly the
    pairs (at least REST_APART d apart at rest) closer than ``REACH d`` plus both couples'
    sweeps, ``SWEEP dt`` times their speeds off the median velocity, by brute force."""
    rng = np.random.default_rng(3)
    distance, dt, count = 0.007, 1.0 / 30.0, 300
    mid = rng.uniform(0.0, 0.3, (count, 3)) * np.array([1.0, 1.0, 0.1])
    rest = rng.uniform(0.0, 0.3, (count, 3))
    velocity = rng.normal(size=(count, 3)) * rng.choice([0.01, 0.1, 1.0, 5.0], (count, 1))
    sweep = contact.SWEEP * dt * np.linalg.norm(velocity - np.median(velocity, axis=0),
                                                axis=1)
    apart = np.linalg.norm(mid[:, None] - mid[None], axis=2)
    apart_at_rest = np.linalg.norm(rest[:, None] - rest[None], axis=2)
    close = ((apart < contact.REACH * distance + sweep[:, None] + sweep[None])
             & (apart_at_rest >= contact.REST_APART * distance))
    expected = {(a, b) for a, b in zip(*np.nonzero(np.triu(close, 1)), strict=True)}
    pairs = contact.candidate_pairs(mid, rest, distance, velocity, dt)
    assert len(pairs) == len(expected) > 1000
    assert {tuple(p) for p in pairs.tolist()} == expected


def test_a_piece_falling_away_keeps_no_pairs_with_the_sheet_it_left():
    """A held sheet of 20 couples at rest and a piece of 5 a metre below it, falling at
    10 m/s: the piece sweeps 0.67 m in a step, short of the sheet, so no pair joins the two
    (one reach for every pair, from twice the widest speed off the mean, would have
    reached across)."""
    distance, dt = 0.01, 1.0 / 30.0
    sheet = np.stack([np.arange(20) * 0.05, np.zeros(20), np.zeros(20)], axis=1)
    piece = np.stack([np.arange(5) * 0.05, np.zeros(5), np.full(5, -1.0)], axis=1)
    mid = np.concatenate([sheet, piece])
    velocity = np.zeros_like(mid)
    velocity[20:, 2] = -10.0
    pairs = contact.candidate_pairs(mid, mid, distance, velocity, dt)
    assert not ((pairs[:, 0] < 20) & (pairs[:, 1] >= 20)).any()
    widest = np.linalg.norm(velocity - velocity.mean(axis=0), axis=1).max()
    assert contact.SWEEP * 2.0 * widest * dt > 1.0


def test_the_midsurface_scheme_steps_a_fast_pair_in_rounds_of_a_reach_each():
    """Each round of substeps takes the pairs within reach at its start, so many rounds
    that no pair closes more than ``(REACH - 1) d`` in one at twice its speed at the step's
    start (``SWEEP``): a pair closing at 3 m/s over a 1/30 s step, 10 cm (20 at twice the
    speed), at a 1 cm contact distance takes 20 rounds; at rest, one."""
    from burnsim.shell.solvers import Contacts

    config = lattice_config(n=4, scheme="midsurface", self_contact=0.75)
    model, _, _ = lattice_scene(config)
    solver = make_solver(model.lattice)
    solver.substeps = 100
    v = np.zeros((model.lattice.couples, 3))
    contacts = Contacts(np.array([[0, 24]]), 0.01)
    assert contact.rounds(v, contacts, solver.substeps, 1 / 30) == (1, pytest.approx(0.02))
    v[0, 0], v[24, 0] = 1.5, -1.5
    assert contact.rounds(v, contacts, solver.substeps, 1 / 30)[0] == 20
    assert contact.fastest_closing(v, contacts.pairs) == pytest.approx(3.0)
    x = np.zeros((25, 3))
    x[24, 0] = 0.015
    assert len(contact.pairs_within(x, contacts.pairs, 0.02)) == 1
    assert len(contact.pairs_within(x, contacts.pairs, 0.015)) == 0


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


def test_a_restitution_is_refused_outside_0_1_and_without_a_self_contact():
    from typer.testing import CliRunner

    from burnsim.cli import app

    for value, needle in (("1.5", "lattice.contact_restitution = 1.5"),
                          ("-0.1", "lattice.contact_restitution = -0.1")):
        result = CliRunner().invoke(app, ["run", "paper", "--no-record", "--set",
                                          f"lattice.contact_restitution={value}"])
        assert result.exit_code == 2 and "Traceback" not in result.output
        assert needle in result.stderr
    raw = lattice_config(n=4).model_dump(exclude_none=True)
    raw["lattice"]["contact_restitution"] = 1.0
    with pytest.raises(Exception, match="contact_restitution = 1 needs lattice.self_contact"):
        validate(raw, "test")
    raw["lattice"]["self_contact"] = 0.75
    raw["integrator"]["scheme"] = "midsurface"
    assert validate(raw, "test").lattice.contact_restitution == 1.0


def test_a_sheet_thrown_farther_in_a_step_than_its_contact_reach_does_not_pass_through_itself():
    """The curtain from rest in a 5 m/s wind: the gust throws its hem up and over at up to
    6 m/s, 20 cm a step, several times the reach (twice the contact distance) within which
    the pairs that may touch are found. Found within that reach alone, they missed the fold
    (64 crossings at 0.4 s, kept by the contact from then on); found where they come
    within it at their speeds within the step, the sheet never crosses itself."""
    from burnsim.config.files import load_experiment
    from burnsim.run.metrics import sheet_crossings
    from burnsim.run.model import build_model, lattice_solver
    from burnsim.run.state import initial_state
    from burnsim.run.step import step

    config = load_experiment("curtain", ["sheet.cells=32", "environment.wind.velocity=[0, 0, 5]",
                                         "lattice.self_contact=0.75"], steps=24)
    model = build_model(config, np.random.default_rng(config.seed))
    state, solver = initial_state(model), lattice_solver(model)
    lattice = model.lattice
    fastest = 0.0
    for _ in range(config.total_steps):
        step(model, state, solver)
        velocity = state.lattice.velocities.reshape(2, lattice.couples, 3).mean(axis=0)
        fastest = max(fastest, np.linalg.norm(velocity, axis=1).max())
        assert sheet_crossings(model, state) == 0, f"crossed at {state.time:.2f} s"
    assert fastest * config.dt > 3 * contact.REACH * lattice.physics.contact_distance
