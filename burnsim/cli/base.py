"""What every ``burnsim`` command shares: exit codes, one-line errors, signals, Rerun's logs."""

from __future__ import annotations

import os
from pathlib import Path
from typing import Annotated

import typer

from burnsim.errors import BurnsimError
from burnsim.recording.sinks import Live

EXIT_DIFFERENT = 1  # compare: the runs differ
EXIT_RUN_FAILED = 1  # sweep: a run failed (its row says why)
EXIT_USER_ERROR = 2
EXIT_NON_FINITE = 3
EXIT_INTERRUPTED = 130
EXIT_TERMINATED = 143


class Terminated(KeyboardInterrupt):
    """SIGTERM (a scheduler, ``timeout``, ``docker stop``): handled like Ctrl-C."""


def terminate(signum, frame) -> None:
    """The SIGTERM handler: raise :class:`Terminated` where the run is."""
    raise Terminated


Verbose = Annotated[bool, typer.Option(
    "--verbose", help="show Rerun's own log lines (from RUST_LOG if set, else info)")]


def rerun_logs(verbose: bool) -> None:
    """Silence Rerun's log lines (its WARN lines would follow burnsim's one-line errors)
    unless ``--verbose`` asks for them. Must run before rerun is imported; an explicit
    ``RUST_LOG`` in the environment is kept either way."""
    os.environ.setdefault("RUST_LOG", "info" if verbose else "off")


def fail(message: str) -> typer.Exit:
    """Print ``message`` to stderr; the caller raises the returned Exit (status 2)."""
    typer.echo(f"error: {message}", err=True)
    return typer.Exit(EXIT_USER_ERROR)


def unwritable(path: Path) -> str | None:
    """Why a file cannot be written at ``path`` (a folder, a missing or read-only folder),
    or None: checked before work whose result goes there."""
    if path.is_dir():
        return "is a folder; give a file's path"
    folder = path.parent if str(path.parent) else Path(".")
    if not folder.is_dir():
        return f"its folder {folder} does not exist"
    if not os.access(folder, os.W_OK):
        return f"its folder {folder} is not writable"
    return None


def progress_bar(total: int, unit: str = "step"):
    """A progress bar on a terminal (rich, transient, on stderr beside burnsim's other
    messages, so that it is erased before the next one) and the callback that advances it."""
    from rich.console import Console
    from rich.progress import BarColumn, Progress, TextColumn, TimeRemainingColumn

    bar = Progress(TextColumn(unit + " {task.completed}/{task.total}"), BarColumn(),
                   TimeRemainingColumn(), transient=True, console=Console(stderr=True))
    task = bar.add_task("run", total=total)
    return bar, lambda k, _total: bar.update(task, completed=k)


#: Seconds between progress lines (off a terminal, and while a model builds).
PROGRESS_EVERY = 5.0


def kernels_cached() -> bool:
    """Whether burnsim's compiled kernels are in Numba's cache beside the package (else
    the first steps compile them, for tens of seconds)."""
    package = Path(__file__).resolve().parents[1]
    return any(package.glob("*/__pycache__/*.nbi"))


class Heartbeat:
    """While the model builds and the first step runs (where the kernels compile), a
    line on stderr every PROGRESS_EVERY seconds saying so, so a long build is never
    silent. :meth:`stop` ends it (at the first step's progress)."""

    def __init__(self, what: str):
        import threading

        self.what = what
        self._stopped = threading.Event()
        self._thread = threading.Thread(target=self._beat, daemon=True)
        self._thread.start()

    def _beat(self) -> None:
        import time

        started = time.perf_counter()
        while not self._stopped.wait(PROGRESS_EVERY):
            typer.echo(f"{self.what} ({time.perf_counter() - started:.0f} s)", err=True)

    def stop(self) -> None:
        self._stopped.set()


Spawn = Annotated[bool, typer.Option(
    "--spawn", help="start a Rerun viewer and stream the run to it as it computes")]
Connect = Annotated[bool, typer.Option(
    "--connect", help="stream the run to a running Rerun viewer or server at --url")]
Url = Annotated[str, typer.Option(
    metavar="rerun+http://HOST:PORT/proxy", help="the viewer or server --connect streams to")]
Serve = Annotated[bool, typer.Option(
    "--serve", help="host a gRPC server and a web viewer here, stream the run to them, and "
    "keep serving after it until Ctrl-C")]
Port = Annotated[int, typer.Option(help="gRPC port of the viewer --spawn starts or of the "
                                        "server --serve hosts")]
WebPort = Annotated[int, typer.Option(help="port of the web viewer --serve hosts")]


def live_options(spawn: bool, connect: bool, url: str, serve: bool, port: int,
                 web_port: int) -> Live:
    """The live target the options ask for (nothing live by default), or exit 2."""
    try:
        return Live(spawn=spawn, connect=url if connect else None, serve=serve, port=port,
                    web_port=web_port)
    except BurnsimError as exc:
        raise fail(str(exc)) from None


def open_live(live: Live):
    """The live session the options ask for (None when nothing is live), or exit 2 in one
    line for a viewer that cannot be reached or started."""
    if not live.wanted:
        return None
    from burnsim.recording.sinks import LiveSession

    try:
        return LiveSession(live)
    except BurnsimError as exc:
        raise fail(str(exc)) from None


def serve_until_stopped(session) -> None:
    """After a served run: keep the server up for viewers until Ctrl-C or SIGTERM, then
    stop it (exit 0: the run itself finished)."""
    import signal
    import time

    viewer = (f" (web viewer: {session.web_url})" if session.web_url
              else f"; open it with `rerun {session.url}`")
    typer.echo(f"serving the run at {session.url}{viewer}; Ctrl-C to stop", err=True)
    previous = signal.signal(signal.SIGTERM, terminate)
    try:
        while True:
            time.sleep(0.2)
    except KeyboardInterrupt:
        pass
    finally:
        signal.signal(signal.SIGTERM, previous)
        session.close()
