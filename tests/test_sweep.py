"""Sweeps: the product of the grids, each run to its own recording and one table row
whose metrics are those of the same run done alone; on a local pool and on a real
Dask scheduler alike; an invalid variant refused before anything runs."""

from __future__ import annotations

import csv
import os
import subprocess
import sys

import pytest
from typer.testing import CliRunner

from burnsim.cli import app
from burnsim.config.files import load_experiment
from burnsim.recording.reader import open_store, read_summary
from burnsim.run.simulate import simulate

GRID = ["--grid", "sheet.cells=16,24", "--grid", "sheet.material.V0=2.0,5.0"]
BASE = ["spread-circle", *GRID]


def sweep(out, *extra):
    return CliRunner().invoke(app, ["sweep", *BASE, "--out", str(out), *extra])


def read_table(out):
    with (out / "results.csv").open() as handle:
        return list(csv.DictReader(handle))


def comparable(rows):
    """The table without what depends on where and how fast it ran."""
    return [{k: v for k, v in row.items() if k not in ("wall_time_s", "steps_per_s",
                                                        "recording")} for row in rows]


def test_a_local_sweep_equals_its_runs_done_one_by_one(tmp_path):
    done = sweep(tmp_path, "--workers", "2")
    assert done.exit_code == 0, done.output
    rows = read_table(tmp_path)
    assert len(rows) == 4 and len(list(tmp_path.glob("spread-circle-*.rrd"))) == 4
    seen = set()
    for row in rows:
        overrides = [f"sheet.cells={row['sheet.cells']}",
                     f"sheet.material.V0={row['sheet.material.V0']}"]
        seen.add(tuple(overrides))
        alone = simulate(load_experiment("spread-circle", overrides)).final_metrics()
        for name, value in alone.items():
            assert float(row[name]) == value, (overrides, name)
        assert read_summary(row["recording"]).final_metrics == pytest.approx(alone)
        assert row["error"] == ""
    assert len(seen) == 4  # the whole product, each point once
    # The overlay recording holds every run's series of every metric.
    entities = open_store(tmp_path / "sweep.rrd").schema().entity_paths()
    assert {f"/metrics/burnt_fraction/run-{k}" for k in range(4)} <= set(entities)


def test_repeats_take_successive_seeds(tmp_path):
    done = CliRunner().invoke(app, ["sweep", "spread-lines", "--grid", "sheet.cells=16",
                                    "--repeat", "2", "--out", str(tmp_path), "--workers", "1"])
    assert done.exit_code == 0, done.output
    rows = read_table(tmp_path)
    base = load_experiment("spread-lines").seed
    assert [int(r["seed"]) for r in rows] == [base, base + 1]
    assert rows[0]["burnt_fraction"] != rows[1]["burnt_fraction"]  # grainy paper: seeds differ


def test_a_bad_value_is_reported_before_anything_runs_under_its_own_index(tmp_path):
    done = CliRunner().invoke(app, ["sweep", "spread-circle", "--grid", "sheet.cells=16,2,4",
                                    "--grid", "dt=0.05", "--out", str(tmp_path)])
    assert done.exit_code == 2
    seed = load_experiment("spread-circle").seed
    for index, cells in ((1, 2), (2, 4)):  # each failure under its own place in the sweep
        assert (f"run {index} (sheet.cells={cells}, dt=0.05; repeat 0, seed {seed}): "
                f"sheet.cells = {cells}") in done.stderr
    assert "Traceback" not in done.output
    assert not list(tmp_path.glob("*.rrd")) and not (tmp_path / "results.csv").exists()


def test_a_failed_run_is_a_row_with_its_error(tmp_path, monkeypatch):
    import importlib

    from burnsim.errors import NonFiniteStateError

    simulate_module = importlib.import_module("burnsim.run.simulate")  # the module

    real = simulate_module.simulate

    def failing(config, **kwargs):
        if config.sheet.cells == 24 and config.sheet.material.V0 == 5.0:
            raise NonFiniteStateError("lattice velocity", 3, 0.1, "at vertex 0")
        return real(config, **kwargs)

    monkeypatch.setattr(simulate_module, "simulate", failing)
    done = sweep(tmp_path, "--workers", "1")  # in this process, so the patch holds
    assert done.exit_code == 1
    rows = read_table(tmp_path)
    errors = [r["error"] for r in rows]
    assert sum(bool(e) for e in errors) == 1 and "non-finite at step 3" in "".join(errors)
    assert sum(bool(r["recording"]) for r in rows) == 3


@pytest.mark.slow
def test_a_sweep_on_a_dask_scheduler_gives_the_same_table(tmp_path):
    pytest.importorskip("distributed")
    local, remote = tmp_path / "local", tmp_path / "remote"
    assert sweep(local, "--workers", "2").exit_code == 0
    env = dict(os.environ, CI="1", DASK_DISTRIBUTED__WORKER__DAEMON="False")
    scheduler = subprocess.Popen(
        [sys.executable, "-m", "distributed.cli.dask_scheduler", "--host", "127.0.0.1",
         "--port", "0", "--no-dashboard", "--scheduler-file", str(tmp_path / "s.json")],
        stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, env=env)
    worker = None
    try:
        address = wait_for_address(tmp_path / "s.json")
        worker = subprocess.Popen(
            [sys.executable, "-m", "distributed.cli.dask_worker", address, "--nworkers", "1",
             "--nthreads", "1", "--no-dashboard", "--host", "127.0.0.1"],
            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, env=env)
        done = sweep(remote, "--scheduler", address)
        assert done.exit_code == 0, done.output
    finally:
        for process in (worker, scheduler):
            if process is not None:
                process.terminate()
                process.wait(timeout=60)
    assert comparable(read_table(remote)) == comparable(read_table(local))
    assert len(list(remote.glob("spread-circle-*.rrd"))) == 4


def wait_for_address(path, timeout=60.0):
    import json
    import time

    deadline = time.time() + timeout
    while time.time() < deadline:
        if path.exists():
            try:
                return json.loads(path.read_text())["address"]
            except (ValueError, KeyError):
                pass
        time.sleep(0.2)
    raise AssertionError("the Dask scheduler did not start")


def table_and_folder_agree(out, rows):
    """Every run recording in the folder has its row, and every row's recording is there."""
    on_disk = {str(p) for p in out.glob("spread-circle-*.rrd")}
    listed = {r["recording"] for r in rows if r["recording"]}
    assert on_disk == listed
    assert not list(out.glob(".*.partial.rrd"))  # no half-written file left behind


@pytest.mark.slow
def test_ctrl_c_cancels_the_pending_runs_and_keeps_the_finished_ones(tmp_path):
    import signal

    sweep_process = subprocess.Popen(
        [sys.executable, "-m", "burnsim.cli", "sweep", "spread-circle", "--grid",
         "sheet.cells=512,513,514,515", "--grid", "dt=0.01", "--out", str(tmp_path),
         "--workers", "1"],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=dict(os.environ, CI="1"))
    for line in sweep_process.stderr:  # the first run has finished: interrupt the second
        if line.startswith("1/4 done"):
            sweep_process.send_signal(signal.SIGINT)
            break
    _, stderr = sweep_process.communicate(timeout=120)
    assert sweep_process.returncode == 130, stderr
    assert "interrupted" in stderr and "the rest cancelled" in stderr
    rows = read_table(tmp_path)
    finished = [r for r in rows if r["error"] == ""]
    stopped = [r for r in rows if r["error"]]
    assert 1 <= len(finished) < 4 and len(rows) <= 4
    assert all(r["error"].startswith("stopped: the sweep was interrupted") for r in stopped)
    table_and_folder_agree(tmp_path, rows)


@pytest.mark.slow
def test_sigterm_stops_the_workers_and_writes_the_finished_rows(tmp_path):
    """As from ``timeout`` or a scheduler: exit 143, the runs not started cancelled, the
    running ones stopped with their recordings so far, no worker left alive."""
    import signal
    import time

    sweep_process = subprocess.Popen(
        [sys.executable, "-m", "burnsim.cli", "sweep", "spread-circle", "--grid",
         "sheet.cells=256,257,1024,1025,1026,1027", "--grid", "dt=0.01", "--out", str(tmp_path),
         "--workers", "2"],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=dict(os.environ, CI="1"),
        start_new_session=True)
    for line in sweep_process.stderr:  # two runs have finished: the 1024s are running
        if line.startswith("2/6 done"):
            time.sleep(1.0)
            sweep_process.send_signal(signal.SIGTERM)
            break
    _, stderr = sweep_process.communicate(timeout=120)
    assert sweep_process.returncode == 143, stderr
    assert "terminated" in stderr and "Traceback" not in stderr
    left = subprocess.run(["pgrep", "-g", str(sweep_process.pid)], capture_output=True,
                          text=True).stdout.split()
    assert left == [], f"worker processes still alive: {left}"
    rows = read_table(tmp_path)
    assert 2 <= len(rows) < 6
    assert sum(r["error"] == "" for r in rows) >= 2
    table_and_folder_agree(tmp_path, rows)
    assert (tmp_path / "sweep.rrd").is_file()


def test_the_seed_can_be_swept(tmp_path):
    done = CliRunner().invoke(app, ["sweep", "spread-lines", "--grid", "sheet.cells=16",
                                    "--grid", "seed=3,8", "--out", str(tmp_path),
                                    "--workers", "1"])
    assert done.exit_code == 0, done.output
    rows = read_table(tmp_path)
    assert [int(r["seed"]) for r in rows] == [3, 8]
    for row in rows:
        alone = simulate(load_experiment("spread-lines", ["sheet.cells=16"],
                                         seed=int(row["seed"]))).final_metrics()
        assert float(row["burnt_fraction"]) == alone["burnt_fraction"]


def test_a_second_sweep_into_the_same_folder_needs_force(tmp_path):
    assert sweep(tmp_path, "--workers", "2").exit_code == 0
    mine = tmp_path / "mine.rrd"  # a file of the user's, no sweep's
    mine.write_bytes(b"x")
    again = CliRunner().invoke(app, ["sweep", "spread-circle", "--grid", "sheet.cells=16",
                                     "--out", str(tmp_path)])
    assert again.exit_code == 2 and "holds an earlier sweep" in again.stderr
    assert len(read_table(tmp_path)) == 4  # untouched
    forced = CliRunner().invoke(app, ["sweep", "spread-circle", "--grid", "sheet.cells=16",
                                      "--out", str(tmp_path), "--force", "--workers", "1"])
    assert forced.exit_code == 0, forced.output
    rows = read_table(tmp_path)
    assert len(rows) == 1
    table_and_folder_agree(tmp_path, rows)  # the old sweep's recordings are gone
    assert mine.read_bytes() == b"x"  # and nothing else


def test_a_refused_sweep_creates_no_folder(tmp_path):
    out = tmp_path / "never"
    done = CliRunner().invoke(app, ["sweep", "spread-circle", "--grid", "sheet.cells=1",
                                    "--out", str(out)])
    assert done.exit_code == 2 and not out.exists()


@pytest.mark.parametrize(("args", "message"), [
    (["--repeat", "0"], "error: --repeat 0: must be at least 1"),
    (["--grid", "sheet.cells=24"],
     "error: --grid: sheet.cells: given by two --grid options; list all its values in one"),
    (["--grid", "seed=1.5"], "seed = 1.5: must be an integer in [0, 2^32)"),
])
def test_bad_sweep_options_are_one_line(tmp_path, args, message):
    done = CliRunner().invoke(app, ["sweep", "spread-circle", "--grid", "sheet.cells=16",
                                    *args, "--out", str(tmp_path / "x")])
    assert done.exit_code == 2 and message in done.stderr, done.output
    assert "Traceback" not in done.output


def test_a_scheduler_address_dask_cannot_read_is_one_line(tmp_path):
    pytest.importorskip("distributed")
    done = CliRunner().invoke(app, ["sweep", "spread-circle", "--grid", "sheet.cells=16",
                                    "--out", str(tmp_path / "x"), "--scheduler",
                                    "http://localhost"])
    assert done.exit_code == 2 and "--scheduler http://localhost: cannot connect" in (
        done.stderr), done.output
    assert not (tmp_path / "x").exists()
