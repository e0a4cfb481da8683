"""Small lattice scenes for the dynamics tests, built through the real config and model."""

import numpy as np

from burnsim.experiments import validate
from burnsim.model import build_model
from burnsim.sheet import dynamics
from burnsim.state import initial_state

# Table 1 of the paper: mass, Cdamping, Kstructure, Kshear, Kflex (V0 and Cp aside).
TABLE_1 = {
    "fig8-paper": (0.45, 1.7, 0.05, 0.05, 0.05),
    "fig9-cloth": (1.45, 2.5, 0.3, 0.01, 0.04),
    "fig10-hard-paper": (10.45, 1.7, 0.5, 0.01, 0.001),
    "fig11-silk": (6.45, 2.5, 0.01, 0.01, 0.01),
}


def lattice_config(mass=0.45, damping=1.7, k=(0.05, 0.05, 0.05), scale=1.0, n=8, dt=1 / 30,
                   scheme="symplectic", gravity=(0.0, 0.0, 0.0), pins=(), **lattice):
    raw = {
        "name": "lattice-test",
        "steps": 10,
        "dt": dt,
        "sheet": {"side": 0.3, "cells": 16, "material": {"V0": 1.0}},
        "ignition": {"points": [{"x": 0.15, "y": 0.15, "time": 1000.0}]},
        "lattice": {"nx": n, "ny": n, "mass": mass, "Cdamping": damping,
                    "Kstructure": k[0] * scale, "Kshear": k[1] * scale, "Kflex": k[2] * scale,
                    **lattice},
        "integrator": {"scheme": scheme},
        "environment": {"gravity": list(gravity), "pinned_edges": list(pins)},
    }
    return validate(raw, "test")


def lattice_scene(config):
    """Model, state and the integrators' Dynamics of a config."""
    model = build_model(config, np.random.default_rng(0))
    state = initial_state(model)
    return model, state, dynamics(model.lattice, state.lattice)
