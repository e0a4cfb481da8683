"""What each of the paper's scenes must show, measured from its metrics (reduced runs)."""

import os
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from burnsim import simulate
from burnsim.config.files import experiment_names, load_experiment
from burnsim.recording.rerun_recorder import RerunRecorder
from burnsim.run.recorder import Recorder
from burnsim.shell.burnout import LIVE_SPRING

#: Every test here runs whole scenes (their module fixtures): the slow tier.
pytestmark = pytest.mark.slow

#: The scenes with coarser cells (the fire is cheap); each keeps its lattice, which its curl
#: needs (a curl tight for a coarser one turns couples over).
REDUCED = ["sheet.cells=32"]


@pytest.fixture(scope="module")
def runs():
    return {name: simulate(load_experiment(name, REDUCED, steps=240))
            for name in ("paper", "cloth", "hard-paper", "curtain", "silk", "melek-vs-ours")}


PAPER = ["sheet.cells=32"]  # the lattice as in the scene (17 x 17 x 2); coarser cells only


@pytest.fixture(scope="module")
def paper_recording(tmp_path_factory):
    """The paper scene's full run (coarser cells), recorded at 2 frames per second."""
    config = load_experiment("paper", PAPER + ["recording.frame_rate=2"])
    path = tmp_path_factory.mktemp("paper") / "paper.rrd"
    return simulate(config, recorder=RerunRecorder(path, config)), path


@pytest.fixture(scope="module")
def paper(paper_recording):
    return paper_recording[0]


def lift_at(result, seconds):
    assert np.isclose(result.times, seconds, atol=1e-6).any()  # a frame at that time
    return result.at("lift", seconds)


def test_paper_curls_up_from_its_table_and_the_curl_stays(paper):
    lift = paper.metrics["lift"]
    # the rim rises 3 cm off the table by 10 s (4.8 cm on these coarser cells, 6.0 on the
    # scene's; seeds 1-3 of the scene 5.0-6.2)
    assert lift_at(paper, 10) >= 0.03
    # The curl stays when the fire has gone: the rim still stands that high at the end. Not
    # half its fullest: a flap that snaps up to the fullest may fall back, and how far is as
    # chaotic as the buckling (13.9 cm at the fullest and at the end here; 9.9 and 6.7 before
    # the particles' exact flow, and before their heat was corrected 9.8 and 3.7 with the
    # substeps' arithmetic reassociated, which changes only the round-off).
    assert lift[-1] >= 0.03
    assert paper.metrics["sheet_strain_p95"].max() <= 0.10  # the material keeps its size
    model, ls = paper.model, paper.state.lattice
    ground = model.lattice.physics.ground
    assert ls.positions[:, 2].min() >= ground - 1e-9  # on the table, never through it
    # The flaps curl up and over, and one may tip past its edge, but none slides off the
    # table: every vertex stays within a quarter of the side of it.
    side = paper.config.sheet.side
    assert (ls.positions[:, :2] > -0.25 * side).all()
    assert (ls.positions[:, :2] < 1.25 * side).all()


def test_paper_curl_does_not_depend_on_dt():
    """The curl (the rest curvature the heat gives) and the shape it lifts are the same at
    half the step, with the flames as fixed points (no particles' noise), up to 3 s. Later
    the inextensible sheet, curled about both axes round the fire, buckles off the table,
    and which way and when it snaps is as sensitive to dt as to the particles' seed (the
    scene's lift at 10 s: 5.0-6.2 cm over three seeds), so no later time is compared."""
    flames = PAPER + ["lattice.heat_source='flame_points'", "recording.frame_rate=30"]
    coarse = simulate(load_experiment("paper", flames, steps=90))
    fine = simulate(load_experiment("paper", flames + [f"dt={coarse.model.dt / 2!r}"],
                                    steps=180))
    curl = [np.abs(run.state.lattice.curvature).mean() for run in (coarse, fine)]
    assert curl[0] > 1.0  # 1/m: it has curled
    assert curl[1] == pytest.approx(curl[0], rel=0.03)
    assert lift_at(coarse, 3) > 0.01
    assert lift_at(fine, 3) == pytest.approx(lift_at(coarse, 3), rel=0.1)


def test_the_boards_curl_under_its_flames_does_not_depend_on_dt():
    """Heated by its fire particles (the scene's own flames, noise and all), the board's
    curl by 3 s, while it still lies flat, is the same at half the step (seeds 1 and 2
    measured within 0.2% and 2.3%; 5% allowed for the particles' noise). It grew by 23%
    at half the step while the particles born within a step were moved a step too far,
    and missed their first, hottest moments (tests/test_particles.py)."""
    coarse = simulate(load_experiment("hard-paper", ["recording.frame_rate=30"], steps=90))
    fine = simulate(load_experiment("hard-paper", ["recording.frame_rate=30",
                                                   f"dt={coarse.model.dt / 2!r}"], steps=180))
    curl = [np.abs(run.state.lattice.curvature).sum() for run in (coarse, fine)]
    assert curl[0] > 100.0  # 1/m summed over the couples: it has curled
    assert curl[1] == pytest.approx(curl[0], rel=0.05)


def test_paper_curl_comes_from_the_heat(paper):
    alpha, beta = paper.config.lattice.alpha, paper.config.lattice.beta
    assert alpha > 0 and beta > 0  # heat and pyrolysis both turn the couples
    none = simulate(load_experiment("paper", PAPER + ["lattice.alpha=0", "lattice.beta=0"],
                                    steps=600))
    quarter = simulate(load_experiment("paper", PAPER + [f"lattice.alpha={alpha / 4!r}",
                                                         f"lattice.beta={beta / 4!r}"],
                                       steps=300))
    assert none.metrics["lift"].max() < 0.005
    # a quarter of the shrinkage lifts the rim far less high (a third here)
    assert lift_at(quarter, 10) < 0.6 * lift_at(paper, 10)


def test_no_couple_turns_over_in_any_scene(runs):
    """The top face stays on top wherever there is material (tests/test_shell.py), over
    each scene's first 8 s."""
    for name, result in runs.items():
        assert result.metrics["inverted_couples"].max() == 0, name


def test_the_burning_silk_keeps_every_couple_on_its_side_at_any_curl():
    """Over 20 s of the burn on a 17^2 lattice, with no cap on the curl (the scene, on its
    full cells, reaches 81 /m by 20 s, a turn of 1.5 rad a spacing; at 40 /m, 0.75 rad, the two-face
    symplectic scheme turned couples curled about both axes at once over from 10-12 s), no
    couple turns over: the midsurface scheme carries the faces along the mid-surface's
    normal."""
    config = load_experiment("silk", REDUCED + ["lattice.nx=16", "lattice.ny=16"], steps=600)
    assert config.integrator.scheme == "midsurface" and config.lattice.max_curvature is None
    result = simulate(config)
    assert np.abs(result.state.lattice.curvature).max() > 40.0  # curled past 0.75 rad a spacing
    assert result.metrics["inverted_couples"].max() == 0


def test_cloth_ends_lower_than_paper(runs):
    assert runs["cloth"].metrics["mean_height"][-1] < runs["paper"].metrics["mean_height"][-1]
    cloth = runs["cloth"].metrics["mean_height"]
    # real cloth has nothing to hold it flat: held by its corners it sags at once, its
    # mean height a centimetre down within 2 s (the corner-held drape: tests/test_materials.py)
    assert cloth[60] < -0.01


def test_hard_paper_deforms_less_than_paper(runs):
    """The board bends out of its plane far less than paper. (It stretches more: its
    stretch is Table 1's 1028 N/m, paper's newsprint's own 1.8e5 N/m.)"""
    hard, paper = runs["hard-paper"].metrics, runs["paper"].metrics
    assert hard["max_out_of_plane"][-1] < 0.5 * paper["max_out_of_plane"][-1]


def test_curtain_billows_along_the_wind(runs):
    curtain = runs["curtain"]
    assert curtain.metrics["mean_height"][-1] > 0  # displacement along +z, the wind
    model, state = curtain.model, curtain.state
    pinned = model.lattice.pinned
    np.testing.assert_allclose(state.lattice.positions[pinned], model.lattice.rest[pinned],
                               atol=1e-12)


def test_curtain_fire_climbs(runs):
    curtain = runs["curtain"]
    assert curtain.model.sources[0].segment[:, 1].max() < 0.02  # lit along the bottom
    grid = curtain.model.grid
    ignited = grid.unpad(curtain.state.front.ignited)
    times = grid.unpad(curtain.state.front.arrival)
    rows = np.flatnonzero(ignited.any(axis=1))
    assert rows.max() > rows.min() + 5  # it climbed
    first = [times[r][ignited[r]].min() for r in rows]
    assert np.all(np.diff(first[1:]) > 0)  # each row above the line catches fire later


RERUN = shutil.which("rerun") or str(Path(sys.executable).with_name("rerun"))


@pytest.mark.parametrize("name", experiment_names())
def test_every_experiment_records_a_file_that_verifies(name, tmp_path):
    config = load_experiment(name, ["sheet.cells=24"] + (
        ["lattice.nx=4", "lattice.ny=4"] if load_experiment(name).lattice else []), steps=8)
    path = tmp_path / f"{name}.rrd"
    simulate(config, recorder=RerunRecorder(path, config))
    done = subprocess.run([RERUN, "rrd", "verify", str(path)], capture_output=True, text=True,
                          timeout=120, env=dict(os.environ, CI="1"))
    assert done.returncode == 0, done.stderr


@pytest.mark.parametrize("name", ["paper", "cloth", "hard-paper", "silk", "curtain",
                                  "melek-vs-ours"])
def test_no_recorded_frame_shows_the_sheet_through_itself(name, tmp_path):
    """Every frame of a reduced run's recording, read back: no edge of the sheet's mesh
    crosses a triangle of it (a fold into itself, a flap rolled into the sheet). Melek's
    chain of rigid folds, which tears, is the baseline and is not held to it."""
    config = load_experiment(name, REDUCED + ["recording.frame_rate=5"], steps=240)
    path = tmp_path / f"{name}.rrd"
    simulate(config, recorder=RerunRecorder(path, config))
    entity = "/ours/sheet/mesh" if config.lattice.model == "both" else "/sheet/mesh"
    assert_never_through_itself(path, entity, frames=40)


def assert_never_through_itself(path, entity, frames):
    from burnsim.recording.reader import open_store, read_sheet_meshes
    from burnsim.shell.geometry import crossings, mesh_edges

    found = list(read_sheet_meshes(open_store(path), entity))
    assert len(found) >= frames
    for step, positions, triangles in found:
        assert len(crossings(positions, triangles, mesh_edges(triangles))) == 0, step


def test_paper_rolls_onto_itself_not_through_itself(paper_recording):
    """The full run at the scene's lattice: its flaps roll over onto the sheet from about
    10 s, and self-contact (lattice.self_contact) keeps them on it to the end."""
    result, path = paper_recording
    assert result.config.lattice.self_contact is not None
    assert_never_through_itself(path, "/sheet/mesh", frames=60)


class CrossingRecorder(Recorder):
    """At each frame, for each crossing of the lattice's mid-surface with itself (an edge
    through a triangle), the least material share among its couples."""

    def __init__(self):
        self.least_share = []

    def frame(self, model, state, metrics):
        from burnsim.shell.burnout import material_share
        from burnsim.shell.geometry import crossings, mesh_edges, mid_triangles

        lattice, ls = model.lattice, state.lattice
        triangles = mid_triangles(lattice.nx, lattice.ny)
        edges = mesh_edges(triangles)
        mid = 0.5 * (ls.positions[:lattice.couples] + ls.positions[lattice.couples:])
        share = material_share(ls.couple_burnt_cells, lattice.couple_cells)[:lattice.couples]
        for edge, triangle in crossings(mid, triangles, edges):
            self.least_share.append(min(share[edges[edge]].min(),
                                        share[triangles[triangle]].min()))


@pytest.mark.slow
def test_only_char_burnt_through_passes_through_the_live_sheet():
    """The lattice's own mid-surface over paper's whole run: where it crosses itself (late
    in the burn, as flaps of char crumple onto the sheet), one side is a couple burnt
    through, which the recording does not draw (its blocks are more than half burnt);
    the drawn sheet never crosses itself (the test above)."""
    recorder = CrossingRecorder()
    simulate(load_experiment("paper", PAPER + ["recording.frame_rate=2"]), recorder=recorder)
    assert all(share < LIVE_SPRING for share in recorder.least_share), recorder.least_share
