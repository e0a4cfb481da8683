"""What every ``burnsim`` command shares: exit codes, one-line errors, signals, Rerun's logs."""

from __future__ import annotations

import os
from pathlib import Path
from typing import Annotated

import typer

EXIT_DIFFERENT = 1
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
    """A progress bar on a terminal (rich, transient) and the callback that advances it."""
    from rich.progress import BarColumn, Progress, TextColumn, TimeRemainingColumn

    bar = Progress(TextColumn(unit + " {task.completed}/{task.total}"), BarColumn(),
                   TimeRemainingColumn(), transient=True)
    task = bar.add_task("run", total=total)
    return bar, lambda k, _total: bar.update(task, completed=k)
