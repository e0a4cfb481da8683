"""``burnsim sweep``: the product of grids of overrides, each run to its own recording, into
one table and one overlay recording."""

from __future__ import annotations

import signal
import sys
from pathlib import Path
from typing import Annotated

import typer

from burnsim.cli.base import (
    EXIT_DIFFERENT,
    EXIT_INTERRUPTED,
    EXIT_TERMINATED,
    Terminated,
    Verbose,
    fail,
    progress_bar,
    rerun_logs,
    terminate,
)
from burnsim.errors import BurnsimError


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
    verbose: Verbose = False,
) -> None:
    """Run every combination of the grids, each to its own recording, into one results
    table (results.csv: overrides, seed, wall time, steps/s, final metrics, recording) and
    one overlay recording of every run's metrics (sweep.rrd)."""
    rerun_logs(verbose)
    from burnsim.sweep import earlier_sweep, execute, plan

    if workers is not None and workers < 1:
        raise fail(f"--workers {workers}: must be at least 1")
    if workers is not None and scheduler is not None:
        raise fail("--workers and --scheduler: give one or the other (a cluster's workers "
                   "are its own)")
    if out.exists() and not out.is_dir():
        raise fail(f"--out {out}: exists and is not a folder")
    try:
        variants = plan(experiment, grid, repeat, out.resolve())
    except BurnsimError as exc:
        raise fail(str(exc)) from None
    earlier = earlier_sweep(out, variants)
    if earlier and not force:
        raise fail(f"--out {out}: holds an earlier sweep ({', '.join(earlier[:3])}"
                   f"{', ...' if len(earlier) > 3 else ''}); pass --force to replace it, or "
                   "give another --out")
    created = not out.exists()
    try:
        out.mkdir(parents=True, exist_ok=True)
        for name in earlier:
            (out / name).unlink()
    except OSError as exc:
        raise fail(f"cannot prepare {out}: {exc.strerror}") from None
    typer.echo(f"{len(variants)} runs of {experiment} into {out}", err=True)
    bar = None
    if sys.stderr.isatty():
        bar, advance = progress_bar(len(variants), "run")
        bar.start()
    rows: list = []

    def on_row(row) -> None:
        rows.append(row)
        if bar is not None:
            advance(len(rows), len(variants))
        status = f"failed: {row.error}" if row.error else f"{row.wall_time:.1f} s"
        if bar is None or row.error:
            typer.echo(f"run {len(rows)}/{len(variants)} done (run {row.variant.index}: "
                       f"{', '.join(row.variant.overrides)}; {status})", err=True)

    stopped = None
    previous = signal.signal(signal.SIGTERM, terminate)
    try:
        execute(variants, on_row, workers, scheduler)
    except KeyboardInterrupt as exc:  # Ctrl-C, or SIGTERM as Terminated
        stopped = exc
    except BurnsimError as exc:  # nothing ran (no scheduler, say): leave no empty folder
        if created and not rows and not any(out.iterdir()):
            out.rmdir()
        raise fail(str(exc)) from None
    finally:
        signal.signal(signal.SIGTERM, previous)
        if bar is not None:
            bar.stop()
    if rows:
        _write_sweep(rows, out, experiment)
    if stopped is not None:
        finished = sum(not row.error for row in rows)
        table = f"; results: {out / 'results.csv'}" if rows else ""
        typer.echo(f"{'terminated' if isinstance(stopped, Terminated) else 'interrupted'}: "
                   f"{finished} of {len(variants)} runs finished, {len(rows) - finished} "
                   f"stopped or failed, the rest cancelled{table}", err=True)
        raise typer.Exit(EXIT_TERMINATED if isinstance(stopped, Terminated)
                         else EXIT_INTERRUPTED)
    failed = [row for row in rows if row.error]
    typer.echo(f"results: {out / 'results.csv'}\nopen every run: rerun {out}/*.rrd\n"
               f"their metrics overlaid: rerun {out / 'sweep.rrd'}")
    if failed:
        typer.echo(f"{len(failed)} of {len(rows)} runs failed (see the error column)", err=True)
        raise typer.Exit(EXIT_DIFFERENT)


def _write_sweep(rows, out: Path, experiment: str) -> None:
    from burnsim.recording.overlay import write_overlay
    from burnsim.sweep import write_table

    write_table(rows, out / "results.csv")
    done = sorted((row for row in rows if not row.error), key=lambda r: r.variant.index)
    write_overlay(out / "sweep.rrd", Path(experiment).stem, [
        (", ".join(row.variant.overrides) + f" (seed {row.variant.seed})", row.times,
         row.series, str(row.variant.out)) for row in done])
