"""Every named experiment is also a smoke test: a short, reduced run stays finite and sane."""

import numpy as np
import pytest

from burnsim import simulate
from burnsim.experiments import experiment_names


@pytest.mark.parametrize("name", experiment_names())
def test_experiment_runs_finite(name, small_config):
    result = simulate(small_config(name, cells=32, steps=60))
    state = result.state
    assert np.isfinite(state.centres).all()
    ignited = state.front.ignited
    assert ignited.any(), "nothing caught fire"
    assert np.isfinite(state.front.arrival[ignited]).all()
    assert (state.front.arrival[ignited] <= state.time + 1e-12).all()
    for name_, values in result.metrics.items():
        assert np.isfinite(values).all(), name_
    fractions = [result.metrics[k] for k in ("burnt_fraction", "burning_fraction",
                                             "ignited_fraction")]
    assert all(((f >= 0) & (f <= 1)).all() for f in fractions)
    np.testing.assert_allclose(fractions[0] + fractions[1], fractions[2])
    assert (np.diff(result.metrics["ignited_fraction"]) >= 0).all()  # fire never un-burns
