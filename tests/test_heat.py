"""Heat (eq. 2) and pyrolysis (eq. 3): exact sums, guards, and the binned approximation."""

import numpy as np
import pytest

from burnsim.fire import heat
from burnsim.fire.heat import bin_sources, heat_received, pyrolysis_received

DMIN = 0.005


def test_single_source_follows_the_inverse_square_law():
    source = np.array([[0.0, 0.0, 0.0]])
    vertices = np.array([[0.01, 0.0, 0.0], [0.0, 0.03, 0.0], [0.0, 0.0, 0.0]])
    got = heat_received(source, np.array([1000.0]), vertices, Ct=2.0, dmin=DMIN, dt=0.1)
    d = np.array([0.01, 0.03, 0.0])
    np.testing.assert_allclose(got, 2.0 * 1000.0 / (4 * np.pi * (d + DMIN) ** 2) * 0.1)
    assert np.isfinite(got).all()  # d -> 0 is guarded by dmin


def test_pyrolysis_is_inverse_distance_and_guarded():
    source = np.array([[0.0, 0.0, 0.0]])
    vertices = np.array([[0.02, 0.0, 0.0], [0.0, 0.0, 0.001]])
    got = pyrolysis_received(source, vertices, Cp=3.0, dmin=DMIN, dt=0.5)
    np.testing.assert_allclose(got, [3.0 / 0.02 * 0.5, 3.0 / DMIN * 0.5])


def test_received_amounts_scale_with_dt():
    rng = np.random.default_rng(0)
    sources, vertices = rng.uniform(0, 0.1, (50, 3)), rng.uniform(0, 0.1, (20, 3))
    temperature = rng.uniform(500, 1500, 50)
    a = heat_received(sources, temperature, vertices, 1.0, DMIN, 0.01)
    b = heat_received(sources, temperature, vertices, 1.0, DMIN, 0.02)
    np.testing.assert_allclose(b, 2 * a)


@pytest.mark.parametrize("seed", range(5))
def test_binned_sources_stay_within_two_percent(seed):
    """The docstring's bound, on random configurations: cubes of side dmin / 2."""
    rng = np.random.default_rng(seed)
    sources = rng.uniform(0, 0.3, (3000, 3)) * [1, 1, 0.02] + [0, 0, 0.003]
    temperature = rng.uniform(500, 1500, 3000)
    vertices = rng.uniform(0, 0.3, (578, 3)) * [1, 1, 0.01]
    exact = heat_received(sources, temperature, vertices, 1.0, DMIN, 0.03)
    merged, strength = bin_sources(sources, temperature, DMIN / 2)
    approx = heat_received(merged, strength, vertices, 1.0, DMIN, 0.03)
    assert len(merged) < len(sources)
    assert np.max(np.abs(approx - exact) / exact) <= 0.02
    exact_p = pyrolysis_received(sources, vertices, 1.0, DMIN, 0.03)
    merged_p, count = bin_sources(sources, np.ones(len(sources)), DMIN / 2)
    approx_p = pyrolysis_received(merged_p, vertices, 1.0, DMIN, 0.03, count)
    assert np.max(np.abs(approx_p - exact_p) / exact_p) <= 0.02
    np.testing.assert_allclose(strength.sum(), temperature.sum())  # nothing lost


def test_binning_dense_sources_merges_many():
    grid = np.stack(np.meshgrid(np.arange(40), np.arange(40), indexing="ij"), -1).reshape(-1, 2)
    sources = np.column_stack([grid * 0.0023, np.full(len(grid), 0.01)])
    merged, strength = bin_sources(sources, np.ones(len(sources)), 0.005)
    assert len(merged) <= len(sources) / 3
    assert strength.sum() == len(sources)


def test_compiled_sums_equal_the_equations_written_out():
    """Eqs. (2) and (3) as distance matrices in double precision, against the compiled
    single-precision pair loops."""
    rng = np.random.default_rng(3)
    vertices, sources = rng.random((40, 3)), rng.random((10_000, 3))
    temperature = 300 + 900 * rng.random(10_000)
    count = rng.integers(1, 4, 10_000).astype(float)
    distance = np.linalg.norm(vertices[:, None, :] - sources[None, :, :], axis=-1)
    heat_sum = 0.1 * 0.03 * (temperature / (4 * np.pi * (distance + 0.02) ** 2)).sum(axis=1)
    pyrolysis = 1.0 * 0.03 * (count / np.maximum(distance, 0.02)).sum(axis=1)
    np.testing.assert_allclose(heat.heat_received(sources, temperature, vertices, 0.1, 0.02,
                                                  0.03), heat_sum, rtol=1e-5)
    np.testing.assert_allclose(heat.pyrolysis_received(sources, vertices, 1.0, 0.02, 0.03,
                                                       count), pyrolysis, rtol=1e-5)
