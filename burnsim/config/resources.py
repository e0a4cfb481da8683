"""What a run needs of the machine: an estimate of its peak memory, and what there is.

The estimate is a sum of terms fitted to the peak resident memory of runs measured
on a 2-core Linux machine (``burnsim`` imported and a few steps taken; the suite
checks it within 20% on a few sizes):

- the process itself (Python, NumPy, SciPy, Numba and its compiled kernels,
  pydantic): ``PROCESS_BYTES``;
- per padded cell, ``(N + 4)^2`` of them: ``FLAT_BYTES_PER_CELL`` for a flat
  sheet (front, speeds, states, grain), ``LATTICE_BYTES_PER_CELL`` when a lattice
  deforms it (the cells' FFD weights, positions and normals besides);
- the lattice, ``V`` vertices: the implicit solver's sparse LU grows as
  ``IMPLICIT_BYTES_578 (V / 578)^1.03`` (578 vertices: a 16 x 16 lattice; with its
  symmetric minimum-degree ordering the factor grows about as the lattice), the
  other schemes' springs and buffers as ``OTHER_BYTES_PER_VERTEX V``; with self-contact, the
  midsurface scheme's fold contact's pairs (:mod:`burnsim.shell.fold_contact`; counted for
  the symplectic scheme too, which has none), as their build's peak,
  ``FOLD_BYTES_PER_COUPLE`` for each of the ``V / 2`` couples (8.5-9.6 KB a couple by
  tracemalloc on 17^2 and 49^2 couples);
- fire particles: ``PARTICLE_BYTES`` for every slot of the pool (an upper
  bound: a pool is written, and so resident, only as it fills);
- the metric history, every metric at each frame (:func:`frame_count`):
  ``HISTORY_BYTES_PER_VALUE`` per metric and frame (a float64, up to twice over while its
  arrays grow by doubling), for
  at most ``METRICS_FLAT``, ``METRICS_LATTICE`` or ``METRICS_COMPARISON`` metrics (the
  suite checks these bounds against what each experiment records).
"""

from __future__ import annotations

import math
from pathlib import Path

from burnsim.config.experiment import Experiment

PROCESS_BYTES = 184 * 2**20
FLAT_BYTES_PER_CELL = 165
LATTICE_BYTES_PER_CELL = 310
IMPLICIT_BYTES_578 = 10.3 * 2**20
IMPLICIT_GROWTH = 1.03
OTHER_BYTES_PER_VERTEX = 6_500
FOLD_BYTES_PER_COUPLE = 9_600
PARTICLE_BYTES = 80
HISTORY_BYTES_PER_VALUE = 16
METRICS_FLAT = 6
METRICS_LATTICE = 24
METRICS_COMPARISON = 36


def metrics_bound(config: Experiment) -> int:
    """Most metrics a run of ``config`` records (an upper bound)."""
    if config.lattice is None:
        return METRICS_FLAT
    return METRICS_COMPARISON if config.lattice.model == "both" else METRICS_LATTICE


def frame_count(config: Experiment) -> int:
    """Most frames a run of ``config`` takes its metrics at: t = 0, one each time
    ``t * recording.frame_rate`` passes a whole number, and the last step; one a step at most."""
    steps = config.total_steps
    crossings = math.floor(steps * config.dt * config.recording.frame_rate + 1e-9)
    return min(steps + 1, crossings + 2)


def history_bytes(config: Experiment) -> float:
    """Memory of the metric history at its largest [bytes]."""
    return HISTORY_BYTES_PER_VALUE * frame_count(config) * (metrics_bound(config) + 1)


def estimated_peak_bytes(config: Experiment) -> float:
    """Peak resident memory [bytes] of a run of ``config`` (see the module docstring)."""
    padded = (config.sheet.cells + 4) ** 2
    total = PROCESS_BYTES
    lattice = config.lattice
    if lattice is None:
        total += FLAT_BYTES_PER_CELL * padded
    else:
        total += LATTICE_BYTES_PER_CELL * padded
        vertices = 2 * (lattice.nx + 1) * (lattice.ny + 1)
        if config.integrator.traits.factorises:
            total += IMPLICIT_BYTES_578 * (vertices / 578) ** IMPLICIT_GROWTH
        else:
            total += OTHER_BYTES_PER_VERTEX * vertices
        if lattice.self_contact is not None:
            total += FOLD_BYTES_PER_COUPLE * vertices / 2
    if config.particles is not None:
        total += PARTICLE_BYTES * config.particles.capacity
    return total + history_bytes(config)


def available_bytes() -> float | None:
    """Memory this machine can give a new process [bytes]: ``MemAvailable`` from
    ``/proc/meminfo`` on Linux, else None (not known: nothing is refused)."""
    try:
        for line in Path("/proc/meminfo").read_text().splitlines():
            if line.startswith("MemAvailable:"):
                return float(line.split()[1]) * 1024
    except OSError:
        return None
    return None


def memory_problem(config: Experiment) -> tuple[str, str] | None:
    """Why this machine cannot run ``config`` (its estimated peak memory does not fit in
    what is available) as (the field to change, the reason), or None."""
    needed, free = estimated_peak_bytes(config), available_bytes()
    if free is None or needed <= free:
        return None
    if history_bytes(config) > needed / 2:
        field = "steps" if config.steps is not None else "duration"
        return field, (f"{config.total_steps:,} steps keep a metric history of about "
                f"{history_bytes(config) / 2**30:.1f} GiB ({frame_count(config):,} frames at "
                f"recording.frame_rate = {config.recording.frame_rate:g}), more than the "
                f"{free / 2**30:.1f} GiB this machine has available; use a lower "
                "recording.frame_rate, a larger dt or a shorter duration")
    lattice = config.lattice
    size = f"sheet.cells = {config.sheet.cells}" + (
        f" with a {lattice.nx} x {lattice.ny} lattice ({config.integrator.scheme})"
        if lattice is not None else "")
    return "sheet.cells", (f"{size} needs about {needed / 2**30:.1f} GiB of memory, more than the "
            f"{free / 2**30:.1f} GiB this machine has available; use fewer cells or a "
            "coarser lattice")
