"""The ``burnsim`` command line: list, show, validate, schema and run (with sweep, inspect,
compare and bench from the modules beside it).

Every user error (unknown experiment, bad value, unreadable file, existing
output) prints one clear message to stderr and exits with status 2.
"""

from __future__ import annotations

import json
import os
import signal
import sys
from pathlib import Path
from typing import Annotated, Any

import typer

from burnsim.cli.base import (
    EXIT_INTERRUPTED,
    EXIT_NON_FINITE,
    EXIT_TERMINATED,
    EXIT_USER_ERROR,
    PROGRESS_EVERY,
    Connect,
    Heartbeat,
    Port,
    Serve,
    Spawn,
    Terminated,
    Url,
    Verbose,
    WebPort,
    fail,
    kernels_cached,
    live_options,
    open_live,
    progress_bar,
    rerun_logs,
    serve_until_stopped,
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
from burnsim.recording.sinks import DEFAULT_PORT, DEFAULT_URL, DEFAULT_WEB_PORT
from burnsim.run.model import solver_problem

app = typer.Typer(
    add_completion=False,
    rich_markup_mode=None,  # plain help: flags without type tags, every default shown
    no_args_is_help=True,
    pretty_exceptions_enable=False,
    help="Simulate thin sheets burning and record every run to a Rerun .rrd file.",
)

def check_solver(config: Experiment, source: str) -> None:
    """Refuse, as a ConfigError of ``source``, a lattice its solver cannot step at the
    config's dt (the check needs the lattice, so the config's own checks cannot make it)."""
    problem = solver_problem(config)
    if problem is not None:
        raise ConfigError(source, [problem])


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
            config = load_experiment(str(path))
            check_inputs(config, str(path))
            check_solver(config, str(path))
        except ConfigError as exc:
            failed = True
            typer.echo(str(exc), err=True)
            continue
        typer.echo(f"{path}: ok")
        for note in config.notes:
            typer.echo(f"{path}: note: {note}")
    if failed:
        raise typer.Exit(EXIT_USER_ERROR)


@app.command()
def schema() -> None:
    """Print the JSON Schema of an experiment file."""
    typer.echo(json.dumps(Experiment.model_json_schema(), indent=2))


def _progress_lines(total: int):
    """Progress off a terminal: a line on stderr every PROGRESS_EVERY seconds of wall
    time from the first step, and at the last step."""
    import time

    last: list[float] = []

    def report(k: int, _total: int) -> None:
        now = time.perf_counter()
        if k == 0:
            last[:] = [now, now]
        elif now - last[1] >= PROGRESS_EVERY or k == total:
            typer.echo(f"step {k}/{total} ({100 * k / total:.0f}%), "
                       f"{now - last[0]:.1f} s", err=True)
            last[1] = now

    return report


def describe_scene(config: Experiment) -> str:
    """The scene's size in one line: cells, lattice and scheme, particles."""
    parts = [f"{config.sheet.cells} x {config.sheet.cells} cells"]
    if config.lattice is not None:
        parts.append(f"a {config.lattice.nx} x {config.lattice.ny} x 2 lattice "
                     f"({config.integrator.scheme})")
    if config.particles is not None:
        parts.append(f"up to {config.particles.capacity:,} particles")
    return ", ".join(parts)


@app.command()
def run(
    experiment: Annotated[str, typer.Argument(help="experiment name or TOML file")] = (
        DEFAULT_EXPERIMENT),
    out: Annotated[Path | None, typer.Option(
        metavar="PATH.rrd", help="output .rrd (default runs/NAME.rrd, or none when live)")] = None,
    set_: Annotated[list[str] | None, typer.Option(
        "--set", metavar="dotted.path=value", help="override a field (repeatable)")] = None,
    steps: Annotated[int | None, typer.Option(help="run this many steps")] = None,
    seed: Annotated[int | None, typer.Option(help="random seed")] = None,
    no_record: Annotated[bool, typer.Option("--no-record", help="write no recording")] = False,
    force: Annotated[bool, typer.Option("--force", help="overwrite an existing output file")] = (
        False),
    spawn: Spawn = False,
    connect: Connect = False,
    url: Url = DEFAULT_URL,
    serve: Serve = False,
    port: Port = DEFAULT_PORT,
    web_port: WebPort = DEFAULT_WEB_PORT,
    verbose: Verbose = False,
) -> None:
    """Run an experiment, record it (to a file, and live with --spawn, --connect or
    --serve), and print a summary."""
    rerun_logs(verbose)
    live = live_options(spawn, connect, url, serve, port, web_port)
    if no_record and (out is not None or live.wanted):
        given = f"--out {out}" if out is not None else "a live viewer"
        raise fail(f"{given} and --no-record: give one or the other")
    config = runnable_config(experiment, set_ or [], seed, steps)
    target = None
    if not no_record and (out is not None or not live.wanted):
        target = out or Path("runs") / f"{config.name}.rrd"
        check_target(target, force)
    recorder, session = open_recorder(target, config, live, force)
    for note in config.notes:
        typer.echo(f"note: {note}", err=True)
    typer.echo(f"building the model: {describe_scene(config)}", err=True)
    if not kernels_cached():
        typer.echo("compiling kernels (first run only)", err=True)
    result = simulate_to_exit(config, recorder, target)
    if recorder is not None and recorder.live_lost:
        typer.echo(f"note: {recorder.live_lost}"
                   + (f"; the file {target} is whole" if target else ""), err=True)
    typer.echo(summary(config, result, target, session))
    if session is not None and session.serving:
        serve_until_stopped(session)


def runnable_config(experiment: str, overrides: list[str], seed: int | None,
                    steps: int | None) -> Experiment:
    """The experiment with its overrides, checked as far as a run needs (inputs, solver);
    bad input is one line and exit 2."""
    try:
        config = load_experiment(experiment, overrides, seed=seed, steps=steps)
        check_inputs(config, experiment)
        check_solver(config, experiment)
    except BurnsimError as exc:
        raise fail(str(exc)) from None
    return config


class RunProgress:
    """What ``run`` shows on stderr while it runs: a heartbeat while the model builds and
    the first step compiles, then a bar on a terminal, else a line every few seconds."""

    def __init__(self, total: int) -> None:
        self.total = total
        self.beat = Heartbeat("building the model")
        self.bar: Any = None
        if sys.stderr.isatty():
            self.bar, self.lines = progress_bar(total)
        else:
            self.lines = _progress_lines(total)

    def step(self, k: int, total: int) -> None:
        if k > 0:
            self.beat.stop()
        self.lines(k, total)

    def built(self, seconds: float) -> None:
        self.beat.what = "first step (the kernels compile on a first run)"
        typer.echo(f"model built in {seconds:.3f} s; {self.total} steps", err=True)
        if self.bar is not None:
            self.bar.start()

    def stop(self) -> None:
        self.beat.stop()
        if self.bar is not None:
            self.bar.stop()


def simulate_to_exit(config: Experiment, recorder, target: Path | None):
    """Run ``config`` into ``recorder``; however it stops (SIGTERM, Ctrl-C, a non-finite
    state, bad input found while it runs), one line saying so and where its recording
    is, and the command's exit status."""
    from burnsim.run.simulate import simulate

    shown = RunProgress(config.total_steps)
    previous = signal.signal(signal.SIGTERM, terminate)

    def saved(form: str) -> str:
        return form.format(target) if recorder is not None and recorder.written else ""

    try:
        return simulate(config, recorder=recorder, progress=shown.step, on_built=shown.built)
    except Terminated:
        typer.echo(f"terminated{saved('; the recording so far is in {}')}"
                   f"{kept(recorder)}", err=True)
        raise typer.Exit(EXIT_TERMINATED) from None
    except KeyboardInterrupt:
        typer.echo(f"interrupted{saved('; the recording so far is in {}')}"
                   f"{kept(recorder)}", err=True)
        raise typer.Exit(EXIT_INTERRUPTED) from None
    except NonFiniteStateError as exc:
        typer.echo(f"error: {exc}{saved(' (the recording so far is in {})')}", err=True)
        raise typer.Exit(EXIT_NON_FINITE) from None
    except BurnsimError as exc:
        raise fail(f"{exc}{saved(' (the recording so far is in {})')}") from None
    finally:
        shown.stop()
        signal.signal(signal.SIGTERM, previous)


def kept(recorder) -> str:
    """The note of a run stopped before it recorded anything, which left a file as it was."""
    if recorder is not None and recorder.kept_previous:
        return f"; nothing was recorded, {recorder.path} is left as it was"
    return ""


def check_target(target: Path, force: bool) -> None:
    """Refuse an output path that is not a ``.rrd`` file's, or one that exists without
    ``--force``; create its folder."""
    if target.suffix != ".rrd":
        raise fail(f"--out {target}: the output must end in .rrd")
    if target.is_dir():
        raise fail(f"--out {target}: is a folder; give the path of a .rrd file")
    if target.exists() and not force:
        raise fail(f"{target} exists; pass --force to overwrite it")
    try:
        target.parent.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise fail(f"cannot create {target.parent}: {exc.strerror}") from None


def open_recorder(target: Path | None, config: Experiment, live, force: bool):
    """The run's recorder (None when nothing is recorded) and its live session (None
    unless live), its file's lock taken: a file that cannot be written or that another
    run writes, or a viewer that cannot be reached, is one line and exit 2 before
    anything is built."""
    if target is None and not live.wanted:
        return None, None
    from burnsim.recording.rerun_recorder import RerunRecorder

    session = open_live(live)
    try:
        recorder = RerunRecorder(target, config, session)
        recorder.reserve(replace=force)
    except BurnsimError as exc:
        raise fail(str(exc)) from None
    if session is not None:
        typer.echo(f"streaming live to {session.url}", err=True)
    return recorder, session


def summary(config: Experiment, result, target: Path | None, session) -> str:
    """What a finished run prints: its size, times, output and final metrics."""
    rate = result.steps / result.wall_time if result.wall_time > 0 else float("inf")
    output = str(target) if target else "(no file)" if session else "(not recorded)"
    if session is not None:
        output += f"; streamed to {session.url}"
    lines = [
        f"experiment     {config.name}",
        f"steps          {result.steps}",
        f"simulated time {result.state.time:.3f} s",
        f"wall time      {result.build_time + result.wall_time:.3f} s "
        f"(model built in {result.build_time:.3f} s)",
        f"steps/s        {rate:.1f}",
        f"output         {output}",
        "final metrics:",
    ]
    final = result.final_metrics()
    lines += [f"  {name:<22} {value:.6g}" for name, value in final.items() if "/" not in name]
    if any(name.startswith("melek/") for name in final):
        lines += ["", comparison_table(final)]
    return "\n".join(lines)


COMPARED = [("sheet_strain_max", "max |strain|"), ("sheet_strain_mean", "mean |strain|"),
            ("sheet_strain_p95", "95th pct |strain|"), ("sheet_overstretched", "share > 10%"),
            ("corner_strain_max", "corner max |strain|"),
            ("corner_overstretched", "corner share > 10%"),
            ("max_out_of_plane", "max out-of-plane [m]")]


def comparison_table(final: dict[str, float]) -> str:
    """The end-of-run table of a comparison run: each model's sheet strain (its
    mid-surface against its initial size) and displacement."""
    from burnsim.bench import format_table

    rows = [[label, f"{final[f'ours/{key}']:.4g}", f"{final[f'melek/{key}']:.4g}"]
            for key, label in COMPARED]
    return format_table(["final", "ours", "melek"], rows)


# The commands of the other modules, in the order --help lists them.
from burnsim.cli.bench import bench_app  # noqa: E402
from burnsim.cli.recordings import compare, inspect  # noqa: E402
from burnsim.cli.sweep import sweep  # noqa: E402

app.add_typer(bench_app, name="bench")
for command in (sweep, inspect, compare):
    app.command()(command)


def main() -> None:
    """The ``burnsim`` console entry point: the app, with its standard output guarded. A
    reader that stops reading (``burnsim list | head -1``) ends the command quietly with
    status 0; an output that cannot be written (``> /dev/full``) is one line on stderr
    and status 2, never a traceback."""
    try:
        app()
    except SystemExit as exc:
        # Click reports a closed pipe as status 1 after wrapping stdout to keep it quiet.
        if exc.code == 1 and type(sys.stdout).__name__ == "PacifyFlushWrapper":
            raise SystemExit(0) from None
        raise
    except OSError as exc:
        try:
            sys.stdout = open(os.devnull, "w")  # noqa: SIM115 - what exit flushes, dropped
        except OSError:
            pass
        typer.echo(f"error: cannot write the output: {exc.strerror or exc}", err=True)
        raise SystemExit(EXIT_USER_ERROR) from None
