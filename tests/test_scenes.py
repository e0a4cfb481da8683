"""What each of the paper's scenes must show, measured from its metrics (reduced runs)."""

import os
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from burnsim import simulate
from burnsim.experiments import experiment_names, load_experiment
from burnsim.recording.rerun_recorder import RerunRecorder

REDUCED = ["sheet.cells=32", "lattice.nx=8", "lattice.ny=8"]


@pytest.fixture(scope="module")
def runs():
    return {name: simulate(load_experiment(name, REDUCED, steps=240))
            for name in ("paper", "cloth", "hard-paper", "curtain")}


def test_paper_curls_while_the_fire_spreads(runs):
    metrics = runs["paper"].metrics
    out, burnt = metrics["max_out_of_plane"], metrics["ignited_fraction"]
    assert burnt[240] > burnt[120] > burnt[60] > 0
    assert out[60] < out[120] < out[240]
    assert out[240] > 0.02  # centimetres of curl on a 30 cm sheet


def test_cloth_ends_lower_than_paper(runs):
    assert runs["cloth"].metrics["mean_height"][-1] < runs["paper"].metrics["mean_height"][-1]
    cloth = runs["cloth"].metrics["mean_height"]
    assert cloth[-1] < cloth[60]  # it sinks as it burns


def test_hard_paper_deforms_less_than_paper(runs):
    hard, paper = runs["hard-paper"].metrics, runs["paper"].metrics
    assert hard["max_out_of_plane"][-1] < 0.5 * paper["max_out_of_plane"][-1]
    assert hard["strain_mean"][-1] < paper["strain_mean"][-1]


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
