"""Two recordings side by side, metric by metric: what a changed parameter did.

Pure functions of the metric series that :func:`burnsim.recording.reader.read_metrics`
reads back (name -> (steps, values)); only the reader touches Rerun.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from burnsim.errors import BurnsimError

Series = dict[str, tuple[np.ndarray, np.ndarray]]


@dataclass(frozen=True)
class MetricComparison:
    """One metric of two runs.

    Attributes:
        name: the metric.
        final_a, final_b: its last recorded value in each run.
        largest: the largest ``|a - b|`` over the steps both recorded.
        step: the step where that difference is largest.
        agree: whether ``|a - b| <= rtol * max(|a|, |b|)`` at every common step.
    """

    name: str
    final_a: float
    final_b: float
    largest: float
    step: int
    agree: bool


def compare_series(a: Series, b: Series, names: list[str] | None,
                   rtol: float) -> tuple[list[MetricComparison], list[str], list[str]]:
    """Compare ``names`` (default: every metric both hold) at the steps both recorded.

    Returns the comparisons and the metrics only ``a`` and only ``b`` hold; a
    named metric that either lacks is a BurnsimError.
    """
    if names:
        for name in names:
            for label, series in (("first", a), ("second", b)):
                if name not in series:
                    raise BurnsimError(f"--metric {name}: not in the {label} recording "
                                       f"(it has: {', '.join(sorted(series))})")
        chosen = list(dict.fromkeys(names))
    else:
        chosen = sorted(set(a) & set(b))
    rows = []
    for name in chosen:
        (steps_a, values_a), (steps_b, values_b) = a[name], b[name]
        common, in_a, in_b = np.intersect1d(steps_a, steps_b, return_indices=True)
        if common.size == 0:
            raise BurnsimError(f"metric {name}: the recordings share no recorded step")
        x, y = values_a[in_a], values_b[in_b]
        gap = np.abs(x - y)
        worst = int(np.argmax(gap))
        scale = np.maximum(np.abs(x), np.abs(y))
        rows.append(MetricComparison(name, float(values_a[-1]), float(values_b[-1]),
                                     float(gap[worst]), int(common[worst]),
                                     bool(np.all(gap <= rtol * scale))))
    only_a = [] if names else sorted(set(a) - set(b))
    only_b = [] if names else sorted(set(b) - set(a))
    return rows, only_a, only_b


def compare_recordings(first: str | Path, second: str | Path, names: list[str] | None,
                       rtol: float) -> tuple[list[MetricComparison], list[str], list[str]]:
    """:func:`compare_series` of two ``.rrd`` files, read with Rerun's reader."""
    from burnsim.recording.reader import open_store, read_metrics

    return compare_series(read_metrics(open_store(first)), read_metrics(open_store(second)),
                          names, rtol)
