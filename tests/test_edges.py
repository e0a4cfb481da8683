"""What a user meets at the edges: a full disk, a closed or full standard output, bad
Python calls, a second writer, a run stopped early, values no sheet survives, and the
small frictions of the CLI. Each case has an answer that today's behaviour must give."""

import csv
import os
import re
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

import burnsim
from burnsim.cli import app
from burnsim.config.files import ConfigError
from burnsim.errors import BurnsimError, UnphysicalStateError, UsageError
from burnsim.recording.reader import open_store, read_status, read_summary
from burnsim.recording.rerun_recorder import RerunRecorder

CLI = [sys.executable, "-m", "burnsim.cli"]


def cli(*args, cwd=None, stdout=subprocess.PIPE, timeout=300):
    return subprocess.run([*CLI, *args], stdout=stdout, stderr=subprocess.PIPE, text=True,
                          timeout=timeout, env=dict(os.environ, CI="1"), cwd=cwd)


def one_line_error(stderr: str) -> bool:
    return (len(stderr.strip().splitlines()) == 1 and stderr.startswith("error: ")
            and "Traceback" not in stderr)


# --- a full disk -----------------------------------------------------------------------

class FullDisk:
    """A file whose writes fail with ENOSPC once ``room`` bytes are in it."""

    def __init__(self, handle, room: int):
        self.handle, self.room = handle, room

    def write(self, data: bytes) -> int:
        if self.handle.tell() + len(data) > self.room:
            raise OSError(28, "No space left on device")
        return self.handle.write(data)

    def close(self) -> None:
        self.handle.close()


def test_a_full_disk_stops_the_run_naming_the_path_and_leaves_nothing(tmp_path, monkeypatch,
                                                                      small_config):
    real_open = Path.open

    def full_after_50k(self, mode="r", *args, **kwargs):
        handle = real_open(self, mode, *args, **kwargs)
        return FullDisk(handle, 50_000) if self.name.endswith(".partial.rrd") else handle

    monkeypatch.setattr(Path, "open", full_after_50k)
    config = small_config("spread-circle", cells=64, steps=200)
    path = tmp_path / "full.rrd"
    started = time.monotonic()
    with pytest.raises(BurnsimError, match=f"cannot write recording {path}: No space left"):
        burnsim.simulate(config, recorder=RerunRecorder(path, config))
    assert time.monotonic() - started < 60  # an error, not a writer blocked for good
    assert list(tmp_path.iterdir()) == []  # no partial file, no lock


@pytest.mark.slow
def test_a_full_filesystem_is_one_line_and_exit_2(tmp_path):
    """On a real 1 MiB tmpfs, where Rerun's own file sink blocked for good in its flush."""
    small = tmp_path / "small"
    small.mkdir()
    mounted = subprocess.run(["mount", "-t", "tmpfs", "-o", "size=1M", "tmpfs", str(small)],
                             capture_output=True)
    if mounted.returncode != 0:
        pytest.skip("no tmpfs can be mounted here")
    try:
        done = cli("run", "spread-circle", "--out", str(small / "x.rrd"), timeout=120)
        assert done.returncode == 2
        assert f"error: cannot write recording {small / 'x.rrd'}: No space left" in done.stderr
        assert "Traceback" not in done.stderr and list(small.iterdir()) == []
    finally:
        subprocess.run(["umount", str(small)], capture_output=True)


# --- standard output -------------------------------------------------------------------

@pytest.mark.parametrize("args", [["list"], ["show", "paper"], ["schema"],
                                  ["run", "spread-circle", "--steps", "5", "--no-record"]])
@pytest.mark.slow
def test_a_full_standard_output_is_one_line_and_exit_2(args):
    with open("/dev/full", "w") as full:
        done = cli(*args, stdout=full)
    assert done.returncode == 2
    assert one_line_error(done.stderr.splitlines()[-1] + "\n")
    assert "No space left on device" in done.stderr and "Traceback" not in done.stderr


@pytest.mark.slow
def test_a_reader_that_stops_reading_ends_the_command_quietly():
    listing = subprocess.Popen([*CLI, "schema"], stdout=subprocess.PIPE,
                               stderr=subprocess.PIPE, env=dict(os.environ, CI="1"))
    listing.stdout.readline()
    listing.stdout.close()  # as `| head -1` does
    assert listing.wait(timeout=60) == 0
    assert listing.stderr.read() == b""


# --- the Python API --------------------------------------------------------------------

def test_the_python_api_checks_what_the_cli_checks_and_raises_typed_errors():
    with pytest.raises(ConfigError, match="ignition: required field is missing"):
        burnsim.simulate({"name": "x", "sheet": {"cells": 16}, "duration": 1.0})
    with pytest.raises(UsageError, match="must be a list"):
        burnsim.load_experiment("spread-circle", "sheet.cells=64")
    with pytest.raises(TypeError):  # a UsageError is a TypeError too
        burnsim.simulate("paper")
    config = burnsim.load_experiment("spread-circle", ["sheet.cells=16"])
    for steps in (-1, 0, 10**8):
        with pytest.raises(ConfigError, match="steps"):
            burnsim.simulate(config, steps=steps)
    assert burnsim.simulate({**config.model_dump(mode="json")}, steps=3).steps == 3


@pytest.mark.parametrize("value", ["abc", '"16"', "[16]", "0"])
def test_a_bad_lattice_size_beside_a_material_is_one_line(value):
    done = CliRunner().invoke(app, ["run", "paper", "--no-record", "--set",
                                    f"lattice.nx={value}"])
    assert done.exit_code == 2 and "Traceback" not in done.output
    assert one_line_error(done.stderr) and "lattice.nx = " in done.stderr


def test_a_bad_lattice_size_in_a_file_and_in_an_override_is_one_line(tmp_path):
    text = Path(burnsim.config.files.resolve_path("paper")).read_text()
    path = tmp_path / "bad.toml"
    path.write_text(re.sub(r"(?m)^ny = 16", 'ny = "16"', text))
    done = CliRunner().invoke(app, ["validate", str(path)])
    assert done.exit_code == 2 and "lattice.ny = \"16\"" in done.stderr
    done = CliRunner().invoke(app, ["run", "paper", "--no-record", "--set", "lattice.nx=abc"])
    assert done.exit_code == 2 and one_line_error(done.stderr)


# --- a run stopped early ---------------------------------------------------------------

class StopAt:
    """A progress callback that raises KeyboardInterrupt (Ctrl-C) at step ``at``."""

    def __init__(self, at: int):
        self.at = at

    def __call__(self, k: int, total: int) -> None:
        if k == self.at:
            raise KeyboardInterrupt


def test_a_run_stopped_before_it_recorded_anything_leaves_the_old_file(tmp_path,
                                                                       small_config):
    config = small_config("spread-circle", cells=24, steps=60)
    path = tmp_path / "kept.rrd"
    burnsim.simulate(config, recorder=RerunRecorder(path, config))
    before = path.read_bytes()
    recorder = RerunRecorder(path, config)
    recorder.reserve(replace=True)
    with pytest.raises(KeyboardInterrupt):
        burnsim.simulate(config, recorder=recorder, progress=StopAt(1))
    assert recorder.kept_previous and not recorder.written
    assert path.read_bytes() == before and read_status(open_store(path)) == "complete"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["kept.rrd"]


def test_an_interrupted_recording_says_so_in_inspect(tmp_path, small_config):
    config = small_config("spread-circle", cells=24, steps=60)
    path = tmp_path / "stopped.rrd"
    with pytest.raises(KeyboardInterrupt):
        burnsim.simulate(config, recorder=RerunRecorder(path, config), progress=StopAt(20))
    done = CliRunner().invoke(app, ["inspect", str(path)])
    assert done.exit_code == 0
    assert "status         interrupted at step 20 of 60 (t = 0.667 s)" in done.stdout


@pytest.mark.slow
def test_a_recording_killed_while_written_is_refused_by_compare_in_one_line(tmp_path):
    """A run killed with -9 mid-way: its partial file lacks the run's properties (they
    are sent in the first chunk, which the writer had not flushed yet) and its status."""
    out = tmp_path / "run.rrd"
    running = subprocess.Popen([*CLI, "run", "paper", "--set", "sheet.cells=32", "--out",
                                str(out)], stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
                               env=dict(os.environ, CI="1"))
    copy = tmp_path / "copy.rrd"
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline:
        partial = list(tmp_path.glob(".run.rrd.*.partial.rrd"))
        if partial and partial[0].stat().st_size > 200_000:
            copy.write_bytes(partial[0].read_bytes())
            break
        time.sleep(0.05)
    running.send_signal(signal.SIGKILL)
    running.wait(timeout=60)
    assert copy.exists()
    done = CliRunner().invoke(app, ["compare", str(copy), str(copy)])
    assert done.exit_code == 2 and one_line_error(done.stderr) and "incomplete" in done.stderr
    done = CliRunner().invoke(app, ["inspect", str(copy)])
    assert "incomplete" in done.output and "Traceback" not in done.output


# --- values no sheet survives ----------------------------------------------------------

@pytest.mark.parametrize("setting, field", [
    ("environment.gravity=[0,0,-1e5]", "environment.gravity"),
    ("environment.wind={velocity=[0,0,100]}", "environment.wind.velocity"),
])
def test_unphysical_gravity_and_wind_are_refused(setting, field):
    done = CliRunner().invoke(app, ["run", "curtain", "--no-record", "--set", setting])
    assert done.exit_code == 2 and field in done.stderr and "must be at most" in done.stderr


def test_a_spring_stretched_past_the_tear_strain_stops_the_run_with_where_and_when(
        small_config):
    config = small_config("cloth", cells=32, steps=60, extra=[
        "lattice.nx=6", "lattice.ny=6", "lattice.tear_strain=0.0005"])
    with pytest.raises(UnphysicalStateError, match=r"past lattice.tear_strain = 0.0005 at "
                                                   r"step \d+ \(t = .* s\), spring \d+ at \("
                                                   r".* m, its rest length .* m \(\d+% of its "
                                                   r"first\)"):
        burnsim.simulate(config)
    done = CliRunner().invoke(app, ["run", "cloth", "--no-record", "--steps", "60", "--set",
                                    "lattice.tear_strain=0.0005"])
    assert done.exit_code == 3 and "tear_strain" in done.stderr


def test_an_implicit_solve_that_does_not_converge_stops_the_run(small_config):
    config = small_config("cloth", cells=32, steps=5, extra=[
        "lattice.nx=6", "lattice.ny=6", 'integrator.scheme="implicit"',
        "integrator.max_iterations=1", "integrator.tolerance=1e-300"])
    with pytest.raises(UnphysicalStateError, match="the implicit solve did not converge"):
        burnsim.simulate(config)


# --- the CLI's frictions ---------------------------------------------------------------

def test_set_steps_replaces_a_files_duration_and_sweep_takes_set_and_steps(tmp_path):
    assert burnsim.load_experiment("paper", ["steps=60"]).total_steps == 60
    assert burnsim.load_experiment("spread-circle", ["duration=1"]).total_steps == 30
    out = tmp_path / "sweep"
    done = CliRunner().invoke(app, ["sweep", "spread-circle", "--grid", "seed=1",
                                    "--repeat", "3", "--grid",
                                    'spread.method="moore","eikonal"', "--set",
                                    "sheet.cells=16", "--steps", "12", "--out", str(out),
                                    "--workers", "1"])
    assert done.exit_code == 0, done.output
    with (out / "results.csv").open() as handle:
        header = next(csv.reader(handle))
    rows = list(csv.DictReader((out / "results.csv").open()))
    assert header.count("seed") == 1
    assert [int(r["seed"]) for r in rows] == [1, 2, 3, 1, 2, 3]  # the seeds each run took
    assert [r["spread.method"] for r in rows] == ["moore"] * 3 + ["eikonal"] * 3
    summary = read_summary(rows[0]["recording"])
    assert summary.properties["config"]["sheet"]["cells"] == 16
    assert summary.properties["config"]["steps"] == 12


@pytest.mark.slow
def test_a_sweep_killed_after_its_first_run_keeps_its_table_and_is_not_overwritten(tmp_path):
    sweeping = subprocess.Popen([*CLI, "sweep", "spread-circle", "--grid",
                                 "sheet.cells=64,512,512", "--grid", "dt=0.01", "--out",
                                 str(tmp_path), "--workers", "1"],
                                stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True,
                                env=dict(os.environ, CI="1"))
    for line in sweeping.stderr:
        if line.startswith("1/3 done"):
            sweeping.send_signal(signal.SIGKILL)  # no handler runs: only what is on disk
            break
    sweeping.wait(timeout=60)
    rows = list(csv.DictReader((tmp_path / "results.csv").open()))
    assert [r["run"] for r in rows] == ["0"] and Path(rows[0]["recording"]).is_file()
    again = CliRunner().invoke(app, ["sweep", "spread-circle", "--grid", "sheet.cells=16",
                                     "--out", str(tmp_path)])
    assert again.exit_code == 2 and "holds an earlier sweep" in again.stderr


def test_a_mask_of_another_shape_than_the_sheet_is_refused(tmp_path):
    from PIL import Image

    Image.fromarray(np.full((16, 256), 255, np.uint8)).save(tmp_path / "wide.png")
    text = (Path(burnsim.config.files.resolve_path("spread-circle")).read_text()
            .replace("[[ignition.points]]", "[[ignition.masks]]\npath = 'wide.png'\n"
                                            "[[ignition.points]]", 1))
    (tmp_path / "wide.toml").write_text(text)
    done = CliRunner().invoke(app, ["validate", str(tmp_path / "wide.toml")])
    assert done.exit_code == 2
    assert "256 x 16 pixels" in done.stderr and "stretched" in done.stderr


def test_runs_without_metrics_compare_their_true_recorded_time(tmp_path):
    for name, steps in (("a", 30), ("b", 60)):
        assert CliRunner().invoke(app, [
            "run", "spread-circle", "--set", "sheet.cells=16", "--set",
            "recording.metrics=false", "--steps", str(steps), "--out",
            str(tmp_path / f"{name}.rrd")]).exit_code == 0
    done = CliRunner().invoke(app, ["compare", str(tmp_path / "a.rrd"),
                                    str(tmp_path / "b.rrd")])
    assert "recorded time differs: 1 s against 2 s" in done.stdout


def test_strain_maxima_are_of_the_absolute_strain_as_their_mean_and_p95(small_config):
    from burnsim.run.metrics import lattice_strain
    from burnsim.run.model import build_model
    from burnsim.run.state import initial_state

    config = small_config("cloth", cells=32, steps=1, extra=["lattice.nx=6", "lattice.ny=6"])
    rng = np.random.default_rng(0)
    model = build_model(config, rng)
    state = initial_state(model, rng)
    centre = state.lattice.positions.mean(axis=0)
    state.lattice.positions[:] = centre + 0.9 * (state.lattice.positions - centre)
    strain = lattice_strain(model.lattice, state.lattice)  # every spring 10% shorter
    for prefix in ("", "sheet_"):
        assert strain[f"{prefix}strain_max"] == pytest.approx(0.1, rel=1e-6)
        assert strain[f"{prefix}strain_max"] >= strain[f"{prefix}strain_p95"]
    assert strain["corner_strain_max"] == pytest.approx(0.1, rel=1e-6)


def test_the_progress_bar_draws_on_stderr_beside_the_messages():
    from burnsim.cli.base import progress_bar

    bar, _ = progress_bar(10)
    assert bar.console.stderr


def test_a_first_run_says_the_kernels_compile_and_a_slow_build_is_not_silent(monkeypatch):
    import burnsim.cli.base as base
    import burnsim.cli.commands as commands
    import burnsim.run.simulate as simulate

    build = simulate.build_model

    def slow_build(*args):  # a build of some seconds, as a large sheet's
        time.sleep(0.3)
        return build(*args)

    monkeypatch.setattr(simulate, "build_model", slow_build)
    monkeypatch.setattr(commands, "kernels_cached", lambda: False)
    monkeypatch.setattr(base, "PROGRESS_EVERY", 0.05)
    done = CliRunner().invoke(app, ["run", "paper", "--no-record", "--steps", "3",
                                    "--set", "sheet.cells=64"])
    assert done.exit_code == 0, done.output
    assert "compiling kernels (first run only)" in done.stderr
    assert "building the model (" in done.stderr  # a line while it builds
    assert base.kernels_cached()  # the runs so far filled the cache beside the package
