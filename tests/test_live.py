"""Live recordings, against a real Rerun server started here: ``burnsim run --connect``,
``--serve`` and ``--spawn``, ``burnsim sweep --connect`` and ``burnsim.record``; what the
server received is read back and compared with the file of the same run."""

import os
import shutil
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

import burnsim
from burnsim.cli import app
from burnsim.recording.reader import (
    open_store,
    read_entities,
    read_metrics,
    read_properties,
    read_status,
)

RERUN = shutil.which("rerun") or str(Path(sys.executable).parent / "rerun")
SMALL = ["--set", "sheet.cells=24", "--steps", "40"]


def free_port() -> int:
    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        return probe.getsockname()[1]


def wait_for_port(port: int, timeout: float = 30.0) -> None:
    deadline = time.time() + timeout
    while time.time() < deadline:
        try:
            with socket.create_connection(("127.0.0.1", port), timeout=0.5):
                return
        except OSError:
            time.sleep(0.1)
    raise AssertionError(f"nothing listens on port {port}")


class Receiver:
    """A Rerun gRPC server (``rerun --serve-grpc``) saving what it receives to a file."""

    def __init__(self, folder: Path):
        self.port = free_port()
        self.url = f"rerun+http://127.0.0.1:{self.port}/proxy"
        self.saved = folder / "received.rrd"
        self.process = subprocess.Popen(
            [RERUN, "--serve-grpc", "--bind", "127.0.0.1", "--port", str(self.port),
             "--save", str(self.saved)], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
            env=dict(os.environ, CI="1", RUST_LOG="off"), start_new_session=True)
        wait_for_port(self.port)

    def signal(self, signum) -> None:
        """To the server and the viewer binary its ``rerun`` script starts."""
        try:
            os.killpg(self.process.pid, signum)
        except ProcessLookupError:
            pass

    def kill(self) -> None:
        self.signal(signal.SIGKILL)
        self.process.wait(timeout=20)

    def stop(self) -> Path:
        time.sleep(1.0)  # what is in flight lands
        self.signal(signal.SIGINT)
        try:
            self.process.wait(timeout=20)
        except subprocess.TimeoutExpired:
            self.kill()
        return self.saved


@pytest.fixture
def receiver(tmp_path):
    server = Receiver(tmp_path)
    yield server
    server.kill()


def assert_same_run(received: Path, recorded: Path) -> None:
    """The live stream holds what the file holds: entities, properties, metrics."""
    live, file = open_store(received), open_store(recorded)
    assert read_entities(live) == read_entities(file)
    assert read_properties(live) == read_properties(file)
    assert read_status(live) == read_status(file) == "complete"
    live_metrics, file_metrics = read_metrics(live), read_metrics(file)
    assert live_metrics.keys() == file_metrics.keys() and "burnt_fraction" in live_metrics
    for name, (steps, values) in file_metrics.items():
        np.testing.assert_array_equal(live_metrics[name][0], steps)
        np.testing.assert_array_equal(live_metrics[name][1], values)


def test_run_connect_streams_the_same_recording_as_its_file(tmp_path, receiver):
    out = tmp_path / "run.rrd"
    done = CliRunner().invoke(app, ["run", "paper", *SMALL, "--set", "lattice.nx=6",
                                    "--set", "lattice.ny=6", "--out", str(out),
                                    "--connect", "--url", receiver.url])
    assert done.exit_code == 0, done.output
    assert f"streamed to {receiver.url}" in done.stdout
    assert_same_run(receiver.stop(), out)


def test_record_from_python_streams_live_without_a_file(tmp_path, receiver):
    config = burnsim.load_experiment("spread-circle", ["sheet.cells=24"], steps=40)
    result = burnsim.record(config, connect=receiver.url)
    assert result.steps == 40 and not list(tmp_path.glob("*.rrd"))[1:]
    burnsim.record(config, tmp_path / "file.rrd")
    assert_same_run(receiver.stop(), tmp_path / "file.rrd")


@pytest.mark.filterwarnings("ignore:RRD file has no footer")
def test_sweep_connect_streams_every_run(tmp_path, receiver):
    out = tmp_path / "sweep"
    done = CliRunner().invoke(app, ["sweep", "spread-circle", "--grid", "sheet.cells=16,24",
                                    "--steps", "20", "--out", str(out), "--workers", "1",
                                    "--connect", "--url", receiver.url])
    assert done.exit_code == 0, done.output
    from rerun.chunk import RrdReader

    received = RrdReader(receiver.stop())
    runs = {entry.recording_id for entry in received.recordings()
            if entry.application_id == "burnsim"}
    assert len(runs) == 2  # two configs, two recordings, side by side in the viewer


@pytest.mark.slow
def test_run_serve_hosts_the_run_until_stopped(tmp_path):
    port, web = free_port(), free_port()
    serving = subprocess.Popen(
        [sys.executable, "-m", "burnsim.cli", "run", "spread-circle", *SMALL, "--serve",
         "--port", str(port), "--web-port", str(web)],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
        env=dict(os.environ, CI="1"), cwd=tmp_path)
    try:
        for line in serving.stderr:
            if line.startswith("serving the run at"):
                break
        assert f"rerun+http://127.0.0.1:{port}/proxy" in line and f"127.0.0.1:{web}" in line
        got = tmp_path / "viewer.rrd"
        # its own server on a free port: a viewer left on the default 9876 cannot stop it
        viewer = subprocess.Popen([RERUN, f"rerun+http://127.0.0.1:{port}/proxy", "--save",
                                   str(got), "--port", str(free_port())], stdout=subprocess.DEVNULL,
                                  stderr=subprocess.DEVNULL, env=dict(os.environ, CI="1"),
                                  start_new_session=True)
        time.sleep(4)
        os.killpg(viewer.pid, signal.SIGINT)
        viewer.wait(timeout=20)
        assert serving.poll() is None  # still serving for viewers
        serving.send_signal(signal.SIGINT)
        assert serving.wait(timeout=30) == 0
    finally:
        serving.kill()
    store = open_store(got)
    assert read_status(store) == "complete"
    steps, _ = read_metrics(store)["burnt_fraction"]
    assert steps[-1] == 40
    assert not list(tmp_path.rglob("*.rrd"))[1:]  # no file but the viewer's: --serve alone


@pytest.mark.parametrize("options", [
    ["--connect", "--url", "rerun+http://127.0.0.1:{closed}/proxy"],
    ["--connect", "--url", "http://127.0.0.1:9876"],
    ["--spawn", "--port", "{closed}"],
    ["--spawn", "--connect"],
])
@pytest.mark.slow
def test_a_viewer_that_cannot_be_reached_is_refused_in_one_line(tmp_path, options):
    closed = free_port()
    options = [o.replace("{closed}", str(closed)) for o in options]
    environment = {k: v for k, v in os.environ.items()
                   if k not in ("DISPLAY", "WAYLAND_DISPLAY", "WAYLAND_SOCKET")}
    done = subprocess.run([sys.executable, "-m", "burnsim.cli", "run", "spread-circle",
                           *SMALL, *options], capture_output=True, text=True, timeout=120,
                          env=dict(environment, CI="1"), cwd=tmp_path)
    assert done.returncode == 2
    assert len(done.stderr.strip().splitlines()) == 1 and "Traceback" not in done.stderr
    assert done.stderr.startswith("error: --")
    assert not list(tmp_path.rglob("*.rrd"))  # refused before anything ran


@pytest.mark.slow
def test_a_viewer_that_goes_away_mid_run_costs_the_run_nothing(tmp_path, receiver):
    out = tmp_path / "run.rrd"
    running = subprocess.Popen(
        [sys.executable, "-m", "burnsim.cli", "run", "spread-circle", "--set",
         "sheet.cells=64", "--steps", "6000", "--out", str(out), "--connect", "--url",
         receiver.url], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
        env=dict(os.environ, CI="1"))
    for line in running.stderr:
        if line.startswith("model built"):
            break
    receiver.kill()  # the viewer is closed as the run starts streaming to it
    _, stderr = running.communicate(timeout=120)
    assert running.returncode == 0, stderr
    assert "stopped taking the run" in stderr and f"the file {out} is whole" in stderr
    assert read_status(open_store(out)) == "complete"


@pytest.mark.slow
def test_record_in_a_notebook_shows_a_viewer_that_reads_the_run(tmp_path, monkeypatch):
    pytest.importorskip("rerun_notebook")
    from rerun import notebook

    shown = []
    monkeypatch.setattr(notebook.Viewer, "display", lambda self, *a, **k: shown.append(self))
    port = free_port()
    config = burnsim.load_experiment("spread-circle", ["sheet.cells=24"], steps=40)
    assert burnsim.record(config, notebook=True, port=port).steps == 40
    assert len(shown) == 1  # the cell's viewer, shown before the run streamed to it
    got = tmp_path / "notebook.rrd"
    viewer = subprocess.Popen([RERUN, f"rerun+http://127.0.0.1:{port}/proxy", "--save",
                               str(got), "--port", str(free_port())],
                              stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                              env=dict(os.environ, CI="1"), start_new_session=True)
    time.sleep(4)  # the run is over: the server still holds it for the viewer
    os.killpg(viewer.pid, signal.SIGINT)
    viewer.wait(timeout=20)
    store = open_store(got)
    assert read_status(store) == "complete" and read_metrics(store)["burnt_fraction"][0][-1] == 40


def test_record_in_a_notebook_without_its_viewer_says_what_to_install(monkeypatch):
    monkeypatch.setitem(sys.modules, "rerun_notebook", None)  # as if not installed
    config = burnsim.load_experiment("spread-circle", ["sheet.cells=16"], steps=5)
    with pytest.raises(burnsim.BurnsimError, match=r'pip install "burnsim\[notebook\]"'):
        burnsim.record(config, notebook=True)
