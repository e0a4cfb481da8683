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
from burnsim.recording.rerun_recorder import PROPERTIES

_PROPERTY = f"property:{PROPERTIES}:"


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
    found["config"] = json.loads(found["config"])
    return found


def read_metrics(store) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """Every ``/metrics/<name>`` series: name -> (steps (K,) int64, values (K,) float64)."""
    table = _table(store, "step", "/metrics/**")
    steps = np.asarray(table.column("step").to_pylist(), dtype=np.int64) if table.num_rows else []
    series = {}
    for name in table.column_names:
        if not name.startswith("/metrics/"):
            continue
        cells = table.column(name).to_pylist()
        keep = np.array([bool(c) for c in cells], dtype=bool)
        values = np.array([c[0] for c in cells if c], dtype=np.float64)
        metric = name[len("/metrics/"):].split(":")[0]
        series[metric] = (np.asarray(steps)[keep], values)
    return series


def read_frames(store) -> tuple[np.ndarray, np.ndarray]:
    """Steps (F,) int64 and simulated times (F,) float64 [s] of the recorded frames."""
    table = _table(store, "step", "/**")
    steps = np.asarray(table.column("step").to_pylist(), dtype=np.int64)
    times = table.column("sim_time").cast("int64").to_numpy(zero_copy_only=False) * 1e-9
    order = np.argsort(steps)
    return steps[order], times[order]


@dataclass
class RecordingSummary:
    """What ``burnsim inspect`` prints."""

    path: Path
    properties: dict[str, Any]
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
            f"versions       burnsim {props.get('burnsim_version')}, "
            f"rerun {props.get('rerun_version')}",
            f"frames         {self.frames}",
            f"simulated time {self.sim_time:.3f} s",
            "final metrics:",
        ]
        lines += [f"  {name:<22} {value:.6g}" for name, value in self.final_metrics.items()]
        return "\n".join(lines)


def read_summary(path: str | Path) -> RecordingSummary:
    """Summarise a recording: properties, frame count, last simulated time, final metrics."""
    store = open_store(path)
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
    return RecordingSummary(Path(path), properties, int(steps.size),
                            float(times[-1]) if times.size else 0.0, final)
