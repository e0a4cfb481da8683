"""Parameter sweeps: the product of grids of overrides, each run to its own recording.

A sweep is planned and validated whole before anything runs (:func:`plan`); the runs
then go to a local process pool or a Dask distributed scheduler (:func:`execute`),
and each comes back as one row of the results table (:class:`Row`): the overrides,
seed, wall time, steps/s, the final value of every metric and the recording's path,
or the error that stopped it. A run never knows where it runs.

Stopped by Ctrl-C or SIGTERM, a sweep cancels the runs not yet started, stops the running
ones (each keeps its recording so far, renamed into place) and ends its worker processes,
so that every recording in the folder has its row and every row's recording is there.
"""

from __future__ import annotations

import csv
import itertools
import os
import signal
import tomllib
from collections.abc import Callable
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from burnsim.config.files import ConfigError, check_inputs, load_experiment, parse_override
from burnsim.errors import BurnsimError, NonFiniteStateError


@dataclass(frozen=True)
class Variant:
    """One run of a sweep.

    Attributes:
        index: its place in the sweep, from 0.
        experiment: the experiment name or file the sweep varies.
        settings: (dotted path, TOML value) pairs of its grid point, in grid order.
        repeat: which repeat of that point, from 0.
        seed: its random seed (the experiment's seed plus ``repeat``).
        out: its recording.
        fixed: ``dotted.path=value`` overrides every variant of the sweep takes (``--set``).
        steps: the step count every variant runs, or None for the experiment's.
        live: the gRPC URL its run also streams to, or None.
    """

    index: int
    experiment: str
    settings: tuple[tuple[str, str], ...]
    repeat: int
    seed: int
    out: Path
    fixed: tuple[str, ...] = ()
    steps: int | None = None
    live: str | None = None

    @property
    def overrides(self) -> list[str]:
        """Its grid point as ``path=value`` overrides (as the table and labels show it:
        a TOML string without its quotes)."""
        return [f"{path}={shown(value)}" for path, value in self.settings]

    @property
    def label(self) -> str:
        """What names it in messages and the overlay: its index, grid point, repeat, seed."""
        point = ", ".join(path_value for path_value in self.overrides
                          if not path_value.startswith("seed=")) or "base"
        return f"run {self.index} ({point}; repeat {self.repeat}, seed {self.seed})"

    @property
    def config_overrides(self) -> list[str]:
        """The overrides its config is loaded with: the sweep's fixed ones, then its grid
        point's; a swept ``seed`` is :attr:`seed`."""
        return [*self.fixed,
                *[f"{path}={value}" for path, value in self.settings if path != "seed"]]

    def load(self):
        """Its validated config."""
        return load_experiment(self.experiment, self.config_overrides, seed=self.seed,
                               steps=self.steps)


def shown(value: str) -> str:
    """A grid value as a table shows it: a TOML string without its quotes, else as given."""
    try:
        parsed = tomllib.loads(f"v = {value}")["v"]
    except tomllib.TOMLDecodeError:
        return value
    return parsed if isinstance(parsed, str) else value


@dataclass
class Row:
    """One line of the results table; ``error`` is empty for a run that finished."""

    variant: Variant
    wall_time: float = 0.0
    steps_per_s: float = 0.0
    final: dict[str, float] = field(default_factory=dict)
    series: dict[str, np.ndarray] = field(default_factory=dict)  # metric -> per step
    times: np.ndarray | None = None  # (S + 1,) [s] simulated time after each step
    recorded: bool = False  # its recording was written (in full, or up to a failure)
    error: str = ""


def split_values(text: str) -> list[str]:
    """``v1,v2,...`` split at the commas outside brackets, braces and quotes (so a TOML
    array like ``[0.0, 0.0, 1.0]`` is one value)."""
    values, depth, quote, start = [], 0, "", 0
    for position, char in enumerate(text):
        if quote:
            quote = "" if char == quote else quote
        elif char in "\"'":
            quote = char
        elif char in "[{":
            depth += 1
        elif char in "]}":
            depth -= 1
        elif char == "," and depth == 0:
            values.append(text[start:position].strip())
            start = position + 1
    values.append(text[start:].strip())
    return values


def parse_grid(text: str) -> tuple[str, list[str]]:
    """``dotted.path=v1,v2,...`` -> (path, values), or a ConfigError naming the grid."""
    path, sep, values = text.partition("=")
    path = path.strip()
    listed = split_values(values) if sep else []
    if not path or not listed or any(not v for v in listed):
        raise ConfigError("--grid", [f"{text!r}: expected dotted.path=v1,v2,... with no "
                                     "empty value"])
    return path, listed


def plan(experiment: str, grids: list[str], repeat: int, out_dir: Path,
         fixed: list[str] | None = None, steps: int | None = None,
         live: str | None = None) -> list[Variant]:
    """Every variant of the sweep, each validated as ``run`` would (config, files, memory);
    a ConfigError listing every invalid variant (by its index, grid point, repeat and
    seed) if any is, before anything runs. ``fixed`` overrides and ``steps`` apply to
    every variant; ``live`` is the URL each run also streams to."""
    if repeat < 1:
        raise ConfigError(f"--repeat {repeat}", ["must be at least 1"])
    axes = [parse_grid(text) for text in grids]
    paths = [path for path, _ in axes]
    twice = sorted({path for path in paths if paths.count(path) > 1})
    if twice:
        raise ConfigError("--grid", [f"{path}: given by two --grid options; list all its "
                                     "values in one" for path in twice])
    base = load_experiment(experiment, fixed or [], steps=steps)
    points = list(itertools.product(*[[(path, v) for v in values] for path, values in axes]))
    width = len(str(len(points) * repeat - 1))
    variants, problems = [], []
    for index, (point, k) in enumerate(itertools.product(points, range(repeat))):
        seed = base.seed + k
        try:
            seed = swept_seed(dict(point), base.seed) + k
            variant = Variant(index, experiment, tuple(point), k, seed,
                              out_dir / f"{base.name}-{index:0{width}d}.rrd",
                              tuple(fixed or []), steps, live)
            check_inputs(variant.load(), experiment)
        except ConfigError as exc:
            label = Variant(index, experiment, tuple(point), k, seed, out_dir).label
            problems += [f"{label}: {p}" for p in exc.problems]
            continue
        variants.append(variant)
    if problems:
        raise ConfigError(experiment, problems)
    return variants


def swept_seed(point: dict[str, str], seed: int) -> int:
    """The seed of a grid point: its ``seed`` value where the grid sweeps it, else ``seed``."""
    if "seed" not in point:
        return seed
    _, value = parse_override(f"seed={point['seed']}")
    if isinstance(value, bool) or not isinstance(value, int) or not 0 <= value < 2**32:
        raise ConfigError("--grid", [f"seed = {point['seed']}: must be an integer in "
                                     "[0, 2^32)"])
    return value


@dataclass
class _Worker:
    """A worker process's own state: whether it runs a variant now, and whether the sweep
    has stopped it (a stopped worker never starts another run)."""

    running: bool = False
    stopped: bool = False


#: This process's worker state (None outside a worker).
_worker: _Worker | None = None


def _stop_worker(signum, frame) -> None:
    """A worker's SIGTERM handler: stop the run where it is, as Ctrl-C would (its
    recording is closed on the way out, and then the worker ends); an idle worker ends.
    Once: the pool sends its other workers SIGTERM again when one ends, which must not
    cut a recording's closing short."""
    signal.signal(signal.SIGTERM, signal.SIG_IGN)
    if _worker is not None and _worker.running:
        _worker.stopped = True
        raise KeyboardInterrupt
    os._exit(0)


def _worker_setup() -> None:
    """A worker leaves Ctrl-C to the sweep (which stops it) and stops on SIGTERM."""
    global _worker
    _worker = _Worker()
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, _stop_worker)


STOPPED = "stopped: the sweep was interrupted (its recording so far is kept)"


def run_variant(variant: Variant) -> Row:
    """Run one variant to its recording (in whatever process or worker holds it)."""
    from burnsim.recording.rerun_recorder import RerunRecorder
    from burnsim.run.simulate import simulate

    row = Row(variant)
    recorder = None
    if _worker is not None:
        if _worker.stopped:  # this worker was stopped while it started a run:
            os._exit(0)  # the next one queued to it is not begun
        _worker.running = True
    try:
        config = variant.load()
        live = None
        if variant.live is not None:
            from burnsim.recording.sinks import Live, LiveSession

            live = LiveSession(Live(connect=variant.live))
        recorder = RerunRecorder(variant.out, config, live)
        result = simulate(config, recorder=recorder)
    except (NonFiniteStateError, BurnsimError) as exc:
        row.error = str(exc)
        row.recorded = recorder is not None and recorder.written
        return row
    except KeyboardInterrupt:
        if _worker is not None:  # a worker the sweep stopped: its recording is
            os._exit(0)  # closed; the sweep finds it and writes its row
        raise
    finally:
        if _worker is not None:
            _worker.running = False
    row.recorded = recorder.written
    row.wall_time = result.build_time + result.wall_time
    row.steps_per_s = result.steps / result.wall_time if result.wall_time > 0 else 0.0
    row.final = result.final_metrics()
    row.series = {name: np.asarray(values) for name, values in result.metrics.items()}
    row.times = np.asarray(result.times)
    return row


def execute(variants: list[Variant], on_row: Callable[[Row], None],
            workers: int | None = None, scheduler: str | None = None) -> None:
    """Run the variants, handing each row to ``on_row`` as its run ends: on ``workers``
    local processes (default: the cores; 1 runs here, in this process), or on the Dask
    scheduler at ``scheduler``.

    Stopped (KeyboardInterrupt: Ctrl-C, or SIGTERM where the caller raises it), the runs
    not started are cancelled, the running ones stopped and their processes ended; each
    stopped run whose recording was written gets a row saying so; then the exception
    goes on."""
    reported: set[int] = set()

    def report(row: Row) -> None:
        if row.variant.index not in reported:
            reported.add(row.variant.index)
            on_row(row)

    try:
        if scheduler is not None:
            _on_dask(variants, scheduler, report)
        elif (workers or os.cpu_count() or 1) == 1:
            for variant in variants:
                report(run_variant(variant))
        else:
            _on_pool(variants, min(workers or os.cpu_count() or 1, len(variants)), report)
    except KeyboardInterrupt:
        for variant in variants:  # a run stopped before it could report: its recording
            for partial in variant.out.parent.glob(f".{variant.out.name}.*.partial.rrd"):
                partial.unlink(missing_ok=True)  # a run killed before it could close
            if variant.index not in reported and variant.out.is_file():
                report(Row(variant, recorded=True, error=STOPPED))
        raise


#: Seconds a stopped worker has to close its recording before it is killed.
WORKER_GRACE = 30.0


def _on_pool(variants: list[Variant], workers: int, report: Callable[[Row], None]) -> None:
    pool = ProcessPoolExecutor(max_workers=workers, initializer=_worker_setup)
    futures = [pool.submit(run_variant, v) for v in variants]
    try:
        for future in as_completed(futures):
            report(future.result())
    except KeyboardInterrupt:
        # The pool has no public way to stop a running task: end its processes (each
        # closes its recording on SIGTERM), and kill any that do not end in time.
        processes = list((getattr(pool, "_processes", None) or {}).values())
        pool.shutdown(wait=False, cancel_futures=True)  # the runs not started
        for process in processes:
            process.terminate()
        for process in processes:
            process.join(WORKER_GRACE)
            if process.is_alive():
                process.kill()
        pool.shutdown(wait=True)
        for future in futures:  # runs that ended before the stop was seen
            if future.done() and not future.cancelled() and future.exception() is None:
                report(future.result())
        raise
    pool.shutdown(wait=True)


def _on_dask(variants: list[Variant], scheduler: str, report: Callable[[Row], None]) -> None:
    try:
        from distributed import Client
        from distributed import as_completed as dask_completed
    except ImportError:
        raise BurnsimError("--scheduler needs Dask distributed: pip install "
                           "'burnsim[cluster]'") from None
    try:
        client = Client(scheduler, timeout="10s")
    except (OSError, TimeoutError, ValueError) as exc:
        raise BurnsimError(f"--scheduler {scheduler}: cannot connect ({exc})") from None
    futures = client.map(run_variant, variants, pure=False)
    try:
        for future in dask_completed(futures):
            report(future.result())
    finally:
        client.cancel([f for f in futures if not f.done()])
        client.close()


def earlier_sweep(out: Path, variants: list[Variant]) -> list[str]:
    """The files in ``out`` that this sweep would replace, by name: an earlier sweep's
    table, overlay and the recordings its table lists, and any file a run of this one
    would write over. Other files are never touched. Empty when ``out`` holds none."""
    if not out.is_dir():
        return []
    found = {name for name in ("results.csv", "sweep.rrd") if (out / name).is_file()}
    table = out / "results.csv"
    if table.is_file():
        try:
            with table.open(newline="") as handle:
                listed = [row.get("recording") or "" for row in csv.DictReader(handle)]
        except (OSError, UnicodeDecodeError, csv.Error):
            listed = []
        found |= {Path(path).name for path in listed
                  if path and Path(path).parent.resolve() == out.resolve()
                  and Path(path).is_file()}
    found |= {v.out.name for v in variants if v.out.is_file()}
    return sorted(found)


def table_columns(rows: list[Row]) -> list[str]:
    """CSV columns: the grid paths, repeat, seed, timings, every metric, recording, error
    (a swept seed is the seed column: each run's own)."""
    paths = [path for path, _ in rows[0].variant.settings if path != "seed"] if rows else []
    metrics = sorted({name for row in rows for name in row.final})
    return ["run", *paths, "repeat", "seed", "wall_time_s", "steps_per_s", *metrics,
            "recording", "error"]


def write_table(rows: list[Row], path: Path) -> None:
    """The results table as CSV, one row per run in sweep order, written beside ``path``
    and renamed onto it: the table is always whole, rewritten as each run ends."""
    columns = table_columns(rows)
    partial = path.with_name(f".{path.name}.{os.getpid()}.partial")
    with partial.open("w", newline="") as handle:
        writer = csv.DictWriter(handle, fieldnames=columns)
        writer.writeheader()
        for row in sorted(rows, key=lambda r: r.variant.index):
            v = row.variant
            line = {"run": v.index, "repeat": v.repeat, "seed": v.seed,
                    "wall_time_s": f"{row.wall_time:.3f}", "steps_per_s": f"{row.steps_per_s:.1f}",
                    "recording": str(v.out) if row.recorded else "", "error": row.error}
            line.update({path: shown(value) for path, value in v.settings if path != "seed"})
            line.update({name: repr(value) for name, value in row.final.items()})
            writer.writerow(line)
    os.replace(partial, path)
