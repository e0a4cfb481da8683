"""Which faces burn: a sheet on a table burns on its top, a sheet in the air on both faces,
and the curl comes from the difference between them."""

import numpy as np

from burnsim import simulate
from burnsim.config.files import load_experiment
from burnsim.run.coupling import burning_faces

UP = np.array([0.0, 0.0, 1.0])


def flat_cells(count, height):
    centres = np.column_stack([np.linspace(0.0, 0.3, count), np.zeros(count),
                               np.full(count, height)])
    return centres, np.tile(UP, (count, 1))


def test_a_sheet_on_the_table_burns_on_its_top_and_in_the_air_on_both_faces():
    half = 0.001
    centres, normals = flat_cells(5, 0.0)
    points, facing, share, cell = burning_faces(centres, normals, half, -half, 0.005)
    np.testing.assert_allclose(points, centres + half * UP)  # the top faces, whole
    np.testing.assert_array_equal(facing, normals)
    np.testing.assert_array_equal(share, 1.0)
    for ground in (None, -0.02):  # no table, or a table 2 cm below (a lifted flap)
        points, facing, share, cell = burning_faces(centres, normals, half, ground, 0.005)
        np.testing.assert_allclose(points, np.concatenate([centres + half * UP,
                                                           centres - half * UP]))
        np.testing.assert_array_equal(facing[5:], -normals)
        np.testing.assert_array_equal(share, 0.5)  # a cell's fire once, split in two
    # the paper's flames: the top faces alone, in the air too
    points, facing, share, cell = burning_faces(centres, normals, half, None, 0.005, top_only=True)
    np.testing.assert_allclose(points, centres + half * UP)
    np.testing.assert_array_equal(share, 1.0)
    # a cell turned over on the table burns on what is now its upper face, its bottom
    points, facing, share, cell = burning_faces(centres, -normals, half, -half, 0.005)
    np.testing.assert_allclose(points, centres + half * UP)
    np.testing.assert_array_equal(facing, normals)


def hung_silk(extra=(), steps=150):
    return load_experiment("silk", ["sheet.cells=32", "lattice.nx=8", "lattice.ny=8",
                                    *extra], steps=steps)


def test_a_hung_sheet_has_flames_on_both_faces_and_one_on_a_table_on_its_top():
    # silk hangs in the x-y plane, its faces toward +z and -z
    pool = simulate(hung_silk()).state.particles
    side = pool.position[pool.alive, 2]
    assert side.size > 100
    assert 0.4 < np.mean(side > 0) < 0.6  # as many flames on either face
    paper = load_experiment("paper", ["sheet.cells=32", "lattice.nx=8", "lattice.ny=8"],
                            steps=90)
    result = simulate(paper)
    pool = result.state.particles
    height = pool.position[pool.alive, 2]
    assert height.size > 20
    assert (height > paper.environment.ground + paper.lattice.thickness / 2).all()


def test_a_sheet_burning_alike_on_both_faces_does_not_curl_and_one_on_its_top_does():
    """Flame points off both faces of a flat hung sheet heat and char them alike: no turn,
    but for rounding (1.5 s in; later that grows, as a sheet's symmetric burn is unstable:
    the face a curl makes concave gathers its flames). The same sheet lying on a table
    burns on its top only and curls toward the fire."""
    points = ["lattice.heat_source='flame_points'"]
    both = simulate(hung_silk(points, steps=45))
    assert both.state.cells.burning.size > 0
    free = np.abs(both.state.lattice.curvature).max()
    gravity_down = ["environment.gravity=[0.0, 0.0, -9.81]", "environment.pinned_edges=[]",
                    "environment.ground=-0.0002"]  # m: under the bottom face, -0.16 mm
    on_table = load_experiment("silk", ["sheet.cells=32", "lattice.nx=8", "lattice.ny=8",
                                        *points, *gravity_down], steps=45)
    top = np.abs(simulate(on_table).state.lattice.curvature).max()
    assert top > 1.0  # 1/m: the top face chars, the sheet curls
    assert free < 1e-5 * top
