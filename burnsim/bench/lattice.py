"""The lattice suite: does a scene's shape converge as its lattice is refined?

Each scene runs whole (fire, flames, its own settings) on lattices of ``n`` cells per side,
without a recording, and reports at its end what its shape is measured by
(:mod:`burnsim.run.metrics`): the lift of the material still on the sheet, its largest
displacement either way along the rest normal (out-of-plane), its mean height (a sag where
negative) and the share of cells burnt; the share of its curled couples held at
``lattice.max_curvature`` (:func:`burnsim.run.metrics.curvature_at_cap`: how much of the curl
the cap sets); the most couples turned over at any frame, the
crossings of its live sheet through itself at its end
(:func:`burnsim.run.metrics.sheet_crossings`: char burnt through may pass through the
sheet), the substeps of its last step and steps/s. Each row after the
first gives the change of each shape figure from the row before, over the finer lattice's
value: a shape that has converged changes by little.
"""

from __future__ import annotations

import numpy as np

#: The shape figures the suite compares between lattices, by metric name.
SHAPE = ("lift", "max_out_of_plane", "mean_height", "burnt_fraction")


def lattice_run(name: str, cells: int, seconds: float | None = None,
                overrides: tuple[str, ...] = ()) -> dict:
    """``name`` run on a lattice of ``cells`` per side (the sheet's cells at least as many),
    for ``seconds`` [s] if given, else its whole duration, with ``overrides``
    (``dotted.path=value``) on its settings (module docstring)."""
    from burnsim.config.files import load_experiment
    from burnsim.errors import BurnsimError
    from burnsim.run.metrics import sheet_crossings
    from burnsim.run.simulate import simulate

    row = {"experiment": name, "lattice": cells + 1}
    try:
        shipped = load_experiment(name, list(overrides))
        refined = [*overrides, f"lattice.nx={cells}", f"lattice.ny={cells}",
                   f"sheet.cells={max(shipped.sheet.cells, cells)}"]
        steps = None if seconds is None else max(1, round(seconds / shipped.dt))
        config = load_experiment(name, refined, steps=steps)
        result = simulate(config)
    except BurnsimError as exc:
        return {**row, "note": str(exc).splitlines()[0]}
    final = result.final_metrics()
    # a scene beside Melek's baseline keeps its own sheet's out-of-plane as ours/...
    shape = {key: float(final.get(key, final.get(f"ours/{key}", np.nan))) for key in SHAPE}
    return {**row, **shape,
            "at_cap": float(final.get("curvature_at_cap", np.nan)),
            "inverted": float(np.max(result.metrics["inverted_couples"])),
            "crossings": sheet_crossings(result.model, result.state),
            "substeps": result.solver.substeps,
            "steps_per_s": config.total_steps / result.wall_time,
            "seconds": config.total_steps * config.dt}


def lattice_rows(names: list[str], cells: list[int], seconds: float | None = None,
                 overrides: tuple[str, ...] = ()) -> list[dict]:
    """:func:`lattice_run` for each scene in ``names`` on each lattice in ``cells`` (in
    the order given, with ``overrides``), each row after a scene's first with
    ``change_<figure>``: the change from the row before over this row's value [1] (None
    where this row's value is zero)."""
    rows = []
    for name in names:
        before = None
        for n in cells:
            row = lattice_run(name, n, seconds, overrides)
            if before is not None and "note" not in row and "note" not in before:
                for key in SHAPE:
                    row[f"change_{key}"] = (None if row[key] == 0.0
                                            else (row[key] - before[key]) / abs(row[key]))
            rows.append(row)
            before = row
    return rows


def lattice_table(rows: list[dict]) -> tuple[list[str], list[list[str]]]:
    """The lattice suite's table: header and cells (lengths in cm, shares in %)."""

    def change(row: dict, key: str) -> str:
        value = row.get(f"change_{key}")
        return "" if value is None else f" ({100 * value:+.0f}%)"

    header = ["experiment", "lattice", "seconds", "lift [cm]", "out-of-plane [cm]",
              "mean height [cm]", "burnt [%]", "at max_curvature [%]", "inverted", "crossings",
              "substeps", "steps/s"]
    cells = []
    for r in rows:
        if "note" in r:
            cells.append([r["experiment"], f"{r['lattice']}^2", r["note"]] + ["-"] * 9)
            continue
        cells.append([
            r["experiment"], f"{r['lattice']}^2", f"{r['seconds']:g}",
            f"{100 * r['lift']:.2f}{change(r, 'lift')}",
            f"{100 * r['max_out_of_plane']:.2f}{change(r, 'max_out_of_plane')}",
            f"{100 * r['mean_height']:.2f}{change(r, 'mean_height')}",
            f"{100 * r['burnt_fraction']:.1f}{change(r, 'burnt_fraction')}",
            "-" if np.isnan(r["at_cap"]) else f"{100 * r['at_cap']:.1f}",
            f"{r['inverted']:.0f}", f"{r['crossings']:.0f}", str(r["substeps"]),
            f"{r['steps_per_s']:.2f}"])
    return header, cells
