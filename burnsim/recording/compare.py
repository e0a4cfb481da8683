"""Two recordings side by side, metric by metric: what a changed parameter did.

Runs are compared at the same simulated times, never by step index, so two runs at
different ``dt`` or frame rates are compared where both recorded. Pure functions of the
metric series that :func:`burnsim.recording.reader.read_timed_metrics` reads back
(name -> (times, values)) and of the runs' properties; only the reader touches Rerun.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from burnsim.errors import BurnsimError

Series = dict[str, tuple[np.ndarray, np.ndarray]]

#: Two recorded times closer than this share of the finer run's frame spacing are the
#: same time [1] (times are stored in whole nanoseconds, and k dt rounds differently).
SAME_TIME = 0.25


@dataclass(frozen=True)
class MetricComparison:
    """One metric of two runs.

    Attributes:
        name: the metric.
        final_a, final_b: its last recorded value in each run.
        largest: the largest ``|a - b|`` over the times both recorded and at the end.
        time: the simulated time [s] of that difference (the first run's last time when
            it is the final values').
        agree: whether ``|a - b| <= rtol * max(|a|, |b|)`` at every common time and at
            the end, over the same span of time.
        note: why it disagrees beyond its values (a different span, no common time).
    """

    name: str
    final_a: float
    final_b: float
    largest: float
    time: float
    agree: bool
    note: str = ""


def common_times(times_a: np.ndarray, times_b: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Indices ``(in_a, in_b)`` of the times [s] both sorted series recorded (to within
    :data:`SAME_TIME` of the finer spacing)."""
    if times_a.size == 0 or times_b.size == 0:
        return np.zeros(0, np.int64), np.zeros(0, np.int64)
    spacings = [np.diff(t).min() for t in (times_a, times_b) if t.size > 1]
    tolerance = SAME_TIME * min(spacings) if spacings else 1e-9
    nearest = np.clip(np.searchsorted(times_b, times_a), 1, max(times_b.size - 1, 1))
    left = np.clip(nearest - 1, 0, times_b.size - 1)
    right = np.clip(nearest, 0, times_b.size - 1)
    pick = np.where(np.abs(times_b[left] - times_a) <= np.abs(times_b[right] - times_a),
                    left, right)
    close = np.abs(times_b[pick] - times_a) <= tolerance
    return np.flatnonzero(close), pick[close]


def compare_metric(name: str, a: tuple[np.ndarray, np.ndarray],
                   b: tuple[np.ndarray, np.ndarray], rtol: float) -> MetricComparison:
    """One metric of two runs, at their common times and at their ends."""
    (times_a, values_a), (times_b, values_b) = a, b
    in_a, in_b = common_times(times_a, times_b)
    final_a, final_b = float(values_a[-1]), float(values_b[-1])
    gaps = np.append(np.abs(values_a[in_a] - values_b[in_b]), abs(final_a - final_b))
    scale = np.append(np.maximum(np.abs(values_a[in_a]), np.abs(values_b[in_b])),
                      max(abs(final_a), abs(final_b)))
    at = np.append(times_a[in_a], times_a[-1])
    worst = int(np.argmax(gaps))
    note = ""
    if in_a.size == 0:
        note = "no simulated time in common"
    elif in_a[-1] != times_a.size - 1 or in_b[-1] != times_b.size - 1:
        note = (f"recorded to {times_a[-1]:.4g} s against {times_b[-1]:.4g} s")
    agree = not note and bool(np.all(gaps <= rtol * scale))
    return MetricComparison(name, final_a, final_b, float(gaps[worst]), float(at[worst]),
                            agree, note)


def compare_series(a: Series, b: Series, names: list[str] | None,
                   rtol: float) -> list[MetricComparison]:
    """Compare ``names`` (default: every metric either holds) at the times both recorded.

    Returns the comparisons; a metric that only one run holds is among them, as one that
    does not agree and says which run holds it. A named metric that either lacks is a
    BurnsimError.
    """
    if names:
        for name in names:
            for label, series in (("first", a), ("second", b)):
                if name not in series:
                    raise BurnsimError(f"--metric {name}: not in the {label} recording "
                                       f"(it has: {', '.join(sorted(series))})")
        chosen = list(dict.fromkeys(names))
    else:
        chosen = sorted(set(a) | set(b))
    rows = []
    for name in chosen:
        if name in a and name in b:
            rows.append(compare_metric(name, a[name], b[name], rtol))
            continue
        held, label = (a, "first") if name in a else (b, "second")
        times, values = held[name]
        final = float(values[-1]) if values.size else float("nan")
        rows.append(MetricComparison(
            name, final if label == "first" else float("nan"),
            final if label == "second" else float("nan"), float("nan"),
            float(times[-1]) if times.size else float("nan"), False,
            f"only in the {label} recording"))
    return rows


#: Config fields :func:`run_differences` already names.
SAID = {"name", "dt", "duration", "steps", "recording.frame_rate"}


def _run_facts(properties: dict[str, Any], end: float) -> dict[str, str]:
    """What makes two runs comparable, as text: experiment, dt, length, frame rate."""
    config = properties.get("config") or {}
    recording = config.get("recording") or {}
    return {"experiment": str(properties.get("experiment")),
            "dt": f"{config.get('dt', float('nan')):.6g} s",
            "recorded time": f"{end:.6g} s",
            "frame rate": f"{recording.get('frame_rate', float('nan')):.6g} frames/s"}


def run_differences(properties_a: dict[str, Any], end_a: float,
                    properties_b: dict[str, Any], end_b: float) -> list[str]:
    """One line for each way the runs differ besides their metrics: another experiment,
    another dt, another length of simulated time, another frame rate."""
    facts_a, facts_b = _run_facts(properties_a, end_a), _run_facts(properties_b, end_b)
    return [f"{key} differs: {facts_a[key]} against {facts_b[key]}"
            for key in facts_a if facts_a[key] != facts_b[key]]


@dataclass(frozen=True)
class RecordingComparison:
    """What ``burnsim compare`` reports: the metrics (one that only one run holds says so)
    and the ways the runs differ besides (one line each)."""

    rows: list[MetricComparison]
    differences: list[str]

    @property
    def agree(self) -> bool:
        return all(r.agree for r in self.rows)


def compare_recordings(first: str | Path, second: str | Path, names: list[str] | None,
                       rtol: float) -> RecordingComparison:
    """:func:`compare_series` of two ``.rrd`` runs, read with Rerun's reader, and the
    ways the runs differ; a BurnsimError for a file that is not a run's recording."""
    from burnsim.recording.reader import (
        open_run,
        read_frames,
        read_properties,
        read_timed_metrics,
    )

    stores = [open_run(path) for path in (first, second)]
    properties = []
    for path, store in zip((first, second), stores, strict=True):
        try:
            properties.append(read_properties(store))
        except BurnsimError as exc:
            raise BurnsimError(f"{path}: {exc}") from None
    series = [read_timed_metrics(store) for store in stores]
    rows = compare_series(series[0], series[1], names, rtol)
    # the recorded time is the last frame's, whether or not the run recorded its metrics
    ends = [float(times[-1]) if times.size else 0.0
            for _, times in (read_frames(store) for store in stores)]
    differences = run_differences(properties[0], ends[0], properties[1], ends[1])
    if properties[0].get("config_hash") != properties[1].get("config_hash"):
        changed = [path for path in _changed_fields(properties[0].get("config") or {},
                                                    properties[1].get("config") or {})
                   if path not in SAID]
        if changed:
            more = f" and {len(changed) - 8} more" if len(changed) > 8 else ""
            differences.append("config differs in: " + ", ".join(changed[:8]) + more)
    return RecordingComparison(rows, differences)


def _changed_fields(a: Any, b: Any, prefix: str = "") -> list[str]:
    """Dotted paths of the config fields whose values differ."""
    if isinstance(a, dict) and isinstance(b, dict):
        return [path for key in sorted(set(a) | set(b))
                for path in _changed_fields(a.get(key), b.get(key), f"{prefix}{key}.")]
    return [] if json.dumps(a) == json.dumps(b) else [prefix.rstrip(".")]
