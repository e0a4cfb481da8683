"""The overlay recording of a sweep: every run's metrics in one plot per metric.

Rerun shows recordings one at a time, so a sweep also writes ``sweep.rrd``: the series
of metric ``m`` of run ``i`` at ``/metrics/<m>/run-<i>`` (named by the run's overrides),
and a blueprint with one time-series view per metric over ``/metrics/<m>/**``, so
opening it overlays the runs. A run has one colour in every view. Timelines ``step`` and
``sim_time`` as in a run. Its properties (``burnsim_sweep``) name the experiment, each run's
label and its recording, so the reader knows it for an overlay.
"""

from __future__ import annotations

import json
import os
from pathlib import Path

import numpy as np
import rerun as rr
import rerun.blueprint as rrb

from burnsim.recording.layout import (
    APPLICATION_ID,
    LEGEND,
    SWEEP_PROPERTIES,
    series_colour,
    with_stable_ids,
)


def write_overlay(path: Path, name: str,
                  runs: list[tuple[str, np.ndarray, dict, str]]) -> None:
    """Write the overlay of ``runs``: (label, sim_time (S,) [s], metric -> (S,), the run's
    recording) each."""
    metrics = sorted({m for _, _, series, _ in runs for m in series if "/" not in m})
    partial = path.with_name(f".{path.name}.{os.getpid()}.partial.rrd")
    stream = rr.RecordingStream(APPLICATION_ID, recording_id=f"{name}-sweep")
    stream.set_log_time_enabled(False)
    views = [rrb.TimeSeriesView(name=m, origin=f"/metrics/{m}", plot_legend=LEGEND)
             for m in metrics]
    layout = rrb.Blueprint(rrb.Grid(*views), collapse_panels=False)
    stream.save(partial, default_blueprint=with_stable_ids(layout, f"{name}-sweep"))
    stream.send_property(SWEEP_PROPERTIES, rr.AnyValues(
        experiment=name, runs=json.dumps([run[0] for run in runs]),
        recordings=json.dumps([run[3] for run in runs])))
    for index, (label, times, series, _) in enumerate(runs):
        steps = np.arange(len(times))
        indexes = [rr.TimeColumn("step", sequence=steps),
                   rr.TimeColumn("sim_time", duration=times)]
        for metric in metrics:
            if metric not in series:
                continue
            entity = f"/metrics/{metric}/run-{index}"
            stream.log(entity, rr.SeriesLines(names=label, colors=series_colour(index)),
                       static=True)
            stream.send_columns(entity, indexes=indexes, columns=rr.Scalars.columns(
                scalars=np.asarray(series[metric], np.float64)))
    stream.flush()
    stream.disconnect()
    os.replace(partial, path)
