"""``burnsim inspect`` and ``burnsim compare``: recordings read back."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from burnsim.cli.base import EXIT_DIFFERENT, Verbose, fail, rerun_logs
from burnsim.errors import BurnsimError


def inspect(
    recording: Annotated[Path, typer.Argument(help="a .rrd file written by burnsim run")],
    verbose: Verbose = False,
) -> None:
    """Read a recording back and print its experiment, config hash, frames and final metrics."""
    rerun_logs(verbose)
    from burnsim.recording.reader import read_summary

    try:
        summary = read_summary(recording)
    except BurnsimError as exc:
        raise fail(str(exc)) from None
    typer.echo(summary.format())


def format_comparison(comparison) -> str:
    """What ``burnsim compare`` prints: how the runs differ besides their metrics (a line
    each), the table of metrics, and why a metric disagrees beyond its values."""
    from burnsim.bench import format_table

    def number(value: float, form: str) -> str:
        return "-" if value != value else format(value, form)

    rows = comparison.rows
    header = ["metric", "first", "second", "largest |diff|", "at t [s]", "agree"]
    table = [[r.name, number(r.final_a, ".6g"), number(r.final_b, ".6g"),
              number(r.largest, ".3g"), number(r.time, ".4g"), "yes" if r.agree else "NO"]
             for r in rows]
    lines = [*comparison.differences, format_table(header, table)]
    notes: dict[str, list[str]] = {}
    for r in rows:
        if r.note:
            notes.setdefault(r.note, []).append(r.name)
    for note, names in notes.items():
        lines.append(f"{'every metric' if len(names) == len(rows) > 1 else ', '.join(names)}: "
                     f"{note}")
    return "\n".join(lines)


def compare(
    first: Annotated[Path, typer.Argument(help="a .rrd file written by burnsim run")],
    second: Annotated[Path, typer.Argument(help="another one")],
    metric: Annotated[list[str] | None, typer.Option(
        help="compare only this metric (repeatable; default: every metric both hold)")] = None,
    rtol: Annotated[float, typer.Option(
        help="relative tolerance: agree where |a - b| <= rtol * max(|a|, |b|)")] = 1e-9,
    verbose: Verbose = False,
) -> None:
    """Compare two runs' recordings metric by metric at the same simulated times: final
    values side by side, the largest difference and when; a line for each way the runs
    differ besides (experiment, dt, length, frame rate, config). Exit 0 when every metric
    agrees over the same span of time, 1 when any differs or only one run holds it."""
    rerun_logs(verbose)
    from burnsim.recording.compare import compare_recordings

    if not (rtol >= 0.0 and rtol < float("inf")):
        raise fail(f"--rtol {rtol}: must be a finite number >= 0")
    try:
        comparison = compare_recordings(first, second, metric, rtol)
    except BurnsimError as exc:
        raise fail(str(exc)) from None
    typer.echo(format_comparison(comparison))
    if not comparison.agree:
        raise typer.Exit(EXIT_DIFFERENT)
