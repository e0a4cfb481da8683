"""Benchmarks: speed against error, printed as tables (never asserted in tests).

``burnsim bench`` (:mod:`burnsim.cli.bench`) runs them.
"""

from burnsim.bench.spread import (
    PROCESSES,
    SHIPPED_SETS,
    SPEED,
    case_fields,
    dense_rule_times,
    format_table,
    integrator_rows,
    integrator_step_time,
    largest_stable_dt,
    markdown_table,
    particle_heat_timing,
    plot_speed_error,
    point_source_case,
    scaling_rows,
    scene_rows,
    skfmm_times,
    spread_accuracy,
    spread_rows,
    spread_step_time,
)

__all__ = ["PROCESSES", "SHIPPED_SETS", "SPEED", "case_fields", "dense_rule_times",
           "format_table", "integrator_rows", "integrator_step_time", "largest_stable_dt",
           "markdown_table", "particle_heat_timing", "plot_speed_error", "point_source_case",
           "scaling_rows", "scene_rows", "skfmm_times", "spread_accuracy", "spread_rows",
           "spread_step_time"]
