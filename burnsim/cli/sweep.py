"""``burnsim sweep``: the product of grids of overrides, each run to its own recording, into
one table and one overlay recording."""

from __future__ import annotations

import signal
import sys
from dataclasses import replace
from pathlib import Path
from typing import Annotated

import typer

from burnsim.cli.base import (
    EXIT_INTERRUPTED,
    EXIT_RUN_FAILED,
    EXIT_TERMINATED,
    Connect,
    Port,
    Serve,
    Spawn,
    Terminated,
    Url,
    Verbose,
    WebPort,
    fail,
    live_options,
    open_live,
    progress_bar,
    rerun_logs,
    serve_until_stopped,
    terminate,
)
from burnsim.errors import BurnsimError
from burnsim.recording.sinks import DEFAULT_PORT, DEFAULT_URL, DEFAULT_WEB_PORT


def sweep(
    experiment: Annotated[str, typer.Argument(help="experiment name or TOML file")],
    grid: Annotated[list[str], typer.Option(
        metavar="dotted.path=v1,v2,...", help="values of one field (repeatable: the product "
        "of the grids runs)")],
    repeat: Annotated[int, typer.Option(help="runs per grid point, seeds seed, seed+1, ...")] = 1,
    out: Annotated[Path, typer.Option(help="folder of the recordings and results.csv")] = (
        Path("runs/sweep")),
    workers: Annotated[int | None, typer.Option(
        help="local processes (default: the cores)")] = None,
    scheduler: Annotated[str | None, typer.Option(
        metavar="tcp://host:port", help="run on this Dask scheduler instead (burnsim[cluster]); "
        "its workers must see --out")] = None,
    force: Annotated[bool, typer.Option(
        "--force", help="replace an earlier sweep in --out (its table, overlay and the "
        "recordings its table lists; no other file)")] = False,
    set_: Annotated[list[str] | None, typer.Option(
        "--set", metavar="dotted.path=value",
        help="override a field of every run (repeatable)")] = None,
    steps: Annotated[int | None, typer.Option(help="every run takes this many steps")] = None,
    spawn: Spawn = False,
    connect: Connect = False,
    url: Url = DEFAULT_URL,
    serve: Serve = False,
    port: Port = DEFAULT_PORT,
    web_port: WebPort = DEFAULT_WEB_PORT,
    verbose: Verbose = False,
) -> None:
    """Run every combination of the grids, each to its own recording, into one results
    table (results.csv: overrides, seed, wall time, steps/s, final metrics, recording) and
    one overlay recording of every run's metrics (sweep.rrd)."""
    rerun_logs(verbose)
    from burnsim.sweep_runner import write_table

    check_where(out, workers, scheduler)
    live = live_options(spawn, connect, url, serve, port, web_port)
    variants, earlier = planned_variants(experiment, grid, repeat, out, set_ or [], steps,
                                         force)
    session = open_live(live)
    if session is not None:
        variants = [replace(v, live=session.url) for v in variants]
        typer.echo(f"streaming every run live to {session.url}", err=True)
    created = not out.exists()
    try:
        out.mkdir(parents=True, exist_ok=True)
        for name in earlier:
            (out / name).unlink()
        write_table([], out / "results.csv")  # the folder holds this sweep from now on
    except OSError as exc:
        raise fail(f"cannot prepare {out}: {exc.strerror}") from None
    typer.echo(f"{len(variants)} runs of {experiment} into {out}", err=True)
    table = SweepTable(out, len(variants))
    stopped = run_all(variants, table, out, created, workers, scheduler)
    if table.rows:
        write_overlay_of(table.rows, out, experiment)
    if stopped is not None:
        finished = sum(not row.error for row in table.rows)
        written = f"; results: {out / 'results.csv'}" if table.rows else ""
        typer.echo(f"{'terminated' if isinstance(stopped, Terminated) else 'interrupted'}: "
                   f"{finished} of {len(variants)} runs finished, "
                   f"{len(table.rows) - finished} stopped or failed, the rest cancelled"
                   f"{written}", err=True)
        raise typer.Exit(EXIT_TERMINATED if isinstance(stopped, Terminated)
                         else EXIT_INTERRUPTED)
    failed = [row for row in table.rows if row.error]
    typer.echo(f"results: {out / 'results.csv'}\nopen every run: rerun {out}/*.rrd\n"
               f"their metrics overlaid: rerun {out / 'sweep.rrd'}")
    if session is not None and session.serving:
        serve_until_stopped(session)
    if failed:
        typer.echo(f"{len(failed)} of {len(table.rows)} runs failed (see the error column)",
                   err=True)
        raise typer.Exit(EXIT_RUN_FAILED)


def check_where(out: Path, workers: int | None, scheduler: str | None) -> None:
    """Where the runs go and where they run, checked first: one line and exit 2."""
    if workers is not None and workers < 1:
        raise fail(f"--workers {workers}: must be at least 1")
    if workers is not None and scheduler is not None:
        raise fail("--workers and --scheduler: give one or the other (a cluster's workers "
                   "are its own)")
    if out.exists() and not out.is_dir():
        raise fail(f"--out {out}: exists and is not a folder")


def planned_variants(experiment: str, grid: list[str], repeat: int, out: Path,
                     overrides: list[str], steps: int | None,
                     force: bool) -> tuple[list, list[str]]:
    """Every variant, validated, and the files of an earlier sweep in ``out`` (refused
    without ``force``); bad input is one line and exit 2, before anything runs."""
    from burnsim.sweep_runner import earlier_sweep, plan

    try:
        variants = plan(experiment, grid, repeat, out.resolve(), overrides, steps)
    except BurnsimError as exc:
        raise fail(str(exc)) from None
    earlier = earlier_sweep(out, variants)
    if earlier and not force:
        raise fail(f"--out {out}: holds an earlier sweep ({', '.join(earlier[:3])}"
                   f"{', ...' if len(earlier) > 3 else ''}); pass --force to replace it, or "
                   "give another --out")
    return variants, earlier


class SweepTable:
    """The rows so far, rewritten whole into ``results.csv`` as each run ends (so a sweep
    stopped any way leaves the table of what finished), and the progress on stderr."""

    def __init__(self, out: Path, total: int) -> None:
        self.out, self.total = out, total
        self.rows: list = []
        self.bar = None
        if sys.stderr.isatty():
            self.bar, self.advance = progress_bar(total, "run")
            self.bar.start()

    def add(self, row) -> None:
        from burnsim.sweep_runner import write_table

        self.rows.append(row)
        write_table(self.rows, self.out / "results.csv")
        if self.bar is not None:
            self.advance(len(self.rows), self.total)
        status = f"failed: {row.error}" if row.error else f"{row.wall_time:.1f} s"
        if self.bar is None or row.error:
            typer.echo(f"{len(self.rows)}/{self.total} done: {row.variant.label}; {status}",
                       err=True)

    def stop(self) -> None:
        if self.bar is not None:
            self.bar.stop()


def run_all(variants: list, table: SweepTable, out: Path, created: bool,
            workers: int | None, scheduler: str | None) -> KeyboardInterrupt | None:
    """Run the variants into ``table``; returns how a stopped sweep was stopped (Ctrl-C,
    or SIGTERM as :class:`Terminated`), None when every run ended. Where nothing ran (no
    scheduler, say), one line and exit 2, leaving no empty folder."""
    from burnsim.sweep_runner import execute

    previous = signal.signal(signal.SIGTERM, terminate)
    try:
        execute(variants, table.add, workers, scheduler)
    except KeyboardInterrupt as exc:
        return exc
    except BurnsimError as exc:
        if not table.rows:
            (out / "results.csv").unlink(missing_ok=True)
            if created and not any(out.iterdir()):
                out.rmdir()
        raise fail(str(exc)) from None
    finally:
        signal.signal(signal.SIGTERM, previous)
        table.stop()
    return None


def write_overlay_of(rows, out: Path, experiment: str) -> None:
    """The sweep's overlay of its finished runs (the table is already written)."""
    from burnsim.recording.overlay import write_overlay

    done = sorted((row for row in rows if not row.error), key=lambda r: r.variant.index)
    write_overlay(out / "sweep.rrd", Path(experiment).stem, [
        (row.variant.label, row.times, row.series, str(row.variant.out)) for row in done])
