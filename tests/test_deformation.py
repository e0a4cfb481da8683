"""The burning sheet deforms: direction of the bend, flatness without it, material loss,
coupling back to the fire, and strain metrics on hand-built lattices."""

import numpy as np
import pytest

from burnsim import simulate
from burnsim.config.files import validate
from burnsim.run import metrics
from burnsim.run.model import build_model
from burnsim.run.state import initial_state
from burnsim.shell import deformation


def burning_sheet(alpha=0.0, beta=0.0, steps=45, cells=32, extra=None, burn_duration=4.0,
                  **lattice):
    raw = {
        "name": "bend", "steps": steps, "dt": 1 / 30,
        "sheet": {"side": 0.3, "cells": cells,
                  "material": {"V0": 20.0, "Cv": 0.0, "burn_duration": burn_duration}},
        "ignition": {"points": [{"x": 0.15, "y": 0.15}]},
        "lattice": {"nx": 8, "ny": 8, "mass": 0.45, "Cdamping": 1.7, "Kstructure": 5.0,
                    "Kshear": 5.0, "Kflex": 5.0, "alpha": alpha, "beta": beta,
                    "heat_source": "flame_points", "burning_faces": "top", **lattice},
        "environment": {"gravity": [0.0, 0.0, 0.0]},
    }
    for key, value in (extra or {}).items():
        raw[key] = value
    return simulate(validate(raw, "test"))


def centre_and_rim(result):
    z = result.model.grid.unpad(result.state.centres)[..., 2]
    n = z.shape[0]
    rim = np.concatenate([z[0], z[-1], z[:, 0], z[:, -1]])
    return z[n // 2 - 2:n // 2 + 2, n // 2 - 2:n // 2 + 2].mean(), rim.mean()


def test_flat_sheet_stays_flat_without_deformation_coefficients():
    result = burning_sheet(alpha=0.0, beta=0.0)
    assert result.metrics["ignited_fraction"][-1] > 0.05  # it did burn
    assert result.metrics["max_out_of_plane"].max() < 1e-12


@pytest.mark.parametrize("sign", [1.0, -1.0])
def test_hotter_top_face_bends_the_sheet_toward_it(sign):
    # A centre point heats most at the centre: the sheet cups toward the hot face.
    result = burning_sheet(alpha=sign * 5e-9, steps=45)
    centre, rim = centre_and_rim(result)
    assert sign * (rim - centre) > 1e-3


def test_deformation_follows_the_face_difference():
    heat = np.array([1.0, 2.0, 3.0, 5.0, 2.0, 3.0])  # bottom layer, then top (3 couples)
    pyro = np.array([0.0, 0.0, 0.0, 1.0, 1.0, 1.0])
    difference = deformation.face_strain_difference(heat, pyro, alpha=0.1, beta=0.01)
    np.testing.assert_allclose(difference, 0.1 * np.array([4.0, 0.0, 0.0]) + 0.01)
    # No hidden cap: a thousand times alpha gives a thousand times the difference.
    np.testing.assert_allclose(deformation.face_strain_difference(heat, 0 * pyro, 100.0, 0.0),
                               [400.0, 0.0, 0.0])
    turn = deformation.turn_angle(difference, np.array([True, False, True]), (0.02, 0.01), 0.5)
    np.testing.assert_allclose(turn, difference * np.array([0.02, 0.01, 0.02]) / 1.0)


def test_bend_grows_while_the_fire_spreads():
    result = burning_sheet(alpha=5e-9, steps=60, extra={"recording": {"frame_rate": 30.0}})
    out = result.metrics["max_out_of_plane"]  # every step: one frame a step
    assert out[:20].mean() < out[20:40].mean() < out[40:60].mean()


def test_burnt_material_leaves_gradually():
    result = burning_sheet(steps=150, burn_duration=1.0, weakening_time=0.5,
                           residual_mass=0.1)
    ls, lattice = result.state.lattice, result.model.lattice
    assert result.metrics["burnt_fraction"][-1] > 0.3
    assert ls.mass.sum() < 0.9 * lattice.vertex_mass.sum()
    assert (ls.mass >= 0.1 * lattice.vertex_mass - 1e-12).all()
    assert (ls.spring_weight < 0.5).any() and (ls.spring_weight >= 0).all()


def test_spring_weights_never_jump():
    raw_steps = []
    for steps in (99, 100):
        raw_steps.append(burning_sheet(steps=steps, burn_duration=1.0,
                                       weakening_time=0.5).state.lattice)
    step_change = np.abs(raw_steps[1].spring_weight - raw_steps[0].spring_weight).max()
    assert 0 < step_change <= 1 - np.exp(-(1 / 30) / 0.5) + 1e-12


def test_deformation_changes_where_the_fire_goes():
    flat = burning_sheet(steps=60, extra={"sheet": {
        "side": 0.3, "cells": 32, "material": {"V0": 20.0, "Cv": 2.0, "burn_duration": 4.0}}})
    # At 4e-8 these soft springs were stretched to 74 times their length (a lattice blown
    # apart, which the tear strain now stops); at 1e-8 the sheet curls 3.4 cm, its springs
    # within 71%.
    bent = burning_sheet(alpha=1e-8, steps=60, extra={"sheet": {
        "side": 0.3, "cells": 32, "material": {"V0": 20.0, "Cv": 2.0, "burn_duration": 4.0}}})
    assert bent.metrics["max_out_of_plane"][-1] > 5e-3
    # Slopes slow the fire (eq. 1): the bent sheet has burnt less.
    assert bent.metrics["ignited_fraction"][-1] < flat.metrics["ignited_fraction"][-1]


def couple_grid(cells, side=0.3):
    """The couples' x, y (cells + 1, cells + 1) [m] and spacing [m] of a square lattice."""
    spacing = side / cells
    xs = np.linspace(0.0, side, cells + 1)
    x, y = np.meshgrid(xs, xs)
    return x, y, spacing


def front_share(distance_inside, spacing):
    """The ignited share of couples ``distance_inside`` [m] inside a front (negative
    ahead of it): one spacing of the couple's cells around it, counted linearly."""
    return np.clip(distance_inside / spacing + 0.5, 0.0, 1.0)


@pytest.mark.parametrize("cells", [8, 16, 32])
def test_the_rotation_line_runs_along_a_straight_front_ahead_of_it_too(cells):
    x, y, spacing = couple_grid(cells)
    # ignited below y = 0.1 m: the front runs along X, so every line does, also at the
    # couples far ahead of it, where the share is zero and has no gradient
    along_y = deformation.axis_along_y(front_share(0.1 - y, spacing), (spacing, spacing))
    assert not along_y.any()
    along_y = deformation.axis_along_y(front_share(0.1 - x, spacing), (spacing, spacing))
    assert along_y.all()


@pytest.mark.parametrize("cells", [16, 32, 64])
def test_about_a_round_fire_as_many_lines_run_along_x_as_along_y(cells):
    # A disc of fire 6 cm in radius, off the lattice's symmetry lines: by symmetry half of the
    # heated ring ahead of it (out to 5 cm) turns about lines along Y. The share's own
    # gradient, zero ahead of the front, put 79 / 91 / 95% there on these lattices.
    x, y, spacing = couple_grid(cells)
    distance = np.hypot(x - 0.137, y - 0.151)
    along_y = deformation.axis_along_y(front_share(0.06 - distance, spacing),
                                       (spacing, spacing))
    ring = (distance > 0.06) & (distance < 0.11)
    assert abs(along_y[ring].mean() - 0.5) < 0.08


def hand_built(scale_x=1.0, corner_only=False):
    raw = {"name": "strain", "steps": 1,
           "sheet": {"side": 0.3, "cells": 16, "material": {"V0": 1.0}},
           "ignition": {"points": [{"x": 0.15, "y": 0.15}]},
           "lattice": {"nx": 8, "ny": 8, "mass": 1.0, "Kstructure": 1.0, "Kshear": 1.0,
                       "Kflex": 1.0, "heat_source": "flame_points"}}
    model = build_model(validate(raw, "test"), np.random.default_rng(0))
    state = initial_state(model)
    x = state.lattice.positions
    if corner_only:  # pull the far corner's last couple outward, nothing else
        far = (x[:, 0] > 0.3 - 1e-9) & (x[:, 1] > 0.3 - 1e-9)
        x[far, 0] += 0.01
    else:
        x[:, 0] *= scale_x
    return model, state


def test_strain_metrics_on_known_stretches():
    model, state = hand_built()
    rest = metrics.strain_statistics(model, state)
    assert rest["strain_max"] == pytest.approx(0.0, abs=1e-12)
    assert rest["overstretched"] == 0.0
    model, state = hand_built(scale_x=1.2)
    lattice = model.lattice
    rest_delta = lattice.rest[lattice.springs[:, 1]] - lattice.rest[lattice.springs[:, 0]]
    along_x = (np.abs(rest_delta[:, 1]) < 1e-12) & (np.abs(rest_delta[:, 0]) > 1e-12)
    diagonal = (np.abs(rest_delta[:, 0]) > 1e-12) & ~along_x
    stretched = metrics.strain_statistics(model, state)
    assert stretched["strain_max"] == pytest.approx(0.2)
    # Along x: exactly 20% (crossed between the faces, with their small rise, nearly);
    # along y and across the faces: none; diagonals (1.2^2 + 1) / 2 under the root: 10.5%.
    assert stretched["overstretched"] == pytest.approx(np.mean(along_x | diagonal))
    assert stretched["corner_strain_max"] == pytest.approx(0.2)
    assert stretched["strain_p95"] == pytest.approx(0.2)


def test_corner_strain_sees_only_the_corners():
    model, state = hand_built(corner_only=True)
    found = metrics.strain_statistics(model, state)
    assert found["corner_strain_max"] > 0.1
    assert 0 < found["overstretched"] < found["corner_overstretched"]
