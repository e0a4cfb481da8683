"""Every named experiment is also a smoke test: a short, reduced run stays finite and sane."""

import numpy as np
import pytest

from burnsim import simulate
from burnsim.config.files import experiment_names, load_experiment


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


@pytest.mark.parametrize("name", experiment_names())
def test_every_lattice_scene_configures_the_whole_model(name):
    """Flames as particles heat the lattice (eq. 2), pyrolysis turns its couples (eq. 3,
    beta > 0), the hot sheet rises (eq. 11) and gravity pulls at 9.81 m/s^2."""
    config = load_experiment(name)
    if config.lattice is None:
        pytest.skip("a flat sheet: no lattice, nothing to heat")
    assert config.particles is not None
    assert config.lattice.alpha > 0 and config.lattice.beta > 0 and config.lattice.Cp > 0
    assert config.lattice.buoyancy > 0
    assert np.linalg.norm(config.environment.gravity) == pytest.approx(9.81)


@pytest.mark.slow
def test_a_wheel_ships_the_experiments_and_runs_them(tmp_path):
    """Built and unpacked outside the checkout, the package lists and runs its experiments."""
    import os
    import subprocess
    import sys
    import zipfile
    from pathlib import Path

    root = Path(__file__).parents[1]
    built = subprocess.run([sys.executable, "-m", "pip", "wheel", "-q", "--no-deps", "-w",
                            str(tmp_path / "wheel"), str(root)], capture_output=True, text=True,
                           timeout=300)
    assert built.returncode == 0, built.stderr
    (wheel,) = (tmp_path / "wheel").glob("burnsim-*.whl")
    with zipfile.ZipFile(wheel) as archive:
        assert "burnsim/py.typed" in archive.namelist()  # its types reach a type checker
        archive.extractall(tmp_path / "site")
    env = dict(os.environ, PYTHONPATH=str(tmp_path / "site"), CI="1")
    env.pop("BURNSIM_EXPERIMENTS", None)
    listed = subprocess.run([sys.executable, "-m", "burnsim.cli", "list"], cwd=tmp_path,
                            capture_output=True, text=True, env=env, timeout=120)
    assert listed.returncode == 0, listed.stderr
    assert {"paper", "spread-circle"} <= {line.split()[0] for line in listed.stdout.splitlines()}
    ran = subprocess.run([sys.executable, "-m", "burnsim.cli", "run", "spread-circle",
                          "--no-record", "--steps", "3"], cwd=tmp_path, capture_output=True,
                         text=True, env=env, timeout=120)
    assert ran.returncode == 0, ran.stderr
