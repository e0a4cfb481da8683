"""The ``burnsim`` command line.

Every user error (unknown experiment, bad value, unreadable file, existing
output) prints one clear message to stderr and exits with status 2.
"""

from __future__ import annotations

import json
import signal
import sys
from pathlib import Path
from typing import Annotated

import typer

from burnsim.cli.base import (
    EXIT_DIFFERENT,
    EXIT_INTERRUPTED,
    EXIT_NON_FINITE,
    EXIT_TERMINATED,
    EXIT_USER_ERROR,
    Terminated,
    Verbose,
    fail,
    rerun_logs,
    terminate,
)
from burnsim.config import Experiment
from burnsim.config.files import (
    DEFAULT_EXPERIMENT,
    ConfigError,
    check_inputs,
    experiment_names,
    load_experiment,
    load_raw,
    to_toml,
)
from burnsim.errors import BurnsimError, NonFiniteStateError

app = typer.Typer(
    add_completion=False,
    rich_markup_mode=None,  # plain help: flags without type tags, every default shown
    no_args_is_help=True,
    pretty_exceptions_enable=False,
    help="Simulate thin sheets burning and record every run to a Rerun .rrd file.",
)

@app.command("list")
def list_experiments() -> None:
    """List the named experiments, one line each."""
    names = experiment_names()
    if not names:
        raise fail("no experiments found")
    width = max(len(n) for n in names)
    for name in names:
        try:
            raw, _ = load_raw(name)
            description = str(raw.get("description", "")).strip().splitlines()[0:1]
        except BurnsimError:
            description = ["(unreadable)"]
        typer.echo(f"{name:<{width}}  {description[0] if description else ''}")


@app.command()
def show(
    experiment: Annotated[str, typer.Argument(help="experiment name or TOML file")],
) -> None:
    """Print the fully resolved config (every default filled in) as TOML."""
    try:
        config = load_experiment(experiment)
    except BurnsimError as exc:
        raise fail(str(exc)) from None
    typer.echo(to_toml(config), nl=False)


@app.command("validate")
def validate_files(
    files: Annotated[list[Path], typer.Argument(help="experiment TOML files")],
) -> None:
    """Check experiment files; exit 2 listing every error (file, field, value, allowed)."""
    failed = False
    for path in files:
        try:
            check_inputs(load_experiment(str(path)), str(path))
        except ConfigError as exc:
            failed = True
            typer.echo(str(exc), err=True)
            continue
        typer.echo(f"{path}: ok")
    if failed:
        raise typer.Exit(EXIT_USER_ERROR)


@app.command()
def schema() -> None:
    """Print the JSON Schema of an experiment file."""
    typer.echo(json.dumps(Experiment.model_json_schema(), indent=2))


#: Seconds between progress lines when stderr is not a terminal.
PROGRESS_EVERY = 5.0


def _progress_lines(total: int):
    """Progress off a terminal: a line on stderr once the model is built, then one
    every PROGRESS_EVERY seconds of wall time, and at the last step."""
    import time

    started = time.perf_counter()
    last = [started]

    def report(k: int, _total: int) -> None:
        now = time.perf_counter()
        if k == 0:
            typer.echo(f"model built in {now - started:.2f} s; {total} steps", err=True)
            last[0] = now
        elif now - last[0] >= PROGRESS_EVERY or k == total:
            typer.echo(f"step {k}/{total} ({100 * k / total:.0f}%), "
                       f"{now - started:.1f} s", err=True)
            last[0] = now

    return report


def _progress_bar(total: int, unit: str = "step"):
    from rich.progress import BarColumn, Progress, TextColumn, TimeRemainingColumn

    bar = Progress(TextColumn(unit + " {task.completed}/{task.total}"), BarColumn(),
                   TimeRemainingColumn(), transient=True)
    task = bar.add_task("run", total=total)
    return bar, lambda k, _total: bar.update(task, completed=k)


@app.command()
def run(
    experiment: Annotated[str, typer.Argument(help="experiment name or TOML file")] = (
        DEFAULT_EXPERIMENT),
    out: Annotated[Path | None, typer.Option(
        metavar="PATH.rrd", help="output .rrd (default runs/NAME.rrd)")] = None,
    set_: Annotated[list[str] | None, typer.Option(
        "--set", metavar="dotted.path=value", help="override a field (repeatable)")] = None,
    steps: Annotated[int | None, typer.Option(help="run this many steps")] = None,
    seed: Annotated[int | None, typer.Option(help="random seed")] = None,
    no_record: Annotated[bool, typer.Option("--no-record", help="write no recording")] = False,
    force: Annotated[bool, typer.Option("--force", help="overwrite an existing output file")] = (
        False),
    verbose: Verbose = False,
) -> None:
    """Run an experiment, record it, and print a summary."""
    rerun_logs(verbose)
    from burnsim.run.simulate import simulate

    try:
        config = load_experiment(experiment, set_ or [], seed=seed, steps=steps)
        check_inputs(config, experiment)
    except BurnsimError as exc:
        raise fail(str(exc)) from None
    recorder = None
    target = None
    if not no_record:
        target = out or Path("runs") / f"{config.name}.rrd"
        if target.suffix != ".rrd":
            raise fail(f"--out {target}: the output must end in .rrd")
        if target.exists() and not force:
            raise fail(f"{target} exists; pass --force to overwrite it")
        from burnsim.recording.rerun_recorder import RerunRecorder

        try:
            target.parent.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise fail(f"cannot create {target.parent}: {exc.strerror}") from None
        recorder = RerunRecorder(target, config)
    total = config.total_steps
    bar, progress = (_progress_bar(total) if sys.stderr.isatty() else
                     (None, _progress_lines(total)))
    previous = signal.signal(signal.SIGTERM, terminate)

    def saved(form: str) -> str:
        return form.format(target) if recorder is not None and recorder.written else ""

    try:
        if bar is not None:
            bar.start()
        result = simulate(config, recorder=recorder, progress=progress)
    except Terminated:
        typer.echo(f"terminated{saved('; the recording so far is in {}')}", err=True)
        raise typer.Exit(EXIT_TERMINATED) from None
    except KeyboardInterrupt:
        typer.echo(f"interrupted{saved('; the recording so far is in {}')}", err=True)
        raise typer.Exit(EXIT_INTERRUPTED) from None
    except NonFiniteStateError as exc:
        typer.echo(f"error: {exc}{saved(' (the recording so far is in {})')}", err=True)
        raise typer.Exit(EXIT_NON_FINITE) from None
    except BurnsimError as exc:
        raise fail(f"{exc}{saved(' (the recording so far is in {})')}") from None
    finally:
        signal.signal(signal.SIGTERM, previous)
        if bar is not None:
            bar.stop()
    rate = result.steps / result.wall_time if result.wall_time > 0 else float("inf")
    lines = [
        f"experiment     {config.name}",
        f"steps          {result.steps}",
        f"simulated time {result.state.time:.3f} s",
        f"wall time      {result.build_time + result.wall_time:.3f} s "
        f"(model built in {result.build_time:.3f} s)",
        f"steps/s        {rate:.1f}",
        f"output         {target if target else '(not recorded)'}",
        "final metrics:",
    ]
    final = result.final_metrics()
    lines += [f"  {name:<22} {value:.6g}" for name, value in final.items() if "/" not in name]
    typer.echo("\n".join(lines))
    if any(name.startswith("melek/") for name in final):
        typer.echo("\n" + comparison_table(final))


COMPARED = [("sheet_strain_max", "max strain"), ("sheet_strain_mean", "mean |strain|"),
            ("sheet_strain_p95", "95th pct |strain|"), ("sheet_overstretched", "share > 10%"),
            ("corner_strain_max", "corner max strain"),
            ("corner_overstretched", "corner share > 10%"),
            ("max_out_of_plane", "max out-of-plane [m]")]


def comparison_table(final: dict[str, float]) -> str:
    """The end-of-run table of a comparison run: each model's sheet strain (its
    mid-surface against its initial size) and displacement."""
    from burnsim.bench import format_table

    rows = [[label, f"{final[f'ours/{key}']:.4g}", f"{final[f'melek/{key}']:.4g}"]
            for key, label in COMPARED]
    return format_table(["final", "ours", "melek"], rows)


from burnsim.cli.bench import bench_app  # noqa: E402 (the commands above come first)

app.add_typer(bench_app, name="bench")


@app.command()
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
        "--force", help="replace an earlier sweep in --out (its table and recordings)")] = False,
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
    earlier = earlier_sweep(out)
    if earlier and not force:
        raise fail(f"--out {out}: holds an earlier sweep ({', '.join(earlier[:3])}"
                   f"{', ...' if len(earlier) > 3 else ''}); pass --force to replace it, or "
                   "give another --out")
    try:
        out.mkdir(parents=True, exist_ok=True)
        for name in earlier:
            (out / name).unlink()
    except OSError as exc:
        raise fail(f"cannot prepare {out}: {exc.strerror}") from None
    typer.echo(f"{len(variants)} runs of {experiment} into {out}", err=True)
    bar = None
    if sys.stderr.isatty():
        bar, advance = _progress_bar(len(variants), "run")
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
    except BurnsimError as exc:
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


@app.command()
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


@app.command()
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


def main() -> None:  # pragma: no cover - console entry point
    app()
