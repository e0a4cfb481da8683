"""burnsim compare: metric by metric, from the recordings read back with Rerun's reader."""

import numpy as np
import pytest
from typer.testing import CliRunner

from burnsim import simulate
from burnsim.cli import app
from burnsim.errors import BurnsimError
from burnsim.recording.compare import compare_series
from burnsim.recording.rerun_recorder import RerunRecorder


def test_compare_series_finds_the_largest_difference_and_its_time():
    times = np.array([0.0, 1.0, 2.0, 3.0])
    a = {"x": (times, np.array([1.0, 2.0, 3.0, 4.0])), "only_a": (times, np.zeros(4))}
    b = {"x": (times, np.array([1.0, 2.5, 3.0, 4.0]))}
    rows = compare_series(a, b, None, rtol=1e-9)
    alone, x = rows  # sorted by name
    assert (x.name, x.largest, x.time, x.agree) == ("x", 0.5, 1.0, False)
    assert (x.final_a, x.final_b) == (4.0, 4.0)
    assert alone.name == "only_a" and not alone.agree and "only in the first" in alone.note
    loose = compare_series(a, b, ["x"], rtol=0.25)  # 0.5 <= 0.25 * 2.5
    assert loose[0].agree
    with pytest.raises(BurnsimError, match="only_a: not in the second recording"):
        compare_series(a, b, ["only_a"], rtol=0.0)


def test_runs_are_compared_at_the_same_simulated_times():
    """A run at dt/2 records twice as many steps: step k of one is time k dt, step 2k of
    the other. The same values on the same times agree; by step index they would not."""
    coarse = np.arange(0, 31) / 30.0
    fine = np.arange(0, 61) / 60.0
    rows = compare_series({"r": (coarse, coarse**2)}, {"r": (fine, fine**2)}, None,
                                rtol=1e-12)
    assert rows[0].agree and rows[0].largest == 0.0


def test_a_shorter_run_never_agrees_even_where_both_ran():
    """The first 100 steps of a run equal the shorter run's, but the longer one goes on:
    that metric differs (its last values do), and the span is named."""
    long_times = np.arange(301) / 30.0
    values = np.minimum(long_times, 5.0)
    short = {"m": (long_times[:101], values[:101])}
    rows = compare_series(short, {"m": (long_times, values)}, None, rtol=1e-9)
    assert not rows[0].agree and "recorded to 3.333 s against 10 s" in rows[0].note
    # ... even when the values at the end happen to agree too.
    flat = {"m": (long_times, np.ones(301))}
    rows = compare_series({"m": (long_times[:101], np.ones(101))}, flat, None, 1e-9)
    assert not rows[0].agree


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


@pytest.fixture(scope="module")
def different_runs(tmp_path_factory):
    """spread-circle for 100 and 300 steps, at dt and at dt/2, and spread-lines."""
    from burnsim.config.files import load_experiment

    folder = tmp_path_factory.mktemp("different")
    runs = {"short": ("spread-circle", [], 100), "long": ("spread-circle", [], 300),
            "half_dt": ("spread-circle", ["dt=0.0166666666667"], 600),
            "lines": ("spread-lines", [], 100)}
    paths = {}
    for key, (name, extra, steps) in runs.items():
        config = load_experiment(name, ["sheet.cells=48", *extra], steps=steps)
        paths[key] = folder / f"{key}.rrd"
        simulate(config, recorder=RerunRecorder(paths[key], config))
    return paths


def compare_cli(first, second, *extra):
    return CliRunner().invoke(app, ["compare", str(first), str(second), *extra])


def test_runs_of_different_length_differ_and_say_so(different_runs):
    out = compare_cli(different_runs["short"], different_runs["long"])
    assert out.exit_code == 1, out.output
    lines = out.stdout.splitlines()
    assert lines[0] == "recorded time differs: 3.33333 s against 10 s"
    assert all(line.split()[-1] == "NO" for line in lines[2:7])
    assert "every metric: recorded to 3.333 s against 10 s" in out.stdout


def test_the_same_run_at_half_the_dt_is_compared_at_common_times(different_runs):
    """The front keeps sub-step arrival times, so a flat burn at dt/2 matches at every
    time both recorded; the dt is still named."""
    out = compare_cli(different_runs["long"], different_runs["half_dt"], "--rtol", "1e-6")
    assert out.exit_code == 0, out.output
    assert out.stdout.splitlines()[0] == "dt differs: 0.0333333 s against 0.0166667 s"
    assert "NO" not in out.stdout


def test_another_experiment_is_named_and_a_metric_only_one_holds_is_no(different_runs):
    out = compare_cli(different_runs["short"], different_runs["lines"])
    assert out.exit_code == 1
    assert "experiment differs: spread-circle against spread-lines" in out.stdout
    assert "config differs in: " in out.stdout
    (front,) = [line for line in out.stdout.splitlines() if line.startswith("front_radius ")]
    assert front.split()[-1] == "NO" and front.split()[2] == "-"
    assert "front_radius: only in the first recording" in out.stdout


def test_a_sweep_overlay_is_named_as_one(tmp_path, different_runs):
    done = CliRunner().invoke(app, ["sweep", "spread-circle", "--grid", "sheet.cells=16,24",
                                    "--out", str(tmp_path), "--workers", "1"])
    assert done.exit_code == 0, done.output
    overlay = tmp_path / "sweep.rrd"
    out = compare_cli(different_runs["short"], overlay)
    assert out.exit_code == 2 and "Traceback" not in out.output
    assert "is the metrics overlay of a sweep of 2 runs of spread-circle, not one run" in (
        out.stderr)
    shown = CliRunner().invoke(app, ["inspect", str(overlay)])
    assert shown.exit_code == 0, shown.output
    assert "sweep overlay  2 runs of spread-circle" in shown.stdout
    assert str(tmp_path / "spread-circle-1.rrd") in shown.stdout
