"""The Melek-style baseline: rigid far-side turns, and the comparison with ours (Fig. 6)."""

import numpy as np
import pytest
from typer.testing import CliRunner

from burnsim import melek, simulate
from burnsim.cli import app
from burnsim.experiments import load_experiment
from burnsim.recording.reader import open_store, read_entities, read_metrics
from burnsim.recording.rerun_recorder import RerunRecorder
from burnsim.scenes import lattice_config, lattice_scene


def pairwise(points):
    return np.linalg.norm(points[:, None] - points[None, :], axis=-1)


@pytest.mark.parametrize("along_y", [True, False])
def test_melek_turns_the_far_side_rigidly(along_y):
    model, state, _ = lattice_scene(lattice_config(n=8))
    shape = model.lattice.grid_shape()
    positions = state.lattice.positions.reshape(shape)
    rotation = np.zeros(shape[1:3])
    rotation[3, 5] = 0.2
    moved = melek.far_side_displacements(positions, rotation, np.full(shape[1:3], along_y))
    after = positions + moved
    jj, ii = np.mgrid[0:shape[1], 0:shape[2]]
    offset = (ii - 5) if along_y else (jj - 3)
    for side in (offset > 0, offset < 0):
        before_part, after_part = positions[:, side].reshape(-1, 3), after[:, side].reshape(-1, 3)
        np.testing.assert_allclose(pairwise(after_part), pairwise(before_part), atol=1e-12)
        assert np.abs(moved[:, side]).max() > 1e-3  # it did turn
        assert (moved[:, side, 2] > 0).all()  # toward the top face, on both sides
    assert np.abs(moved[:, offset == 0]).max() == 0.0  # the line itself stays


def comparison_config(**extra):
    return load_experiment("melek-vs-ours", ["sheet.cells=48", "lattice.nx=8", "lattice.ny=8",
                                             *[f"{k}={v}" for k, v in extra.items()]],
                           steps=150)


@pytest.fixture(scope="module")
def compared():
    return simulate(comparison_config())


def test_corners_overstretch_more_under_melek(compared):
    final = compared.final_metrics()
    assert final["melek/corner_strain_max"] > final["ours/corner_strain_max"]
    assert final["melek/corner_overstretched"] > final["ours/corner_overstretched"]
    assert final["melek/overstretched"] > final["ours/overstretched"]


def test_both_models_see_the_same_fire(compared):
    ours, baseline = compared.state.lattice, compared.state.baseline
    np.testing.assert_array_equal(ours.ignited_per_area, baseline.ignited_per_area)
    assert not np.allclose(ours.positions, baseline.positions)


def test_comparison_is_recorded_side_by_side(tmp_path):
    config = comparison_config()
    path = tmp_path / "cmp.rrd"
    result = simulate(config, recorder=RerunRecorder(path, config), steps=30)
    store = open_store(path)
    entities = set(read_entities(store))
    assert {"/ours/sheet/mesh", "/melek/sheet/mesh", "/ours/lattice/vertices",
            "/melek/lattice/vertices"} <= entities
    series = read_metrics(store)
    for name in ("ours/strain_max", "melek/strain_max", "melek/corner_overstretched"):
        np.testing.assert_array_equal(series[name][1], result.metrics[name][series[name][0]])


def test_comparison_run_prints_the_table():
    out = CliRunner().invoke(app, ["run", "melek-vs-ours", "--set", "sheet.cells=32",
                                   "--set", "lattice.nx=8", "--set", "lattice.ny=8",
                                   "--steps", "30", "--no-record"])
    assert out.exit_code == 0, out.output
    assert "final" in out.stdout and "melek" in out.stdout
    assert "corner share > 10%" in out.stdout
