"""The wind on the sheet: a flat plate's pressure drag, taken once over the sheet's area, and a
hung curtain that leans until that drag and its weight balance."""

from __future__ import annotations

import math

import numpy as np
import pytest

from burnsim.config.files import load_experiment
from burnsim.run.model import build_model, lattice_solver
from burnsim.run.state import initial_state
from burnsim.run.step import step
from burnsim.shell.forces import add_midsurface_wind, wind_force

AIR_DENSITY, DRAG_COEFFICIENT = 1.204, 1.17  # the schema's defaults: air at 20 C, a flat plate


def curtain(overrides=(), steps=None):
    """The curtain's cloth in a steady wind, its fire never lit (a line at t = 1000 s)."""
    return load_experiment("curtain", ["sheet.cells=32", "ignition.lines.0.time=1000.0",
                                       "environment.wind.gust_amplitude=0.0", *overrides],
                           steps=steps)


@pytest.mark.parametrize("n", [8, 16])
def test_the_drag_summed_over_a_sheet_is_a_flat_plate_s(n):
    """A flat sheet at rest across a wind w takes rho C_d A w^2 / 2 in all, on any lattice."""
    config = curtain([f"lattice.nx={n}", f"lattice.ny={n}"])
    model = build_model(config, np.random.default_rng(0))
    lattice, ls = model.lattice, initial_state(model).lattice
    speed = 2.0
    force, _ = wind_force(ls.positions, ls.velocities, lattice.vertex_area,
                          np.array([0.0, 0.0, speed]), lattice.physics.wind_pressure)
    area = config.sheet.side ** 2
    expected = 0.5 * AIR_DENSITY * DRAG_COEFFICIENT * area * speed**2
    np.testing.assert_allclose(force.sum(axis=0), [0.0, 0.0, expected], rtol=1e-12,
                               atol=1e-15)


def plate_angle(pressure_per_speed2: float, speed: float, weight: float) -> float:
    """The angle [rad] from the vertical at which a hung sheet's weight per area ``weight``
    [Pa] balances the drag across it, ``k (w cos theta)^2 = weight sin theta`` (the normal
    components; the sheet's tension takes the rest, so a uniformly loaded sheet hangs
    straight at this angle)."""
    ratio = pressure_per_speed2 * speed**2 / weight
    return math.asin((math.sqrt(1.0 + 4.0 * ratio**2) - 1.0) / (2.0 * ratio))


@pytest.mark.parametrize("scheme", ["symplectic", "midsurface"])
@pytest.mark.parametrize("speed", [1.0, 2.0])
def test_a_hung_curtain_leans_until_its_wind_and_weight_balance(speed, scheme):
    config = curtain([f"environment.wind.velocity=[0.0, 0.0, {speed}]",
                      f"integrator.scheme='{scheme}'"], steps=300)
    model = build_model(config, np.random.default_rng(0))
    state, solver = initial_state(model), lattice_solver(model)
    _, ny, nx, _ = model.lattice.grid_shape()
    middle = nx // 2
    angles = []
    for k in range(config.total_steps):
        step(model, state, solver)
        if k >= config.total_steps - 60:  # its last 2 s, settled
            mid = state.lattice.positions.reshape(2, ny, nx, 3).mean(axis=0)
            top, bottom = mid[-1, middle], mid[0, middle]
            angles.append(math.atan2(bottom[2] - top[2], top[1] - bottom[1]))
    weight = config.lattice.material.areal_density * 9.81
    expected = plate_angle(0.5 * AIR_DENSITY * DRAG_COEFFICIENT, speed, weight)
    assert math.degrees(np.mean(angles)) == pytest.approx(math.degrees(expected), abs=1.0)
    assert np.ptp(angles) < math.radians(2.0)  # settled, not flapping


def test_the_midsurface_wind_is_the_faces_wind_on_a_flat_sheet():
    """The mid-surface's substeps take the wind at their own shape: on a flat sheet moving
    through it, what they take is what the two faces take together."""
    config = curtain(["lattice.nx=6", "lattice.ny=6"])
    model = build_model(config, np.random.default_rng(0))
    lattice, ls = model.lattice, initial_state(model).lattice
    rng = np.random.default_rng(1)
    velocity = rng.normal(0.0, 0.5, (lattice.couples, 3))
    faces_v = np.concatenate([velocity, velocity])
    wind = np.array([0.3, -0.4, 2.0])
    faces, _ = wind_force(ls.positions, faces_v, lattice.vertex_area, wind,
                          lattice.physics.wind_pressure)
    mid = ls.positions.reshape(2, lattice.couples, 3).mean(axis=0)
    force = np.zeros_like(mid)
    add_midsurface_wind(mid, velocity, lattice.nx + 1, lattice.ny + 1, lattice.couple_area,
                        np.ones(lattice.couples), wind, lattice.physics.wind_pressure, force)
    np.testing.assert_allclose(force, faces.reshape(2, lattice.couples, 3).sum(axis=0),
                               rtol=1e-12, atol=1e-15)


@pytest.mark.slow
@pytest.mark.parametrize("speed", [5.0, 10.0, 20.0])
def test_the_burning_curtain_runs_finite_in_a_strong_wind(speed):
    """The wind taken at the substeps' own shape: the light char the fire leaves follows the
    wind within a fraction of a millisecond and turns within a step, which a wind frozen at
    the step's start pumped to hundreds of m/s (non-finite at 12-18 s). Finite, no couple
    turns over, and at no frame does the cloth pass through itself (its self-contact's
    pairs found as far out as the gusts move it: before, it crossed itself in 60-162 of
    these 300 frames). At 20 m/s a free side edge flaps at up to 10 m/s: held by the
    couples' point contact alone, which leaves the rest neighbours to the springs, it folded
    a cell over its neighbour and through it in one frame of 301 for 4 of seeds 1-12; the
    mesh's near faces and edges keep apart too now (burnsim.shell.fold_contact)."""
    from burnsim import simulate
    from burnsim.run.metrics import sheet_crossings
    from burnsim.run.recorder import Recorder

    class Crossings(Recorder):
        def __init__(self):
            self.found = []

        def frame(self, model, state, metrics):
            self.found.append(sheet_crossings(model, state))

    config = load_experiment("curtain", [
        "sheet.cells=32", f"environment.wind.velocity=[0.0, 0.0, {speed}]",
        "recording.frame_rate=15"], steps=600)
    recorder = Crossings()
    result = simulate(config, recorder=recorder)
    assert all(np.isfinite(v) for v in result.final_metrics().values())
    assert max(result.metrics["inverted_couples"]) == 0
    assert len(recorder.found) >= 300
    assert max(recorder.found) == 0


@pytest.mark.slow
@pytest.mark.parametrize("name", ["paper", "hard-paper", "cloth", "silk"])
def test_every_scene_in_a_hurricane_runs_finite_or_tears_where_and_when_it_says(name):
    """The strongest wind the schema allows (33 m/s), across each sheet from t = 0, with its
    fire, for the whole run at the shipped lattice and dt: it ends finite with no couple
    turned over, or stops where a spring doubles its length (a load past any real sheet's:
    the corner-held cotton at once, 17 N on each corner), never with a non-finite state."""
    from burnsim import simulate
    from burnsim.errors import UnphysicalStateError

    config = load_experiment(name, ["sheet.cells=32", "environment.wind.velocity=[0.0, 0.0, 33.0]"])
    try:
        result = simulate(config)
    except UnphysicalStateError as stop:
        assert "past lattice.tear_strain" in str(stop)
        return
    assert all(np.isfinite(v) for v in result.final_metrics().values())
    assert max(result.metrics["inverted_couples"]) == 0
