"""Where a recording's bytes go: its ``.rrd`` file, and the live viewers it streams to.

The file is written beside its target and renamed onto it when the run ends (an existing
file is only ever replaced by a recording). Rerun's file sink writes into a pipe that a
thread of ours drains into that file: a write that fails (a full disk, a folder removed)
is an error naming the path, never a writer blocked for good in Rerun's flush. A lock
beside the target, held from the run's start to its end, refuses a second writer.

Live, a run streams over gRPC to a viewer or server while it computes (:class:`Live`):
one spawned here (``spawn``), one already running (``connect``), or a server hosted by
this process for viewers to join (``serve``, with a web viewer). Whatever cannot be
reached is refused before the run starts.
"""

from __future__ import annotations

import itertools
import os
import socket
import threading
import time
from dataclasses import dataclass
from pathlib import Path
from urllib.parse import quote, urlsplit

from burnsim.errors import BurnsimError

#: Bytes read from the pipe at a time.
CHUNK = 1 << 20
#: Seconds to wait for a viewer or server to take connections (a spawned viewer starts).
REACH_TIMEOUT = 10.0
#: Seconds a spawned viewer that listens must stay up to count as started [s].
SPAWN_GRACE = 1.0
#: The default gRPC proxy URL of a Rerun viewer, and its port.
DEFAULT_PORT = 9876
DEFAULT_URL = f"rerun+http://127.0.0.1:{DEFAULT_PORT}/proxy"
#: The default port of the web viewer that ``serve`` hosts.
DEFAULT_WEB_PORT = 9090

#: Numbers the partial files of the recordings of one process.
_PARTIALS = itertools.count()


class RecordingError(BurnsimError):
    """A recording that could not be written, or a viewer that could not be reached."""


def lock_path(path: Path) -> Path:
    """The lock file of a recording at ``path``."""
    return path.with_name(f".{path.name}.lock")


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


class RecordingFile:
    """One recording's file: its lock, its partial file and the thread that fills it.

    :meth:`acquire` takes the lock (a second writer of the same path is refused while the
    first runs; a lock left by a process that died is taken over), :meth:`sink` opens the
    pipe Rerun writes into, :meth:`finish` waits for the last bytes and renames the partial
    onto the target (or removes it), then releases the lock.
    """

    def __init__(self, path: str | Path):
        self.path = Path(path)
        self.partial = self.path.with_name(
            f".{self.path.name}.{os.getpid()}-{next(_PARTIALS)}.partial.rrd")
        self.error: OSError | None = None
        self._locked = False
        self._thread: threading.Thread | None = None

    def check_writable(self) -> None:
        """A RecordingError now if the file cannot be written where it goes."""
        try:
            self.partial.touch()
            self.partial.unlink()
        except OSError as exc:
            raise RecordingError(f"cannot write recording {self.path}: "
                                 f"{exc.strerror or exc}") from None

    def acquire(self) -> None:
        """Take the lock beside the target, or a RecordingError naming the run that holds it."""
        lock = lock_path(self.path)
        for _ in range(2):
            try:
                handle = os.open(lock, os.O_CREAT | os.O_EXCL | os.O_WRONLY, 0o644)
            except FileExistsError:
                try:
                    holder = int(lock.read_text().strip() or "0")
                except (OSError, ValueError):
                    holder = 0
                if holder and holder != os.getpid() and _alive(holder):
                    raise RecordingError(
                        f"{self.path}: another burnsim run (pid {holder}) is writing it; "
                        "wait for it to end, or give another --out") from None
                lock.unlink(missing_ok=True)  # left by a run that died: taken over
                continue
            except OSError as exc:
                raise RecordingError(f"cannot write recording {self.path}: "
                                     f"{exc.strerror or exc}") from None
            os.write(handle, str(os.getpid()).encode())
            os.close(handle)
            self._locked = True
            return
        raise RecordingError(f"{self.path}: its lock {lock} cannot be taken")

    @property
    def locked(self) -> bool:
        return self._locked

    def release(self) -> None:
        if self._locked:
            lock_path(self.path).unlink(missing_ok=True)
            self._locked = False

    def sink(self):
        """A Rerun file sink whose bytes reach the partial file through a pipe."""
        import rerun as rr

        try:
            out = self.partial.open("wb")
        except OSError as exc:
            raise RecordingError(f"cannot write recording {self.path}: "
                                 f"{exc.strerror or exc}") from None
        read_end, write_end = os.pipe()
        self._thread = threading.Thread(target=self._drain, args=(read_end, out),
                                        name=f"burnsim-write-{self.path.name}", daemon=True)
        self._thread.start()
        self._write_end = write_end  # Rerun opens it by its name; ours closes in opened()
        return rr.FileSink(f"/dev/fd/{write_end}")

    def opened(self) -> None:
        """Rerun holds the pipe now: our copy of its write end is closed, so the pipe
        ends when Rerun closes it."""
        os.close(self._write_end)

    def _drain(self, read_end: int, out) -> None:
        """Copy the pipe into the partial file until Rerun closes it. After a failed
        write the rest is read and dropped, so Rerun never blocks on a full pipe."""
        with os.fdopen(read_end, "rb", buffering=0) as source:
            while data := source.read(CHUNK):
                if self.error is None:
                    try:
                        out.write(data)
                    except OSError as exc:
                        self.error = exc
        try:
            out.close()
        except OSError as exc:
            self.error = self.error or exc

    def failure(self) -> RecordingError | None:
        """The error of a failed write so far, naming the path, or None."""
        if self.error is None:
            return None
        return RecordingError(f"cannot write recording {self.path}: "
                              f"{self.error.strerror or self.error}")

    def finish(self, keep: bool) -> None:
        """After Rerun has closed the pipe: wait for the last bytes, then rename the
        partial onto the target when ``keep`` and every write succeeded, else remove it;
        release the lock. A failed write raises its RecordingError."""
        try:
            if self._thread is not None:
                self._thread.join()
            failed = self.failure()
            if failed is not None or not keep:
                self.partial.unlink(missing_ok=True)
                if failed is not None:
                    raise failed
                return
            os.replace(self.partial, self.path)
        finally:
            self.release()


@dataclass(frozen=True)
class Live:
    """Where a run streams while it computes.

    Attributes:
        spawn: start a Rerun viewer here and stream to it.
        connect: the gRPC URL of a running viewer or server (``rerun+http://host:port/proxy``).
        serve: host a gRPC server (and a web viewer) in this process; viewers join it.
        port: the gRPC port of a spawned viewer or of the served server.
        web_port: the port of the served web viewer.
    """

    spawn: bool = False
    connect: str | None = None
    serve: bool = False
    port: int = DEFAULT_PORT
    web_port: int = DEFAULT_WEB_PORT

    def __post_init__(self) -> None:
        chosen = [name for name in ("spawn", "connect", "serve")
                  if getattr(self, name) not in (False, None)]
        if len(chosen) > 1:
            raise RecordingError(" and ".join(f"--{name}" for name in chosen)
                                 + ": give one of them")
        for name in ("port", "web_port"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int) or not 1 <= value < 65536:
                raise RecordingError(f"--{name.replace('_', '-')} {value}: must be a port "
                                     "in [1, 65535]")

    @property
    def wanted(self) -> bool:
        return self.spawn or self.serve or self.connect is not None


def parse_url(url: str) -> tuple[str, int]:
    """The host and port of a Rerun gRPC proxy URL, or a RecordingError saying what a
    URL must look like."""
    parts = urlsplit(url)
    if parts.scheme not in ("rerun", "rerun+http", "rerun+https") or parts.path != "/proxy":
        raise RecordingError(f"--connect {url}: expected rerun+http://HOST:PORT/proxy")
    try:
        port = parts.port or DEFAULT_PORT
    except ValueError:
        raise RecordingError(f"--connect {url}: its port is not a number in [1, 65535]") from None
    return parts.hostname or "127.0.0.1", port


def reachable(host: str, port: int, timeout: float) -> bool:
    """Whether something takes TCP connections at ``host:port`` within ``timeout`` [s]."""
    deadline = time.monotonic() + timeout
    while True:
        try:
            with socket.create_connection((host, port), timeout=1.0):
                return True
        except OSError:
            if time.monotonic() >= deadline:
                return False
            time.sleep(0.1)


def spawn_viewer(port: int):
    """Start a Rerun viewer listening on ``port`` (its own process, left running when
    burnsim ends), or a RecordingError with the viewer's own last words if it does not
    come up within REACH_TIMEOUT."""
    import subprocess
    import sys
    import tempfile

    if sys.platform.startswith("linux") and not any(
            os.environ.get(name) for name in ("DISPLAY", "WAYLAND_DISPLAY", "WAYLAND_SOCKET")):
        raise RecordingError("--spawn: no display here for a viewer (DISPLAY and "
                             "WAYLAND_DISPLAY are unset); use --serve and open its web viewer, "
                             "or --connect to a viewer elsewhere")
    log = tempfile.TemporaryFile()
    try:
        viewer = subprocess.Popen([sys.executable, "-m", "rerun", "--port", str(port)],
                                  stdin=subprocess.DEVNULL, stdout=log, stderr=log,
                                  start_new_session=True)
    except OSError as exc:
        raise RecordingError(f"--spawn: cannot start the Rerun viewer ({exc})") from None
    deadline = time.monotonic() + REACH_TIMEOUT
    while viewer.poll() is None and time.monotonic() < deadline:
        if reachable("127.0.0.1", port, 0.0):
            time.sleep(SPAWN_GRACE)  # a viewer that cannot open its window ends by now
            if viewer.poll() is None:
                return viewer
        time.sleep(0.1)
    if viewer.poll() is None:
        viewer.kill()
    log.seek(0)
    said = [line.strip() for line in log.read().decode(errors="replace").splitlines()
            if line.strip()]
    why = said[-1] if said else f"it did not listen on port {port} within {REACH_TIMEOUT:.0f} s"
    raise RecordingError(f"--spawn: the Rerun viewer did not start: {why[:300]}")


class LiveSession:
    """A live target opened for one or more runs: the URL every run streams to, and what
    this process started for it (a served server, kept until :meth:`close`, with a web
    viewer unless ``web`` is False)."""

    def __init__(self, live: Live, web: bool = True):
        import rerun as rr

        self.live = live
        self.web_url: str | None = None
        self._host = None
        if live.connect is not None:
            host, port = parse_url(live.connect)
            if not reachable(host, port, 2.0):
                raise RecordingError(f"--connect {live.connect}: no Rerun viewer or server "
                                     "answers there (start one with `rerun --serve-grpc`, "
                                     "or use --spawn)")
            self.url = live.connect
        elif live.spawn:
            if reachable("127.0.0.1", live.port, 0.0):
                raise RecordingError(f"--spawn: port {live.port} is taken (is a viewer "
                                     f"already running? then --connect to it)")
            spawn_viewer(live.port)  # its own process: it outlives the run
            self.url = f"rerun+http://127.0.0.1:{live.port}/proxy"
        else:
            if reachable("127.0.0.1", live.port, 0.0):
                raise RecordingError(f"--serve: port {live.port} is taken; give another "
                                     "--port")
            self._host = rr.RecordingStream("burnsim-server")
            self._host.set_sinks(rr.GrpcServerSink(bind_ip="127.0.0.1", port=live.port))
            self.url = f"rerun+http://127.0.0.1:{live.port}/proxy"
            if not reachable("127.0.0.1", live.port, REACH_TIMEOUT):
                raise RecordingError(f"--serve: cannot serve on port {live.port}")
            if not web:
                return
            try:
                rr.serve_web_viewer(web_port=live.web_port, open_browser=False,
                                    connect_to=self.url)
                self.web_url = f"http://127.0.0.1:{live.web_port}/?url={quote(self.url, safe='')}"
            except Exception:  # the port taken, say: the gRPC server still serves
                self.web_url = None

    def sink(self):
        """The gRPC sink a run's stream writes to."""
        import rerun as rr

        return rr.GrpcSink(self.url)

    @property
    def serving(self) -> bool:
        return self._host is not None

    def close(self) -> None:
        """Stop what this process hosts (its server)."""
        if self._host is not None:
            self._host.disconnect()
            self._host = None
