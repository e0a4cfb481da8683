"""Observables checked against their definitions on states with a known answer."""

import numpy as np
import pytest

from burnsim import load_experiment, simulate
from burnsim.fire import cells
from burnsim.run import metrics
from burnsim.shell.forces import spring_strain


@pytest.fixture(scope="module")
def paper_run():
    return simulate(load_experiment("paper", ["duration=0.2", "sheet.cells=32"]))


def test_displacement_statistics_measure_the_cells_left_along_their_rest_normals(paper_run):
    """Cells moved by known heights along their rest normals, and sideways (which no
    displacement metric sees); the burnt cells, however high, are not counted."""
    model, state = paper_run.model, paper_run.state
    grid = model.grid
    rng = np.random.default_rng(5)
    height = rng.normal(0.0, 0.01, model.rest_centres.shape[:2])
    sideways = np.cross(model.rest_normals, [1.0, 0.0, 0.0]) * 0.004
    grid.unpad(state.centres)[...] = (model.rest_centres + height[..., None] * model.rest_normals
                                      + sideways)
    burnt = np.zeros(height.shape, bool)
    burnt[:, :5] = True
    height[:, :5] += 1.0  # ash blown high is not the sheet's lift
    grid.unpad(state.cells.state)[burnt] = cells.BURNT
    found = metrics.displacement_statistics(model, state)
    left = height[~burnt]
    assert found["lift"] == pytest.approx(left.max(), abs=1e-12)
    assert found["max_out_of_plane"] == pytest.approx(np.abs(left).max(), abs=1e-12)
    assert found["mean_height"] == pytest.approx(left.mean(), abs=1e-12)
    grid.unpad(state.cells.state)[...] = cells.BURNT
    assert metrics.displacement_statistics(model, state) == {
        "max_out_of_plane": 0.0, "lift": 0.0, "mean_height": 0.0}


def test_spring_strain_is_each_springs_stretch_over_its_rest_length(paper_run):
    lattice, ls = paper_run.model.lattice, paper_run.state.lattice
    x = ls.positions + np.random.default_rng(2).normal(0.0, 1e-3, ls.positions.shape)
    ends = x[lattice.springs]
    length = np.sqrt(((ends[:, 1] - ends[:, 0]) ** 2).sum(axis=1))
    assert spring_strain(x, lattice.springs, ls.rest_length) == pytest.approx(
        length / ls.rest_length - 1.0, rel=1e-12, abs=1e-15)


@pytest.mark.parametrize("size", [1, 2, 19, 20, 4509])
def test_percentile95_is_numpys(size):
    values = np.random.default_rng(size).exponential(size=size)
    assert metrics.percentile95(values) == pytest.approx(np.percentile(values, 95), rel=1e-14)


def test_sheet_crossings_count_a_fold_through_the_sheet_unless_it_is_burnt_through():
    """Paper's 9^2 lattice folded at its middle column in a wave that passes through its left
    half: crossings; the same fold once the folded half has burnt through: none (char may
    pass through the sheet); flat: none."""
    from burnsim.run.cases import lattice_scene

    model, state, _ = lattice_scene(load_experiment("paper", ["lattice.nx=8",
                                                              "lattice.ny=8"]))
    lattice, ls = model.lattice, state.lattice
    assert metrics.sheet_crossings(model, state) == 0
    faces = ls.positions.reshape(2, lattice.couples, 3)
    x = faces[..., 0]
    side = x.max() - x.min()
    middle = x.min() + side / 2
    back = x > middle
    faces[..., 0] = np.where(back, 2 * middle - x, x)
    faces[..., 2] += np.where(back, 0.02 * np.sin(4 * np.pi * (x - middle) / side), 0.0)
    assert metrics.sheet_crossings(model, state) > 0
    burnt = back[0]
    ls.couple_burnt_cells[burnt] = lattice.couple_cells[burnt]
    assert metrics.sheet_crossings(model, state) == 0
