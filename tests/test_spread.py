"""Fire spread: exact solutions, convergence, the paper's lattice metrics, clamping, grain."""

import numpy as np
import pytest
from scipy import ndimage

from burnsim import bench, simulate
from burnsim.fire.cells import (
    BURNING,
    BURNT,
    UNBURNT,
    Cells,
    burn_out,
    burnt_within_step,
    fringe,
    ignite,
)
from burnsim.fire.grid import Grid
from burnsim.fire.spread import arrival_times, base_speed, slope_squared, spread_speed

SPEED = bench.SPEED  # m/s


def point_source(n: int):
    """Flat unit sheet, uniform speed, one source cell at the centre: h, source, distance,
    and the cells at least 0.1 L from the source."""
    ignited, exact, h, far = bench.point_source_case(n)
    return h, ignited, exact * SPEED, far


def max_relative_error(times, exact, mask):
    return float(np.max(np.abs(times[mask] - exact[mask]) / exact[mask]))


def flat_error(n: int, method: str) -> float:
    return bench.spread_accuracy(n, method).max_error


def test_moore_reproduces_the_octagon_metric():
    # max(|dx|, |dy|) + (sqrt 2 - 1) min(|dx|, |dy|) overshoots by 8.24% at 22.5 degrees.
    assert flat_error(128, "moore") == pytest.approx(0.0824, abs=0.001)


def test_von_neumann_reproduces_the_diamond_metric():
    assert flat_error(128, "von_neumann") == pytest.approx(np.sqrt(2) - 1, abs=0.002)


def test_eikonal_converges_and_beats_scikit_fmm():
    errors = {n: flat_error(n, "eikonal") for n in (128, 256, 512)}
    assert errors[256] <= 0.010
    assert errors[512] <= 0.006
    assert errors[512] < errors[256] < errors[128]
    for n in (256, 512):
        assert errors[n] <= flat_error(n, "skfmm")  # scikit-fmm's order-2 travel time


def factored_error(n: int, case: str) -> float:
    """Max relative error of the point source solved as an ignition point (factored)."""
    h, _, _, far = point_source(n)
    speed, exact = bench.case_fields(case, n)
    centre = (n // 2 + 0.5) * h
    times = arrival_times(speed, None, h, points=[[centre, centre]])
    return max_relative_error(times, exact, far)


def test_a_factored_point_source_is_exact_on_a_uniform_sheet():
    for n in (64, 256):
        assert factored_error(n, "uniform") <= 1e-12


def test_a_factored_point_source_converges_at_second_order_in_a_speed_gradient():
    # v = 0.25 .. 0.75 m/s across the sheet: curved rays, exact arccosh times.
    errors = {n: factored_error(n, "gradient") for n in (128, 256, 512)}
    assert errors[128] / errors[256] >= 3.0  # second order: 4x per halving of h
    assert errors[256] / errors[512] >= 3.0
    for n in (256, 512):  # at least as accurate as scikit-fmm's best set-up
        sk, _ = bench.skfmm_times(n, 2, "disk", "gradient")
        _, exact = bench.case_fields("gradient", n)
        assert errors[n] <= max_relative_error(sk, exact, point_source(n)[3])


def test_eikonal_follows_a_sheet_bent_into_a_cylinder():
    n, radius = 256, 0.35
    h, ignited, distance, far = point_source(n)
    rows, cols = np.mgrid[0:n, 0:n]
    x, y = (cols + 0.5) * h - 0.5, (rows + 0.5) * h
    angle = x / radius
    surface = np.stack([radius * np.sin(angle), y, radius * (1 - np.cos(angle))], axis=-1)
    assert np.ptp(surface[..., 2]) > 0.25  # really bent
    times = arrival_times(np.full((n, n), SPEED), ignited, h, surface=surface)
    # Geodesics on a cylinder are straight lines once unrolled: the flat distance.
    assert max_relative_error(times, distance / SPEED, far) <= 0.010


def test_speed_is_clamped_never_negative_or_nan():
    base = np.full(6, 2.0)
    grad2 = np.array([0.0, 0.25, 0.5, 1.0, 1e30, np.inf])
    speed = spread_speed(base, 2.0, np.minimum(grad2, 1e12))
    assert np.all(np.isfinite(speed)) and np.all(speed >= 0)
    np.testing.assert_allclose(speed, [2.0, 1.0, 0.0, 0.0, 0.0, 0.0])
    on_edge = np.array([[[1.0, 0.0, 0.0]]])
    rest = np.array([[[0.0, 0.0, 1.0]]])
    assert np.isfinite(slope_squared(on_edge, rest)).all()
    assert spread_speed(np.array([2.0]), 0.0, slope_squared(on_edge, rest)[0]) == 2.0


def test_a_stalled_band_stops_the_fire():
    n = 64
    speed = np.full((n, n), SPEED)
    speed[:, 40:44] = spread_speed(speed[:, 40:44], 4.0, np.full((n, 4), 0.3))  # Cv grad^2 >= 1
    ignited = np.zeros((n, n), bool)
    ignited[32, 10] = True
    times = arrival_times(speed, ignited, 1.0 / n)
    assert np.isfinite(times[:, :40]).all()
    assert np.isinf(times[:, 40:]).all()


def test_line_source_matches_the_distance_to_the_segment(small_config):
    config = small_config("spread-lines", cells=128, steps=400,
                          extra=["sheet.material.grain.amplitude=0", "ignition.points=[]"])
    result = simulate(config)
    grid = result.model.grid
    times = grid.unpad(result.state.front.arrival)
    segment = np.array(config.ignition.lines[0].start), np.array(config.ignition.lines[0].end)
    rest = grid.flat_centres()[..., :2]
    span = segment[1] - segment[0]
    along = np.clip((rest - segment[0]) @ span / (span @ span), 0, 1)
    distance = np.linalg.norm(rest - segment[0] - along[..., None] * span, axis=-1)
    exact = distance / (config.sheet.material.V0 * config.sheet.side / 128)
    far = (distance >= 0.1 * config.sheet.side) & np.isfinite(times)
    assert far.sum() > 1000
    assert max_relative_error(times, exact, far) <= 0.01


def centred_circle(small_config, cells, dt, steps):
    x = (cells // 2 + 0.5) / cells  # a cell centre
    return small_config("spread-circle", cells=cells, steps=steps,
                        extra=[f"dt={dt}", f"ignition.points.0.x={x}", f"ignition.points.0.y={x}"])


def test_stepped_front_matches_the_static_solver(small_config):
    config = centred_circle(small_config, 64, 0.05, 120)
    result = simulate(config)
    grid = result.model.grid
    stepped = grid.unpad(result.state.front.arrival)
    ignited = grid.unpad(result.state.front.ignited)
    speed = np.full((64, 64), config.sheet.material.V0 * config.sheet.side / 128)
    point = config.ignition.points[0]
    static = arrival_times(speed, None, grid.spacing, points=[[point.x, point.y]])
    assert np.array_equal(ignited, static <= result.state.time)
    assert np.max(np.abs(stepped[ignited] - static[ignited])) <= config.dt
    assert np.max(np.abs(stepped[ignited] - static[ignited])) <= 1e-6
    # A point on a uniform flat sheet: the factored front is exact, stepped as well.
    _, _, _, far = point_source(64)
    exact = np.linalg.norm(grid.flat_centres()[..., :2] - [point.x, point.y], axis=-1) / speed
    assert np.max(np.abs(stepped - exact)[ignited & far]) <= 1e-9


def test_halving_dt_does_not_move_the_front(small_config):
    coarse = simulate(centred_circle(small_config, 64, 0.1, 40))
    fine = simulate(centred_circle(small_config, 64, 0.05, 80))
    grid = coarse.model.grid
    a, b = (grid.unpad(r.state.front.arrival) for r in (coarse, fine))
    burnt = grid.unpad(coarse.state.front.ignited)
    assert np.array_equal(burnt, grid.unpad(fine.state.front.ignited))
    assert np.max(np.abs(a[burnt] - b[burnt])) <= 0.05


def test_delayed_point_ignites_at_its_start_time(small_config):
    config = small_config("spread-circle", cells=64, steps=90,
                          extra=["ignition.points.0.time=1.5", "ignition.points.0.x=0.3"])
    result = simulate(config)
    grid = result.model.grid
    times = grid.unpad(result.state.front.arrival)
    assert np.nanmin(np.where(np.isfinite(times), times, np.nan)) >= 1.5
    before = result.times < 1.5 - 1e-9
    assert before.sum() > 5 and (result.metrics["ignited_fraction"][before] == 0.0).all()
    assert result.metrics["ignited_fraction"][-1] > 0.0


def test_cells_burn_out_in_order_of_arrival_on_a_curling_grainy_sheet(small_config):
    """Burn-out takes the first of the burning cells (kept in order of arrival); on a
    sheet that curls under a grainy fire that is still exactly ``T + burn_duration``."""
    result = simulate(small_config("paper", cells=48, steps=240))
    grid, state = result.model.grid, result.state
    times = grid.unpad(state.front.arrival)
    code = grid.unpad(state.cells.state)
    ignited = grid.unpad(state.front.ignited)
    duration, now = result.model.burn_duration, state.time
    assert result.metrics["lift"][-1] > 1e-3 and (code == BURNT).any()
    assert np.array_equal(code == BURNT, ignited & (times + duration <= now))
    assert np.array_equal(code == BURNING, ignited & (times + duration > now))
    order = state.front.arrival[state.cells.order[:state.cells.ignited_count]]
    assert (np.diff(order) >= 0).all()


@pytest.mark.parametrize("dt", [0.05, 0.013, 0.6])
def test_each_cell_burns_its_burn_duration_summed_over_the_steps(dt):
    """The time each cell burned within each step, summed over the steps, is its whole
    burn, ``burn_duration``, for cells that catch fire and burn out mid-step, and within
    one step (``dt`` 0.6 s against 0.37 s): never more than the step, never outside it."""
    grid = Grid(8, 8, 0.01)
    rng = np.random.default_rng(3)
    arrival = grid.pad(rng.uniform(0.0, 1.0, (8, 8)), np.inf)
    cells, burned = Cells.unburnt(grid), np.zeros(arrival.size)
    duration, steps = 0.37, int(np.ceil(1.5 / dt))
    for k in range(1, steps + 1):
        now = k * dt
        new = np.flatnonzero((arrival > now - dt) & (arrival <= now))
        ignite(cells, new, arrival)
        burnt = burn_out(cells, arrival, duration, now)
        step = burnt_within_step(cells, burnt, arrival, duration, now, dt)
        assert ((step.duration > 0.0) & (step.duration <= dt + 1e-12)).all()
        np.add.at(burned, step.index, step.duration)
    assert cells.burnt_count == grid.size
    np.testing.assert_allclose(burned[np.isfinite(arrival)], duration, rtol=1e-12)


def test_cell_states_follow_the_arrival_times(small_config):
    result = simulate(small_config("spread-circle", cells=48, steps=150))
    grid, state = result.model.grid, result.state
    times = grid.unpad(state.front.arrival)
    code = grid.unpad(state.cells.state)
    duration = result.model.burn_duration
    now = state.time
    ignited = grid.unpad(state.front.ignited)
    assert np.array_equal(code == UNBURNT, ~ignited)
    assert np.array_equal(code == BURNT, ignited & (times + duration <= now))
    assert np.array_equal(code == BURNING, ignited & (times + duration > now))
    assert (code == BURNT).sum() == state.cells.burnt_count
    # The fringe is exactly the burning cells with an unburnt one among their 4 neighbours
    # (the eikonal stencil), found here by brute force over the whole grid.
    cross = ndimage.generate_binary_structure(2, 1)
    unburnt_near = ndimage.binary_dilation(code == UNBURNT, structure=cross)
    expected = np.flatnonzero((code == BURNING) & unburnt_near)
    found = fringe(state.cells, state.front.band, result.model.kernel.offsets)
    rows, cols = grid.from_padded_index(found)
    assert np.array_equal(np.sort(rows * grid.cols + cols), expected)
    assert expected.size > 0


def test_grain_is_seeded_and_sized():
    def draw(seed, amplitude=0.2):
        return base_speed(3.5, 1.0, (128, 128), 1 / 128, amplitude, 0.03,
                          np.random.default_rng(seed))

    assert np.array_equal(draw(3), draw(3))
    assert not np.array_equal(draw(3), draw(4))
    relative = draw(3) / (3.5 / 128) - 1
    assert relative.std() == pytest.approx(0.2, rel=0.05)
    assert abs(relative.mean()) < 0.05
    assert np.ptp(draw(3, amplitude=0.0)) == 0.0


def test_grainy_fronts_are_ragged_but_reproducible(small_config):
    extra = ["sheet.material.grain.amplitude=0.3"]
    a = simulate(small_config("spread-circle", cells=64, steps=60, extra=extra))
    b = simulate(small_config("spread-circle", cells=64, steps=60, extra=extra))
    c = simulate(small_config("spread-circle", cells=64, steps=60, extra=extra + ["seed=9"]))
    arrival = [r.model.grid.unpad(r.state.front.arrival) for r in (a, b, c)]
    assert np.array_equal(arrival[0], arrival[1])
    assert not np.array_equal(arrival[0], arrival[2])


def test_mask_image_ignites_its_white_pixels(tmp_path, small_config):
    from PIL import Image

    image = np.zeros((40, 40), np.uint8)
    image[:10, 30:] = 255  # top-right corner of the picture = far right corner of the sheet
    path = tmp_path / "mask.png"
    Image.fromarray(image).save(path)
    config = small_config("spread-circle", cells=32, steps=2, extra=[
        "ignition.points=[]", f"ignition.masks=[{{path = '{path}', time = 0.0}}]"])
    result = simulate(config)
    mask = result.model.sources[0].mask
    assert mask[-1, -1] and not mask[0, 0]  # image top row -> largest y
    rows, cols = np.nonzero(mask)
    assert rows.min() >= 32 * 3 // 4 - 1 and cols.min() >= 32 * 3 // 4 - 1
    ignited = result.model.grid.unpad(result.state.front.ignited)
    assert ignited[mask].all() and not ignited[:16, :16].any()


def test_unreadable_mask_is_a_clear_error(tmp_path, small_config):
    from burnsim.errors import BurnsimError

    bad = tmp_path / "mask.png"
    bad.write_text("not an image")
    config = small_config("spread-circle", cells=16, steps=1, extra=[
        "ignition.points=[]", f"ignition.masks=[{{path = '{bad}'}}]"])
    with pytest.raises(BurnsimError, match="not an image"):
        simulate(config)


def run_with_a_gap(close_at: float, burn_duration: float = 1.0, method: str = "eikonal"):
    """A line fire at x = 0.02 m runs toward a band of cells that cannot burn (V = 0,
    x in [0.15, 0.16] m) until ``close_at`` [s], when the band relents. Returns the
    model, the state, and the time [s] each cell was first seen burning, and burnt."""
    from burnsim.config.files import validate
    from burnsim.run.model import build_model
    from burnsim.run.state import initial_state
    from burnsim.run.step import step

    raw = {"name": "gap", "duration": 8.0, "dt": 1 / 30,
           "sheet": {"side": 0.3, "cells": 64,
                     "material": {"V0": 20.0, "burn_duration": burn_duration}},
           "ignition": {"lines": [{"start": [0.02, 0.0], "end": [0.02, 0.3]}]},
           "spread": {"method": method}}
    config = validate(raw, "test")
    model = build_model(config, np.random.default_rng(0))
    state = initial_state(model)
    grid = model.grid
    x = grid.unpad(state.centres)[..., 0]
    gap = grid.to_padded_index(*np.nonzero((x > 0.15) & (x < 0.16)))
    open_slowness = state.slowness[gap].copy()
    state.slowness[gap] = np.inf
    seen = np.full(grid.size, np.inf)
    burnt_at = np.full(grid.size, np.inf)
    for _ in range(model.steps):
        if state.time >= close_at - 1e-9:
            state.slowness[gap] = open_slowness
        step(model, state)
        cells = grid.unpad(state.cells.state).ravel()
        seen = np.where((cells == BURNING) & np.isinf(seen), state.time, seen)
        burnt_at = np.where((cells == BURNT) & np.isinf(burnt_at), state.time, burnt_at)
    return model, state, seen, burnt_at, x.ravel()


@pytest.mark.parametrize("method", ["eikonal", "moore"])
def test_a_front_stalled_past_its_burn_duration_goes_out(method):
    # The front reaches the band at about 2.8 s; its cells there burn out at about 3.8 s.
    model, state, seen, _, x = run_with_a_gap(close_at=5.0, method=method)
    ignited = model.grid.unpad(state.front.ignited).ravel()
    assert ignited[x < 0.15].all()  # everything before the band burnt
    assert not ignited[x > 0.15].any()  # no fire from ash once the band relents


@pytest.mark.parametrize("method", ["eikonal", "moore"])
def test_a_front_that_resumes_never_sets_a_time_in_the_past(method):
    model, state, seen, burnt_at, x = run_with_a_gap(close_at=3.2, method=method)
    grid = model.grid
    arrival = grid.unpad(state.front.arrival).ravel()
    ignited = grid.unpad(state.front.ignited).ravel()
    beyond = ignited & (x > 0.15)
    assert beyond.any() and ignited.all()  # it crossed and burnt the whole sheet
    assert arrival[beyond].min() >= 3.2 - 1e-9  # reached only once the band relented
    # Every burnt cell was seen burning, and burnt for its burn duration (to a step).
    burnt = np.isfinite(burnt_at)
    assert np.isfinite(seen[burnt]).all()
    assert (burnt_at[burnt] - arrival[burnt] >= 1.0 - 1e-9).all()


@pytest.mark.parametrize("method", ["eikonal", "moore", "von_neumann"])
def test_spread_circle_burns_with_every_method(method, small_config):
    config = small_config("spread-circle", cells=32, steps=60,
                          extra=[f'spread.method="{method}"'])
    result = simulate(config)
    ignited = result.metrics["ignited_fraction"]
    assert ignited[-1] > 0.005 and ignited[-1] > 2 * ignited[10]  # it caught and spreads


@pytest.mark.parametrize(("x", "y", "cells"), [(0.5, 0.5, 4), (0.5, 0.51, 2), (0.51, 0.53, 1)])
def test_a_point_seeds_the_cells_that_share_it(x, y, cells):
    from burnsim.fire.grid import Grid
    from burnsim.fire.ignition import touched_cells

    grid = Grid(50, 50, 0.02)  # a corner at (0.5, 0.5), an edge through x = 0.5
    rows, cols = touched_cells(grid, np.array([[x, y], [x, y]]))
    assert len(rows) == cells
    for r, c in zip(rows, cols, strict=True):  # each touched square holds the point
        assert c * 0.02 - 1e-12 <= x <= (c + 1) * 0.02 + 1e-12
        assert r * 0.02 - 1e-12 <= y <= (r + 1) * 0.02 + 1e-12
