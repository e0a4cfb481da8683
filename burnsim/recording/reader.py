"""Reading a burnsim recording back with Rerun's own offline reader (no viewer, no server)."""

from __future__ import annotations

import json
import warnings
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from rerun.chunk import RrdReader

from burnsim.errors import BurnsimError
from burnsim.recording.layout import PROPERTIES, STATUS_PROPERTIES, SWEEP_PROPERTIES

_PROPERTY = f"property:{PROPERTIES}:"
SCALARS = ":Scalars:scalars"  # the column of a metric's values


def open_store(path: str | Path):
    """The recording's chunk store, or a BurnsimError for a missing or unreadable file."""
    path = Path(path)
    if path.is_dir():
        raise BurnsimError(f"{path}: is a directory; give a .rrd file")
    if not path.is_file():
        raise BurnsimError(f"{path}: no such file")
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            reader = RrdReader(path)
        entries = [e for e in reader.recordings() if e.application_id == "burnsim"]
        if not entries:
            raise BurnsimError(f"{path}: holds no burnsim recording")
        return reader.stream(store=entries[0]).collect()
    except BurnsimError:
        raise
    except Exception as exc:  # rerun's decoder raises several error types on corrupt input
        raise BurnsimError(f"{path}: not a readable Rerun recording ({exc})") from None


def open_run(path: str | Path):
    """:func:`open_store` of one run's recording; a sweep's overlay is refused, naming
    the recordings of its runs."""
    store = open_store(path)
    sweep = read_sweep(store)
    if sweep is not None:
        raise BurnsimError(f"{path}: is the metrics overlay of a sweep of {len(sweep.runs)} "
                           f"runs of {sweep.experiment}, not one run; give two runs' "
                           f"recordings (this sweep's are {sweep.recordings_hint()})")
    return store


@dataclass
class SweepSummary:
    """What a sweep's overlay (``sweep.rrd``) holds: its experiment and, per run, its
    label (overrides and seed) and recording."""

    path: Path
    experiment: str
    runs: list[str]
    recordings: list[str]

    def recordings_hint(self) -> str:
        shown = self.recordings[:2]
        more = f", ... ({len(self.recordings)} in all)" if len(self.recordings) > 2 else ""
        return ", ".join(shown) + more if shown else "beside it"

    def format(self) -> str:
        lines = [f"file           {self.path}",
                 f"sweep overlay  {len(self.runs)} runs of {self.experiment}, every metric "
                 "overlaid (open it in the viewer)",
                 "runs:"]
        lines += [f"  {label:<40} {recording}"
                  for label, recording in zip(self.runs, self.recordings, strict=True)]
        return "\n".join(lines)


def read_sweep(store, path: str | Path = "") -> SweepSummary | None:
    """The sweep a store is the overlay of, or None for a run's recording."""
    table = _table(store, None, f"/__properties/{SWEEP_PROPERTIES}")
    if table.num_rows == 0:
        return None
    prefix = f"property:{SWEEP_PROPERTIES}:"
    found = {name[len(prefix):]: value[0] for name, value in table.to_pylist()[0].items()
             if name.startswith(prefix) and value}
    if not found:
        return None
    return SweepSummary(Path(path), str(found.get("experiment")),
                        json.loads(found.get("runs", "[]")),
                        json.loads(found.get("recordings", "[]")))


def _table(store, index: str | None, contents: str):
    return store.reader(index, contents=contents).to_arrow_table()


def read_entities(store) -> list[str]:
    """Entity paths that hold data (properties excluded), sorted."""
    return sorted(p for p in store.schema().entity_paths() if not p.startswith("/__"))


def read_properties(store) -> dict[str, Any]:
    """The burnsim recording properties: experiment, config (parsed), hash, seed, versions."""
    table = _table(store, None, f"/__properties/{PROPERTIES}")
    if table.num_rows == 0:
        raise BurnsimError("recording has no burnsim properties")
    row = table.to_pylist()[0]
    found = {name[len(_PROPERTY):]: value[0] for name, value in row.items()
             if name.startswith(_PROPERTY) and value}
    if "config" not in found:
        raise BurnsimError(INCOMPLETE)
    found["config"] = json.loads(found["config"])
    return found


#: Why a recording lacks what every finished one holds.
INCOMPLETE = ("incomplete recording: it lacks the run's properties (it is still being "
              "written, or its writer was killed before it closed it)")


def read_status(store) -> str:
    """How the run ended, in words: ``complete``, ``interrupted at step k of N (t = T
    s)``, ``failed at step k ...: why``, or ``incomplete`` where the recording was never
    closed (its writer killed, or still running)."""
    table = _table(store, None, f"/__properties/{STATUS_PROPERTIES}")
    prefix = f"property:{STATUS_PROPERTIES}:"
    found = ({name[len(prefix):]: value[0] for name, value in table.to_pylist()[0].items()
              if name.startswith(prefix) and value} if table.num_rows else {})
    status = found.get("status")
    if status is None:
        return "incomplete (never closed: its writer was killed, or is still running)"
    if status == "complete":
        return "complete"
    where = (f" at step {found.get('last_step')} of {found.get('total_steps')} "
             f"(t = {float(found.get('last_time', 0.0)):.3f} s)")
    reason = f": {found['reason']}" if status == "failed" and found.get("reason") else ""
    return f"{status}{where}{reason}"


def read_metrics(store) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """Every ``/metrics/<name>`` series: name -> (steps (K,) int64, values (K,) float64)."""
    return _metric_series(store, "step")


def read_timed_metrics(store) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """Every ``/metrics/<name>`` series on simulated time: name -> (times (K,) float64
    [s], values (K,) float64)."""
    return _metric_series(store, "sim_time")


def _metric_series(store, index: str) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """The metric series against ``index``: ``step`` (int64) or ``sim_time`` [s], in the
    order of the steps."""
    table = _table(store, "step", "/metrics/**")
    if table.num_rows == 0:
        return {}
    if index == "step":
        at = np.asarray(table.column("step").to_pylist(), dtype=np.int64)
    else:
        at = table.column("sim_time").cast("int64").to_numpy(zero_copy_only=False) * 1e-9
    series = {}
    for name in table.column_names:
        if not (name.startswith("/metrics/") and name.endswith(SCALARS)):
            continue  # the series' names and colours are logged beside their values
        cells = table.column(name).to_pylist()
        keep = np.array([bool(c) for c in cells], dtype=bool)
        values = np.array([c[0] for c in cells if c], dtype=np.float64)
        series[name[len("/metrics/"):].split(":")[0]] = (at[keep], values)
    return series


def read_frames(store) -> tuple[np.ndarray, np.ndarray]:
    """Steps (F,) int64 and simulated times (F,) float64 [s] of the recorded frames."""
    table = _table(store, "step", "/**")
    steps = np.asarray(table.column("step").to_pylist(), dtype=np.int64)
    times = table.column("sim_time").cast("int64").to_numpy(zero_copy_only=False) * 1e-9
    order = np.argsort(steps)
    return steps[order], times[order]


def read_sheet_meshes(store, entity: str = "/sheet/mesh"):
    """The recorded sheet mesh, frame by frame: ``(step, positions (P, 3) float64 [m],
    triangles (T, 3) int64)`` for every frame that logged its positions, in step order,
    with the triangles last logged at or before it (they are logged when holes open)."""
    table = _table(store, "step", entity)
    positions = table.column(f"{entity}:Mesh3D:vertex_positions").to_pylist()
    triangles = table.column(f"{entity}:Mesh3D:triangle_indices").to_pylist()
    steps = table.column("step").to_pylist()
    latest = None
    for k in np.argsort(steps, kind="stable"):
        if triangles[k]:
            latest = np.asarray(triangles[k], dtype=np.int64)
        if positions[k] and latest is not None:
            yield int(steps[k]), np.asarray(positions[k], dtype=np.float64), latest


@dataclass
class RecordingSummary:
    """What ``burnsim inspect`` prints."""

    path: Path
    properties: dict[str, Any]
    status: str
    frames: int
    sim_time: float
    final_metrics: dict[str, float]

    def format(self) -> str:
        props = self.properties
        lines = [
            f"file           {self.path}",
            f"experiment     {props.get('experiment')}",
            f"config hash    {props.get('config_hash')}",
            f"seed           {props.get('seed')}",
            f"status         {self.status}",
            f"versions       burnsim {props.get('burnsim_version')}, "
            f"rerun {props.get('rerun_version')}",
            f"frames         {self.frames}",
            f"simulated time {self.sim_time:.3f} s",
            "final metrics:",
        ]
        lines += [f"  {name:<22} {value:.6g}" for name, value in self.final_metrics.items()]
        return "\n".join(lines)


def read_summary(path: str | Path) -> RecordingSummary | SweepSummary:
    """Summarise a recording: properties, frame count, last simulated time, final metrics;
    or, for a sweep's overlay, its runs."""
    store = open_store(path)
    sweep = read_sweep(store, path)
    if sweep is not None:
        return sweep
    try:
        properties = read_properties(store)
        steps, times = read_frames(store)
        metrics = read_metrics(store)
    except BurnsimError as exc:
        raise BurnsimError(f"{path}: {exc}") from None
    except Exception as exc:
        raise BurnsimError(f"{path}: not a burnsim recording ({exc})") from None
    final = {name: float(values[-1]) for name, (_, values) in sorted(metrics.items())
             if values.size}
    return RecordingSummary(Path(path), properties, read_status(store), int(steps.size),
                            float(times[-1]) if times.size else 0.0, final)
