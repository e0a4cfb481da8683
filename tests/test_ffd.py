"""FFD: the rest lattice reproduces the sheet, affine maps stay affine, the local basis is local."""

import numpy as np
import pytest
from scipy import sparse

from burnsim.run.cases import lattice_config, lattice_scene
from burnsim.shell import ffd


def rest_corners(model):
    n = model.grid.rows
    ticks = np.arange(n + 1) * model.grid.spacing
    ys, xs = np.meshgrid(ticks, ticks, indexing="ij")
    return np.stack([xs, ys, np.zeros_like(xs)], axis=-1)


def corners_of(model, positions):
    return ffd.deform(*model.lattice.corner_weights,
                      positions.reshape(model.lattice.grid_shape()))


@pytest.mark.parametrize("basis", ["trilinear", "bernstein"])
def test_rest_lattice_reproduces_the_mesh(basis):
    model, state, _ = lattice_scene(lattice_config(n=6, basis=basis))
    np.testing.assert_allclose(corners_of(model, state.lattice.positions), rest_corners(model),
                               atol=1e-14)
    centres = ffd.deform(*model.lattice.centre_weights,
                         state.lattice.positions.reshape(model.lattice.grid_shape()))
    np.testing.assert_allclose(centres, model.rest_centres, atol=1e-14)


@pytest.mark.parametrize("basis", ["trilinear", "bernstein"])
def test_affine_lattice_gives_the_affine_mesh(basis):
    model, state, _ = lattice_scene(lattice_config(n=5, basis=basis))
    rng = np.random.default_rng(1)
    matrix = np.eye(3) + 0.3 * rng.standard_normal((3, 3))
    shift = rng.standard_normal(3)
    moved = state.lattice.positions @ matrix.T + shift
    np.testing.assert_allclose(corners_of(model, moved), rest_corners(model) @ matrix.T + shift,
                               atol=1e-12)


def test_local_basis_moves_only_the_neighbourhood():
    model, state, _ = lattice_scene(lattice_config(n=8))
    lattice = model.lattice
    positions = state.lattice.positions.copy()
    i, j = 4, 3
    for layer in (0, 1):
        positions[layer * lattice.couples + j * (lattice.nx + 1) + i, 2] += 1.0
    moved = corners_of(model, positions)[..., 2]
    spacing = 0.3 / lattice.nx
    ticks = np.arange(model.grid.rows + 1) * model.grid.spacing
    far = (np.abs(ticks[None, :] - i * spacing) >= spacing - 1e-12) | (
        np.abs(ticks[:, None] - j * spacing) >= spacing - 1e-12)
    assert np.abs(moved[far]).max() == 0.0
    assert moved.max() == pytest.approx(1.0)


def test_bernstein_is_global_and_smooths_one_vertex_away():
    model, state, _ = lattice_scene(lattice_config(n=16, basis="bernstein"))
    lattice = model.lattice
    positions = state.lattice.positions.copy()
    for layer in (0, 1):
        positions[layer * lattice.couples + 8 * (lattice.nx + 1) + 8, 2] += 1.0
    moved = corners_of(model, positions)[..., 2]
    assert (moved[1:-1, 1:-1] > 0).all()  # the whole sheet (but its edges) moves a little
    assert moved.max() < 0.05  # no point follows the control vertex (0.04 of its move, measured)


def test_sparse_local_basis_deforms_as_the_dense_sum():
    """The local basis is held sparse (two non-zeros a row, so a deformation costs the
    sheet's points); its sheet is the dense basis's sum, ``By @ Q_mid @ Bx.T``, and the
    sheet's points are not all alike (a non-trivial lattice)."""
    model, state, _ = lattice_scene(lattice_config(n=7))
    wx, wy = model.lattice.corner_weights
    assert sparse.issparse(wx) and np.diff(wx.indptr).max() == 2
    rng = np.random.default_rng(2)
    grid = (state.lattice.positions + 0.01 * rng.standard_normal(
        state.lattice.positions.shape)).reshape(model.lattice.grid_shape())
    mid = 0.5 * (grid[0] + grid[1])
    dense = np.stack([wy.toarray() @ mid[..., c] @ wx.toarray().T for c in range(3)], axis=-1)
    np.testing.assert_allclose(ffd.deform(wx, wy, grid), dense, rtol=0, atol=1e-15)
    np.testing.assert_allclose(ffd.deform(wx.toarray(), wy.toarray(), grid), dense, rtol=0,
                               atol=1e-15)
    points, normals = ffd.deform_at(wx, wy, np.array([0, 3]), np.array([5, 1]), grid)
    np.testing.assert_allclose(points, dense[[0, 3], [5, 1]], rtol=0, atol=1e-15)
    assert np.ptp(dense[..., 2]) > 0.005
