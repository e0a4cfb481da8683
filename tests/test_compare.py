"""burnsim compare: metric by metric, from the recordings read back with Rerun's reader."""

import numpy as np
import pytest
from typer.testing import CliRunner

from burnsim import simulate
from burnsim.cli import app
from burnsim.errors import BurnsimError
from burnsim.recording.compare import compare_series
from burnsim.recording.rerun_recorder import RerunRecorder


def test_compare_series_finds_the_largest_difference_and_its_step():
    steps = np.array([0, 10, 20, 30])
    a = {"x": (steps, np.array([1.0, 2.0, 3.0, 4.0])), "only_a": (steps, np.zeros(4))}
    b = {"x": (np.array([0, 10, 20, 40]), np.array([1.0, 2.5, 3.0, 9.0]))}
    rows, only_a, only_b = compare_series(a, b, None, rtol=1e-9)
    (row,) = rows
    assert (row.largest, row.step, row.agree) == (0.5, 10, False)  # step 30/40 not shared
    assert (row.final_a, row.final_b) == (4.0, 9.0)
    assert only_a == ["only_a"] and only_b == []
    loose, _, _ = compare_series(a, b, ["x"], rtol=0.25)  # 0.5 <= 0.25 * 2.5
    assert loose[0].agree
    with pytest.raises(BurnsimError, match="only_a: not in the second recording"):
        compare_series(a, b, ["only_a"], rtol=0.0)


@pytest.fixture(scope="module")
def recordings(tmp_path_factory):
    from burnsim.config.files import load_experiment

    folder = tmp_path_factory.mktemp("compare")
    paths = {}
    for key, extra in (("a", []), ("same", []), ("seed", ["seed=8"])):
        config = load_experiment("spread-lines", ["sheet.cells=48", *extra], steps=120)
        paths[key] = folder / f"{key}.rrd"
        simulate(config, recorder=RerunRecorder(paths[key], config))
    return paths


def test_the_same_run_agrees_and_another_seed_does_not(recordings):
    same = CliRunner().invoke(app, ["compare", str(recordings["a"]), str(recordings["same"])])
    assert same.exit_code == 0, same.output
    assert "burnt_fraction" in same.stdout and "NO" not in same.stdout
    other = CliRunner().invoke(app, ["compare", str(recordings["a"]), str(recordings["seed"]),
                                     "--metric", "ignited_fraction"])
    assert other.exit_code == 1
    (line,) = [row for row in other.stdout.splitlines() if row.startswith("ignited_fraction")]
    assert line.split()[-1] == "NO"
    assert "burnt_fraction" not in other.stdout  # only the metric asked for


def test_bad_compare_input_is_one_clear_error(recordings, tmp_path):
    for args, needle in ((["--metric", "nope"], "--metric nope: not in the first recording"),
                         (["--rtol", "-1"], "--rtol -1.0: must be a finite number >= 0")):
        out = CliRunner().invoke(app, ["compare", str(recordings["a"]),
                                       str(recordings["seed"]), *args])
        assert out.exit_code == 2 and needle in out.stderr and "Traceback" not in out.output
    missing = CliRunner().invoke(app, ["compare", str(recordings["a"]),
                                       str(tmp_path / "none.rrd")])
    assert missing.exit_code == 2 and "no such file" in missing.stderr
