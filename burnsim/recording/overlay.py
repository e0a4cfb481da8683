"""The overlay recording of a sweep: every run's metrics in one plot per metric.

Rerun shows recordings one at a time, so a sweep also writes ``sweep.rrd``: the series
of metric ``m`` of run ``i`` at ``/metrics/<m>/run-<i>`` (named by the run's overrides),
and a blueprint with one time-series view per metric over ``/metrics/<m>/**``, so
opening it overlays the runs. Timelines ``step`` and ``sim_time`` as in a run.
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import rerun as rr
import rerun.blueprint as rrb

from burnsim.recording.rerun_recorder import APPLICATION_ID, with_stable_ids


def write_overlay(path: Path, name: str, runs: list[tuple[str, np.ndarray, dict]]) -> None:
    """Write the overlay of ``runs``: (label, sim_time (S,) [s], metric -> (S,)) each."""
    metrics = sorted({m for _, _, series in runs for m in series if "/" not in m})
    partial = path.with_name(f".{path.name}.{os.getpid()}.partial.rrd")
    stream = rr.RecordingStream(APPLICATION_ID, recording_id=f"{name}-sweep")
    stream.set_log_time_enabled(False)
    views = [rrb.TimeSeriesView(name=m, origin=f"/metrics/{m}") for m in metrics]
    layout = rrb.Blueprint(rrb.Grid(*views), collapse_panels=False)
    stream.save(partial, default_blueprint=with_stable_ids(layout, f"{name}-sweep"))
    for index, (label, times, series) in enumerate(runs):
        steps = np.arange(len(times))
        indexes = [rr.TimeColumn("step", sequence=steps),
                   rr.TimeColumn("sim_time", duration=times)]
        for metric in metrics:
            if metric not in series:
                continue
            entity = f"/metrics/{metric}/run-{index}"
            stream.log(entity, rr.SeriesLines(names=label), static=True)
            stream.send_columns(entity, indexes=indexes, columns=rr.Scalars.columns(
                scalars=np.asarray(series[metric], np.float64)))
    stream.flush()
    stream.disconnect()
    os.replace(partial, path)
