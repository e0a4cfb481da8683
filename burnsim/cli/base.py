"""What every ``burnsim`` command shares: exit codes, one-line errors, signals, Rerun's logs."""

from __future__ import annotations

import os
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
