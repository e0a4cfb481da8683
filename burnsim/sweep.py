"""Parameter sweeps: the product of grids of overrides, each run to its own recording.

A sweep is planned and validated whole before anything runs (:func:`plan`); the runs
then go to a local process pool or a Dask distributed scheduler (:func:`execute`),
and each comes back as one row of the results table (:class:`Row`): the overrides,
seed, wall time, steps/s, the final value of every metric and the recording's path,
or the error that stopped it. A run never knows where it runs.
"""

from __future__ import annotations

import csv
import itertools
import os
from collections.abc import Iterator
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from burnsim.config.files import ConfigError, check_inputs, load_experiment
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
    """

    index: int
    experiment: str
    settings: tuple[tuple[str, str], ...]
    repeat: int
    seed: int
    out: Path

    @property
    def overrides(self) -> list[str]:
        return [f"{path}={value}" for path, value in self.settings]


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


def plan(experiment: str, grids: list[str], repeat: int, out_dir: Path) -> list[Variant]:
    """Every variant of the sweep, each validated as ``run`` would (config, files, memory);
    a ConfigError listing every invalid variant if any is, before anything runs."""
    if repeat < 1:
        raise ConfigError("--repeat", [f"--repeat {repeat}: must be at least 1"])
    axes = [parse_grid(text) for text in grids]
    paths = [path for path, _ in axes]
    if len(set(paths)) != len(paths):
        raise ConfigError("--grid", ["a field is given by two --grid options"])
    base = load_experiment(experiment)
    points = list(itertools.product(*[[(path, v) for v in values] for path, values in axes]))
    width = len(str(len(points) * repeat - 1))
    variants, problems = [], []
    for point, k in itertools.product(points, range(repeat)):
        index = len(variants)
        variant = Variant(index, experiment, tuple(point), k, base.seed + k,
                          out_dir / f"{base.name}-{index:0{width}d}.rrd")
        try:
            check_inputs(load_experiment(experiment, variant.overrides, seed=variant.seed),
                         experiment)
        except ConfigError as exc:
            problems += [f"run {index} ({', '.join(variant.overrides) or 'base'}): {p}"
                         for p in exc.problems]
        variants.append(variant)
    if problems:
        raise ConfigError(experiment, problems)
    return variants


def run_variant(variant: Variant) -> Row:
    """Run one variant to its recording (in whatever process or worker holds it)."""
    from burnsim.recording.rerun_recorder import RerunRecorder
    from burnsim.run.simulate import simulate

    row = Row(variant)
    recorder = None
    try:
        config = load_experiment(variant.experiment, variant.overrides, seed=variant.seed)
        recorder = RerunRecorder(variant.out, config)
        result = simulate(config, recorder=recorder)
    except (NonFiniteStateError, BurnsimError) as exc:
        row.error = str(exc)
        row.recorded = recorder is not None and recorder.written
        return row
    row.recorded = recorder.written
    row.wall_time = result.build_time + result.wall_time
    row.steps_per_s = result.steps / result.wall_time if result.wall_time > 0 else 0.0
    row.final = result.final_metrics()
    row.series = {name: np.asarray(values) for name, values in result.metrics.items()}
    row.times = np.asarray(result.times)
    return row


def execute(variants: list[Variant], workers: int | None = None,
            scheduler: str | None = None) -> Iterator[Row]:
    """Rows as the runs finish: on ``workers`` local processes (default: the cores; 1
    runs here, in this process), or on the Dask scheduler at ``scheduler``. Closing the
    iterator (Ctrl-C) cancels the runs not yet started."""
    if scheduler is not None:
        yield from _on_dask(variants, scheduler)
        return
    workers = workers or os.cpu_count() or 1
    if workers == 1:
        for variant in variants:
            yield run_variant(variant)
        return
    pool = ProcessPoolExecutor(max_workers=min(workers, len(variants)))
    try:
        for future in as_completed([pool.submit(run_variant, v) for v in variants]):
            yield future.result()
    finally:
        pool.shutdown(wait=True, cancel_futures=True)


def _on_dask(variants: list[Variant], scheduler: str) -> Iterator[Row]:
    try:
        from distributed import Client
        from distributed import as_completed as dask_completed
    except ImportError:
        raise BurnsimError("--scheduler needs Dask distributed: pip install "
                           "'burnsim[cluster]'") from None
    try:
        client = Client(scheduler, timeout="10s")
    except (OSError, TimeoutError) as exc:
        raise BurnsimError(f"--scheduler {scheduler}: cannot connect ({exc})") from None
    futures = client.map(run_variant, variants, pure=False)
    try:
        for future in dask_completed(futures):
            yield future.result()
    finally:
        client.cancel([f for f in futures if not f.done()])
        client.close()


def table_columns(rows: list[Row]) -> list[str]:
    """CSV columns: the grid paths, repeat, seed, timings, every metric, recording, error."""
    paths = [path for path, _ in rows[0].variant.settings] if rows else []
    metrics = sorted({name for row in rows for name in row.final})
    return ["run", *paths, "repeat", "seed", "wall_time_s", "steps_per_s", *metrics,
            "recording", "error"]


def write_table(rows: list[Row], path: Path) -> None:
    """The results table as CSV, one row per run in sweep order."""
    columns = table_columns(rows)
    with path.open("w", newline="") as handle:
        writer = csv.DictWriter(handle, fieldnames=columns)
        writer.writeheader()
        for row in sorted(rows, key=lambda r: r.variant.index):
            v = row.variant
            line = {"run": v.index, "repeat": v.repeat, "seed": v.seed,
                    "wall_time_s": f"{row.wall_time:.3f}", "steps_per_s": f"{row.steps_per_s:.1f}",
                    "recording": str(v.out) if row.recorded else "", "error": row.error}
            line.update(dict(v.settings))
            line.update({name: repr(value) for name, value in row.final.items()})
            writer.writerow(line)
