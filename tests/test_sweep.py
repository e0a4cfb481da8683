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


def test_a_bad_value_is_reported_before_anything_runs(tmp_path):
    done = CliRunner().invoke(app, ["sweep", "spread-circle", "--grid", "sheet.cells=16,2",
                                    "--grid", "dt=0.05", "--out", str(tmp_path)])
    assert done.exit_code == 2
    assert "run 1 (sheet.cells=2, dt=0.05)" in done.stderr and "sheet.cells" in done.stderr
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


def test_ctrl_c_cancels_the_pending_runs_and_keeps_the_finished_ones(tmp_path):
    import signal

    sweep_process = subprocess.Popen(
        [sys.executable, "-m", "burnsim.cli", "sweep", "spread-circle", "--grid",
         "sheet.cells=512,513,514,515", "--grid", "dt=0.01", "--out", str(tmp_path),
         "--workers", "1"],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=dict(os.environ, CI="1"))
    for line in sweep_process.stderr:  # the first run has finished: interrupt the second
        if line.startswith("run 1/4 done"):
            sweep_process.send_signal(signal.SIGINT)
            break
    _, stderr = sweep_process.communicate(timeout=120)
    assert sweep_process.returncode == 130, stderr
    assert "interrupted" in stderr and "the rest cancelled" in stderr
    rows = read_table(tmp_path)
    assert 1 <= len(rows) < 4 and all(r["error"] == "" for r in rows)
    assert not (tmp_path / "spread-circle-3.rrd").exists()  # never started
