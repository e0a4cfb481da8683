"""Recordings read back with Rerun's own reader and CLI: entities, frames, values, properties."""

import importlib
import json
import os
import re
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

from burnsim import simulate
from burnsim.cli import app
from burnsim.config.files import config_json, load_experiment
from burnsim.errors import BurnsimError
from burnsim.fire.cells import BURNING, BURNT
from burnsim.recording.layout import blueprint
from burnsim.recording.reader import (
    open_store,
    read_entities,
    read_frames,
    read_metrics,
    read_properties,
    read_summary,
)
from burnsim.recording.rerun_recorder import RerunRecorder
from burnsim.run.appearance import DisplayMesh, display_cells
from burnsim.run.metrics import LIVE_SPRING
from burnsim.shell.lattice import STRUCTURAL

RERUN = shutil.which("rerun") or str(Path(sys.executable).with_name("rerun"))


def rerun_cli(*args):
    return subprocess.run([RERUN, *args], capture_output=True, text=True, timeout=300,
                          env=dict(os.environ, CI="1"))


def record(config, path):
    return simulate(config, recorder=RerunRecorder(path, config))


@pytest.fixture(scope="module")
def recorded(tmp_path_factory):
    from burnsim.config.files import load_experiment

    config = load_experiment("paper", ["sheet.cells=32", "recording.frame_rate=10"], steps=180)
    path = tmp_path_factory.mktemp("rec") / "paper.rrd"
    return config, record(config, path), path


def test_recording_verifies(recorded):
    _, _, path = recorded
    done = rerun_cli("rrd", "verify", str(path))
    assert done.returncode == 0, done.stderr


def test_recording_holds_the_entities_and_frames(recorded):
    _, result, path = recorded
    store = open_store(path)
    entities = read_entities(store)
    assert {"/sheet/cells", "/sheet/ignition_time", "/sheet/mesh"} <= set(entities)
    assert {f"/metrics/{name}" for name in result.metrics} <= set(entities)
    assert {"/lattice/vertices", "/lattice/springs"} <= set(entities)
    assert "/fire/flames" in entities and "/fire/particles" not in entities  # the default
    steps, times = read_frames(store)
    assert steps.tolist() == result.frame_steps
    np.testing.assert_allclose(times, np.array(result.frame_steps) * result.model.dt,
                               atol=1e-9)


def test_a_process_the_scene_lacks_logs_nothing(tmp_path, small_config):
    path = tmp_path / "flat.rrd"
    record(small_config("spread-circle", cells=24, steps=10), path)
    entities = read_entities(open_store(path))
    assert "/sheet/cells" in entities
    assert not any(e.startswith(("/lattice", "/fire")) for e in entities)


def test_metric_values_equal_the_in_memory_ones(recorded):
    _, result, path = recorded
    series = read_metrics(open_store(path))
    assert set(series) == set(result.metrics)
    for name, (steps, values) in series.items():
        assert steps.tolist() == result.frame_steps
        np.testing.assert_array_equal(values, result.metrics[name])


def test_cells_image_is_the_final_state_seen_from_above_far_edge_on_top(recorded):
    _, result, path = recorded
    table = open_store(path).reader("step", contents="/sheet/cells").to_arrow_table()
    last = table.slice(table.num_rows - 1).to_pylist()[0]
    pixels = np.frombuffer(bytes(last["/sheet/cells:SegmentationImage:buffer"][0]), np.uint8)
    expected = result.model.grid.unpad(result.state.cells.state)  # row 0: y = 0
    np.testing.assert_array_equal(pixels.reshape(expected.shape)[::-1], expected)


def test_properties_hold_the_resolved_config(recorded):
    config, _, path = recorded
    props = read_properties(open_store(path))
    assert props["config"] == json.loads(config_json(config))
    assert props["experiment"] == "paper" and props["seed"] == config.seed
    assert props["rerun_version"].startswith("0.41")


def test_same_seed_compares_equal_other_seed_does_not(tmp_path, small_config):
    config = small_config("paper", cells=24, steps=20)
    other = small_config("paper", cells=24, steps=20, extra=["seed=99"])
    a, b, c = tmp_path / "a.rrd", tmp_path / "b.rrd", tmp_path / "c.rrd"
    record(config, a)
    record(config, b)
    record(other, c)
    same = rerun_cli("rrd", "compare", "--unordered", str(a), str(b))
    assert same.returncode == 0, same.stderr
    assert rerun_cli("rrd", "compare", "--unordered", str(a), str(c)).returncode != 0
    # The blueprint too: its views and containers keep their ids from run to run.
    layouts = [blueprint_items(path) for path in (a, b)]
    assert len(layouts[0]) == count_items(blueprint().root_container)
    assert layouts[0] == layouts[1]


def count_items(item) -> int:
    """Containers and views in a blueprint tree."""
    return 1 + sum(count_items(child) for child in getattr(item, "contents", None) or []
                   if hasattr(child, "id"))


def blueprint_items(path: Path) -> list[str]:
    """The entity paths of the blueprint's views and containers, as Rerun prints them."""
    printed = rerun_cli("rrd", "print", "-v", str(path)).stdout
    return sorted(set(re.findall(r"/(?:view|container)/[0-9a-f-]{36}", printed)))


@pytest.mark.slow
def test_rerun_logs_only_with_verbose(tmp_path):
    env = {k: v for k, v in os.environ.items() if k != "RUST_LOG"}
    stderr = {}
    for flags in ([], ["--verbose"]):
        done = subprocess.run(
            [sys.executable, "-m", "burnsim.cli", "run", "spread-circle", "--force",
             "--out", str(tmp_path / "a.rrd"), "--set", "sheet.cells=16", *flags],
            capture_output=True, text=True, timeout=120, env=dict(env, CI="1"))
        assert done.returncode == 0, done.stderr
        stderr[bool(flags)] = done.stderr
    assert "INFO" not in stderr[False] and "rerun" not in stderr[False]
    assert "INFO" in stderr[True]


def test_inspect_prints_the_summary(recorded):
    config, result, path = recorded
    out = CliRunner().invoke(app, ["inspect", str(path)])
    assert out.exit_code == 0, out.output
    assert f"frames         {len(result.frame_steps)}" in out.stdout
    assert "experiment     paper" in out.stdout
    summary = read_summary(path)
    assert summary.final_metrics == pytest.approx(result.final_metrics())
    assert summary.sim_time == pytest.approx(result.state.time)


def test_inspect_refuses_missing_and_corrupt_files(tmp_path):
    junk = tmp_path / "junk.rrd"
    junk.write_bytes(b"not a recording at all")
    for target, needle in ((tmp_path / "missing.rrd", "no such file"),
                           (junk, "not a readable Rerun recording")):
        out = CliRunner().invoke(app, ["inspect", str(target)])
        assert out.exit_code == 2
        assert needle in out.stderr and "Traceback" not in out.output


def start_long_run(out: Path) -> subprocess.Popen:
    """A paper run far longer than the test, started once it has written 50 kB."""
    proc = subprocess.Popen(
        [sys.executable, "-m", "burnsim.cli", "run", "paper", "--out", str(out), "--force",
         "--set", "sheet.cells=64", "--set", "duration=80000", "--set", "dt=0.05"],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=dict(os.environ, CI="1"))
    deadline = time.time() + 120
    while proc.poll() is None and time.time() < deadline:
        partial = list(out.parent.glob(f".{out.name}.*.partial.rrd"))
        try:
            if partial and partial[0].stat().st_size > 50_000:
                break
        except FileNotFoundError:  # the partial file moved on between the glob and stat
            pass
        time.sleep(0.2)
    return proc


@pytest.mark.slow
@pytest.mark.parametrize(("signum", "code", "word"), [(signal.SIGINT, 130, "interrupted"),
                                                     (signal.SIGTERM, 143, "terminated")])
def test_a_stopped_run_leaves_a_readable_recording(tmp_path, signum, code, word):
    out = tmp_path / "stopped.rrd"
    out.write_bytes(b"an older file")
    proc = start_long_run(out)
    assert out.read_bytes() == b"an older file"  # untouched while the run writes
    proc.send_signal(signum)
    _, stderr = proc.communicate(timeout=120)
    assert proc.returncode == code, stderr
    assert word in stderr and "Traceback" not in stderr
    assert f"the recording so far is in {out}" in stderr
    assert rerun_cli("rrd", "verify", str(out)).returncode == 0
    summary = read_summary(out)
    assert summary.frames > 1 and "burnt_fraction" in summary.final_metrics
    assert not list(tmp_path.glob("*.partial.rrd"))  # nothing left beside it


@pytest.mark.slow
def test_a_second_writer_of_one_new_file_is_refused(tmp_path):
    """Two runs started together into one new file: one writes it, the other is refused
    in one line (exit 2), whichever order they reach it in; nothing is left beside it."""
    out = tmp_path / "shared.rrd"
    command = [sys.executable, "-m", "burnsim.cli", "run", "spread-circle", "--out", str(out),
               "--set", "sheet.cells=48"]
    runs = [subprocess.Popen(command, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                             text=True, env=dict(os.environ, CI="1")) for _ in range(2)]
    outcomes = sorted((run.wait(timeout=120), run.stderr.read()) for run in runs)
    assert [code for code, _ in outcomes] == [0, 2]
    refusal = outcomes[1][1]
    assert "Traceback" not in refusal and len(refusal.strip().splitlines()) == 1
    assert "is writing it" in refusal or "exists" in refusal
    assert rerun_cli("rrd", "verify", str(out)).returncode == 0
    assert read_summary(out).frames > 1
    assert not list(tmp_path.glob(".*.partial.rrd")) and not list(tmp_path.glob(".*.lock"))


def test_a_file_another_live_run_holds_is_refused_even_with_force_and_a_dead_ones_lock_is_not(
        tmp_path, small_config):
    config = small_config("spread-circle", cells=16, steps=5)
    path = tmp_path / "held.rrd"
    holder = subprocess.Popen([sys.executable, "-c", "import time; time.sleep(60)"])
    try:
        (tmp_path / ".held.rrd.lock").write_text(str(holder.pid))
        with pytest.raises(BurnsimError, match=rf"pid {holder.pid}\) is writing it"):
            RerunRecorder(path, config).reserve(replace=True)
    finally:
        holder.kill()
        holder.wait()
    simulate(config, recorder=RerunRecorder(path, config))  # the dead run's lock: taken over
    assert read_summary(path).frames > 1 and not (tmp_path / ".held.rrd.lock").exists()


def test_an_interruption_while_the_file_closes_still_leaves_it_whole(tmp_path,
                                                                      small_config):
    """Ctrl-C or SIGTERM just as a run ends, in the recording's closing flush: the close
    is finished before the interruption goes on, so the file is in place and reads."""
    config = small_config("spread-circle", cells=16, steps=20)
    path = tmp_path / "closing.rrd"
    recorder = RerunRecorder(path, config)
    real_open = recorder.open

    def open_then_trap(run, model):
        real_open(run, model)
        flush, calls = recorder.stream.flush, []

        def interrupted_once(*args, **kwargs):
            if not calls:
                calls.append(1)
                raise KeyboardInterrupt
            return flush(*args, **kwargs)

        recorder.stream.flush = interrupted_once

    recorder.open = open_then_trap
    with pytest.raises(KeyboardInterrupt):
        simulate(config, recorder=recorder)
    assert recorder.written and read_summary(path).frames > 1
    assert not list(tmp_path.glob(".*.partial.rrd"))


def test_a_run_that_fails_before_writing_leaves_the_old_file(tmp_path):
    out = tmp_path / "kept.rrd"
    out.write_bytes(b"an older file")
    result = CliRunner().invoke(app, ["run", "spread-circle", "--out", str(out), "--force",
                                      "--set", "ignition.masks=[{path='missing.png'}]"])
    assert result.exit_code == 2
    assert "recording so far" not in result.stderr
    assert out.read_bytes() == b"an older file"


def test_mesh_loses_the_burnt_blocks(recorded):
    _, result, path = recorded
    reader = open_store(path).reader("step", contents="/sheet/mesh", fill_latest_at=True)
    table = reader.to_arrow_table()
    rows = table.to_pylist()
    first = rows[0]["/sheet/mesh:Mesh3D:triangle_indices"]
    last = rows[-1]["/sheet/mesh:Mesh3D:triangle_indices"]
    options = result.config.recording
    mesh = DisplayMesh.build(result.model, display_cells(
        result.model, options.mesh_cells, options.mesh_per_lattice_cell))
    kept = mesh.kept_triangles(result.model, result.state)
    assert len(first) == len(mesh.triangles)
    assert len(last) == len(kept) < len(first)  # holes where the sheet burnt away
    # Only the vertices the kept triangles use are logged (the rest burnt away).
    colours = rows[-1]["/sheet/mesh:Mesh3D:vertex_colors"]
    positions = rows[-1]["/sheet/mesh:Mesh3D:vertex_positions"]
    assert len(colours) == len(positions) == len(np.unique(np.array(last)))
    assert len(positions) < len(mesh.rest_positions())


@pytest.mark.slow
def test_a_recorded_paper_run_shows_its_flames_and_every_burnt_cell_burning(tmp_path):
    """The whole reduced paper run, recorded at its default frame rate (every other step):
    the particles are in its frames (all of them, with the smoke drawn), and no cell goes
    from unburnt to burnt unseen."""
    path = tmp_path / "paper.rrd"
    config = load_experiment("paper", ["sheet.cells=32", "lattice.nx=8", "lattice.ny=8",
                                       "recording.smoke=true", 'recording.flames="both"'])
    result = record(config, path)
    store = open_store(path)
    table = store.reader("step", contents="/fire/particles").to_arrow_table()
    counts = [len(p) for p in table["/fire/particles:Points3D:positions"].to_pylist()]
    assert max(counts) > 0
    assert result.metrics["particle_count"].tolist() == counts
    cells = store.reader("step", contents="/sheet/cells").to_arrow_table()
    shape = result.model.grid.unpad(result.state.cells.state).shape
    frames = np.stack([np.frombuffer(bytes(b[0]), np.uint8).reshape(shape)[::-1] for b in
                       cells["/sheet/cells:SegmentationImage:buffer"].to_pylist()])
    burnt = frames[-1] == BURNT
    assert burnt.sum() > 50  # the fire burnt through a good part of the sheet
    assert ((frames == BURNING).any(axis=0) | ~burnt).all()  # each was seen burning


def test_particles_are_recorded_when_the_scene_has_them(tmp_path, small_config):
    path = tmp_path / "fire.rrd"
    result = record(small_config("spread-circle", cells=24, steps=60, extra=[
        "particles.emission_rate=50", "recording.smoke=true", 'recording.flames="particles"']),
        path)  # every particle
    assert result.metrics["particle_count"][-1] > 0
    store = open_store(path)
    assert "/fire/particles" in read_entities(store)
    table = store.reader("step", contents="/fire/particles").to_arrow_table()
    last = table.slice(table.num_rows - 1).to_pylist()[0]
    assert len(last["/fire/particles:Points3D:positions"]) == result.metrics[
        "particle_count"][-1]


def test_flames_are_drawn_hot_to_cool_and_smoke_is_faint(tmp_path, small_config):
    """The recorded flames: a glowing particle's colour runs from deep red at the glow
    temperature to yellow-white at birth and it is drawn larger the hotter it is; the
    gas below the glow temperature is small dark smoke, or not drawn at all."""
    from burnsim.recording.layout import particle_bands, particle_style

    colours, radii = particle_style(0.003)
    config = small_config("paper", cells=32, steps=45, extra=[
        "lattice.nx=8", "lattice.ny=8", "recording.frame_rate=30", "recording.smoke=true",
        'recording.flames="particles"'])
    path = tmp_path / "flames.rrd"
    result = record(config, path)
    spec = result.model.particles
    table = open_store(path).reader("step", contents="/fire/particles").to_arrow_table()
    last = table.slice(table.num_rows - 1).to_pylist()[0]
    bands = np.array(last["/fire/particles:Points3D:class_ids"])
    drawn = np.array(last["/fire/particles:Points3D:radii"])
    pool = result.state.particles
    expected = particle_bands(pool.temperature[pool.alive], spec, config.recording)
    np.testing.assert_array_equal(bands, expected)
    np.testing.assert_allclose(drawn, radii[bands])
    flame = np.array(colours[4:], float)  # the 4 smoke bands come first
    assert (np.diff(flame[:, 1]) >= 0).all() and (np.diff(flame[:, 2]) >= 0).all()
    assert tuple(flame[0]) == (140, 20, 0) and min(flame[-1]) >= 200  # red to yellow-white
    assert (np.diff(radii[4:]) > 0).all() and radii[-1] == pytest.approx(0.006)
    assert all(max(c) - min(c) < 10 for c in colours[:4])  # smoke: grey
    assert (radii[:4] < radii[4]).all()  # and smaller than any flame
    hidden = small_config("paper", cells=32, steps=45, extra=[
        "lattice.nx=8", "lattice.ny=8", "recording.smoke=false"])
    assert (particle_bands(pool.temperature[pool.alive], spec, hidden.recording)
            >= 0).sum() == (pool.temperature[pool.alive] >= 798.0).sum()


@pytest.mark.slow
def test_mesh_and_grid_lines_hold_only_what_is_left(tmp_path, small_config):
    # 12 x 12: on 8 x 8 (3.75 cm a spacing) the cloth's char curls tighter than its
    # springs can hold (to an 8 mm radius), and a spring strains past the tear strain
    config = small_config("cloth", cells=32, steps=600, extra=["lattice.nx=12", "lattice.ny=12",
                                                               "recording.frame_rate=5"])
    path = tmp_path / "cloth.rrd"
    result = simulate(config, recorder=RerunRecorder(path, config))
    store = open_store(path)
    table = store.reader("step", contents="/sheet/mesh", fill_latest_at=True).to_arrow_table()
    last = table.slice(table.num_rows - 1).to_pylist()[0]
    positions = np.array(last["/sheet/mesh:Mesh3D:vertex_positions"])
    used = np.unique(np.array(last["/sheet/mesh:Mesh3D:triangle_indices"]).ravel())
    options = config.recording
    mesh = DisplayMesh.build(result.model, display_cells(
        result.model, options.mesh_cells, options.mesh_per_lattice_cell))
    assert len(positions) < len(mesh.rest_positions())  # some of the sheet has burnt away
    np.testing.assert_array_equal(used, np.arange(len(positions)))  # and is not logged
    # The grid lines drawn at the end are the live top structural springs, no more.
    table = store.reader("step", contents="/lattice/springs").to_arrow_table()
    strips = table.slice(table.num_rows - 1).to_pylist()[0][
        "/lattice/springs:LineStrips3D:strips"]
    drawn = {tuple(sorted((tuple(np.round(a, 5)), tuple(np.round(b, 5)))))
             for strip in strips for a, b in zip(strip[:-1], strip[1:], strict=True)}
    lattice = result.model.lattice
    x = result.state.lattice.positions.astype(np.float32).astype(np.float64)
    live = ((lattice.kind == STRUCTURAL) & (lattice.springs[:, 0] >= lattice.couples)
            & (result.state.lattice.spring_weight >= LIVE_SPRING))
    assert 0 < live.sum() < ((lattice.kind == STRUCTURAL)
                             & (lattice.springs[:, 0] >= lattice.couples)).sum()
    expected = {tuple(sorted((tuple(np.round(x[i], 5)), tuple(np.round(x[j], 5)))))
                for i, j in lattice.springs[live]}
    assert drawn == expected


@pytest.mark.skipif(not Path("/proc/self").exists(), reason="needs /proc, where no file can go")
def test_an_unwritable_output_is_one_line_and_no_rerun_warning(tmp_path):
    done = subprocess.run(
        [sys.executable, "-m", "burnsim.cli", "run", "spread-circle", "--out", "/proc/x.rrd",
         "--force", "--set", "sheet.cells=16"],
        capture_output=True, text=True, timeout=120, env=dict(os.environ, CI="1"))
    assert done.returncode == 2
    lines = done.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: cannot write recording /proc/x.rrd")


def test_a_run_that_blows_up_stops_with_where_and_when_and_keeps_its_recording(tmp_path,
                                                                              monkeypatch):
    """A velocity turned infinite at step 10 (no valid config blows up: those that would
    are refused up front) must stop the run at once with exit 3 and one line naming the
    quantity, the step and the time, raise no numpy warning (the suite makes those
    errors), and leave the recording up to there readable."""
    simulate_module = importlib.import_module("burnsim.run.simulate")  # the module, not the fn
    real_step = simulate_module.step

    def blowing_up(model, state, solver):
        if state.step == 10:
            state.lattice.velocities[0] = np.inf
        real_step(model, state, solver)

    monkeypatch.setattr(simulate_module, "step", blowing_up)
    out = tmp_path / "blown.rrd"
    out.write_bytes(b"an older file")  # replaced only by a whole recording
    done = CliRunner().invoke(app, ["run", "paper", "--out", str(out), "--force", "--steps", "60",
                                    "--set", "sheet.cells=32", "--set", "lattice.nx=8",
                                    "--set", "lattice.ny=8"])
    assert done.exit_code == 3, done.output
    errors = [line for line in done.stderr.splitlines() if line.startswith("error:")]
    assert len(errors) == 1 and "became non-finite at step 11 (t = 0.3667 s)" in errors[0]
    assert f"the recording so far is in {out}" in errors[0]
    assert rerun_cli("rrd", "verify", str(out)).returncode == 0
    assert read_summary(out).frames >= 6  # steps 0, 2, ..., 10 at 15 frames/s


def test_a_ctrl_c_inside_a_compiled_kernel_is_an_interruption(tmp_path, monkeypatch):
    """A SIGINT that lands while Numba loads a kernel reaches Python as a SystemError caused
    by the KeyboardInterrupt: the run stops as interrupted (exit 130, its recording kept),
    not with a traceback."""
    simulate_module = importlib.import_module("burnsim.run.simulate")
    real_step = simulate_module.step

    def interrupted_in_a_kernel(model, state, solver):
        if state.step == 6:
            try:
                raise KeyboardInterrupt
            except KeyboardInterrupt as exc:
                raise SystemError("returned a result with an exception set") from exc
        real_step(model, state, solver)

    monkeypatch.setattr(simulate_module, "step", interrupted_in_a_kernel)
    out = tmp_path / "stopped.rrd"
    done = CliRunner().invoke(app, ["run", "paper", "--out", str(out), "--force", "--steps", "60",
                                    "--set", "sheet.cells=32", "--set", "lattice.nx=8",
                                    "--set", "lattice.ny=8"])
    assert done.exit_code == 130, done.output
    assert "interrupted" in done.stderr and "Traceback" not in done.output
    assert rerun_cli("rrd", "verify", str(out)).returncode == 0
    assert read_summary(out).frames >= 3


def test_a_flame_stands_as_tall_as_the_glowing_gas_above_it():
    """Gas rising evenly from a patch of the sheet to 6 cm stands a 6 cm flame over the
    patch and none beside it; each tongue tapers from its base radius to its tip, and goes
    from the birth colour at its base to the glow colour at its tip."""
    from burnsim.recording.layout import flame_ramp
    from burnsim.run.appearance import TONGUE_SIDES, flame_heights, flame_tongues

    rng = np.random.default_rng(3)
    up = np.array([0.0, 0.0, 1.0])
    gas = np.column_stack([rng.uniform(0.10, 0.14, 4000), rng.uniform(0.10, 0.14, 4000),
                           rng.uniform(0.0, 0.06, 4000)])
    bases = np.array([[0.12, 0.12, 0.0], [0.25, 0.25, 0.0]])
    heights = flame_heights(bases, gas, up, reach=0.01)
    assert heights[0] == pytest.approx(0.06, rel=0.03) and heights[1] == 0.0
    points, colours, triangles = flame_tongues(bases[:1], heights[:1], 0.005, up, flame_ramp)
    assert triangles.max() == len(points) - 1
    across = np.linalg.norm(points[:, :2] - bases[0, :2], axis=1)
    assert across[:TONGUE_SIDES] == pytest.approx(0.005) and across[-1] < 1e-6
    assert points[:, 2].min() == 0.0 and points[-1, 2] == pytest.approx(heights[0])
    np.testing.assert_array_equal(colours[0], np.round(flame_ramp(1.0)[0]))
    np.testing.assert_array_equal(colours[-1], np.round(flame_ramp(0.0)[0]))


def test_the_recorded_flames_stand_over_the_burning_sheet(tmp_path, small_config):
    config = small_config("paper", cells=32, steps=90, extra=["lattice.nx=8", "lattice.ny=8"])
    path = tmp_path / "flames.rrd"
    result = record(config, path)
    table = open_store(path).reader("step", contents="/fire/flames").to_arrow_table()
    last = [p for p in table["/fire/flames:Mesh3D:vertex_positions"].to_pylist() if p][-1]
    points = np.asarray(last)
    particles = result.state.particles
    assert len(points) > 0 and particles.alive.any()
    top = particles.position[particles.alive, 2].max()
    assert points[:, 2].max() <= top + 1e-6  # never above the gas that makes it
    sheet = result.state.lattice.positions
    assert (points[:, :2] >= sheet[:, :2].min(axis=0) - 0.02).all()  # over the sheet
    assert (points[:, :2] <= sheet[:, :2].max(axis=0) + 0.02).all()
