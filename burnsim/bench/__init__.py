"""Benchmarks: speed against error, printed as tables (never asserted in tests).

One module per suite: :mod:`~burnsim.bench.spread` (front solvers against exact arrival
times, spread-only scaling, the speed-against-error plot), :mod:`~burnsim.bench.particles`
(eq. 2, exact and binned), :mod:`~burnsim.bench.materials` (each sheet's bending length, as
Peirce's cantilever measures it), :mod:`~burnsim.bench.integrators` (stability,
cost and error of each scheme), :mod:`~burnsim.bench.swing` (how each scheme keeps a
swing's energy), :mod:`~burnsim.bench.lattice` (whether a scene's shape converges as its
lattice is refined) and :mod:`~burnsim.bench.scene_speed` (every experiment's steps/s and
where they go); :mod:`~burnsim.bench.tables` holds what they share. ``burnsim bench``
(:mod:`burnsim.cli.bench`) runs them.
"""

from burnsim.bench.integrators import (
    SHIPPED_SETS,
    integrator_rows,
    integrator_step_time,
    largest_stable_dt,
)
from burnsim.bench.lattice import lattice_rows
from burnsim.bench.materials import material_rows, peirce_bending_length, swing_rows
from burnsim.bench.particles import particle_heat_timing
from burnsim.bench.scene_speed import PROCESSES, scene_rows
from burnsim.bench.spread import (
    SPEED,
    case_fields,
    dense_rule_times,
    plot_speed_error,
    point_source_case,
    scaling_rows,
    skfmm_times,
    spread_accuracy,
    spread_rows,
    spread_step_time,
)
from burnsim.bench.swing import swing_energy_rows
from burnsim.bench.tables import format_table, markdown_table

__all__ = ["PROCESSES", "SHIPPED_SETS", "SPEED", "case_fields", "dense_rule_times",
           "format_table", "integrator_rows", "integrator_step_time", "largest_stable_dt",
           "lattice_rows",
           "markdown_table", "material_rows", "particle_heat_timing", "peirce_bending_length",
           "plot_speed_error", "point_source_case", "scaling_rows", "scene_rows", "skfmm_times",
           "spread_accuracy", "spread_rows", "spread_step_time", "swing_energy_rows",
           "swing_rows"]
