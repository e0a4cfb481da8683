"""The whole benchmark suite as sections: each runs its bench and returns its table, what it
measured in a sentence, and every figure for ``--json``. ``burnsim bench`` prints them and,
with ``--markdown PATH``, writes them as the benchmarks page (docs/benchmarks.md)."""

from __future__ import annotations

import datetime
import os
import platform
from collections.abc import Callable
from dataclasses import dataclass, field

from burnsim.bench.integrators import SHIPPED_SETS, integrator_rows
from burnsim.bench.materials import material_rows, swing_rows
from burnsim.bench.particles import particle_heat_timing
from burnsim.bench.scene_speed import PROCESSES, scene_rows
from burnsim.bench.spread import scaling_rows, spread_rows
from burnsim.bench.swing import swing_energy_rows
from burnsim.bench.tables import markdown_table


@dataclass(frozen=True)
class Suite:
    """What a suite measures.

    Attributes:
        name: ``quick`` or ``full``.
        spread_sizes: N of the front solvers' accuracy table.
        dense_up_to: largest N the dense ndimage rules run at (their cost grows as N^3).
        scene_steps: steps of each experiment in the scene table.
        scaling_sizes: N of the spread-only scaling table, and its steps.
        particle_counts: particle counts of the heat table.
        integrator_sets: Table 1's sets the integrator table swings (None: every one).
        integrator_rates: steps per second of its runs, and its reference's.
        swing_seconds: how long each lattice scene's sheet swings (0: no swing table).
        materials: whether the materials table (Peirce strip, clamp, corners, hung) runs.
        repeats: timings are the median of this many runs.
    """

    name: str
    spread_sizes: list[int]
    dense_up_to: int
    scene_steps: int
    scaling_sizes: list[int]
    scaling_steps: int
    particle_counts: list[int]
    integrator_sets: list[str] | None
    integrator_rates: list[int]
    reference_rate: int
    swing_seconds: float = 0.0
    materials: bool = False
    repeats: int = 1


SUITES = {
    "quick": Suite("quick", [64, 128, 256], 256, 60, [256, 512, 1024], 60, [500, 2_000],
                   ["fig8-paper", "stiff (paper x 1e4)"], [30, 120], 960),
    "full": Suite("full", [64, 128, 256, 512, 1024, 2048], 1024, 900, [256, 512, 1024, 2048],
                  300, [500, 2_000, 10_000], None, [30, 60, 120, 240], 3840,
                  swing_seconds=10.0, materials=True, repeats=3),
}


@dataclass
class Section:
    """One table of the suite: its key in the JSON report, its heading, what it measured,
    the table, a closing line, and its figures."""

    key: str
    title: str
    intro: str
    table: str
    data: object
    outro: str = ""
    extra: dict = field(default_factory=dict)

    def markdown(self) -> str:
        parts = [f"## {self.title}", self.intro, self.table]
        return "\n\n".join(parts + ([self.outro] if self.outro else []))


def spread_section(suite: Suite) -> Section:
    rows = spread_rows(suite.spread_sizes, suite.dense_up_to, repeats=suite.repeats)
    return Section(
        "spread", "Spread: a point source at the centre of a flat unit sheet",
        "Max / mean relative arrival error over the cells at least 0.1 L from the source, "
        "against the exact time (uniform: distance / V; gradient: speed 0.25 to 0.75 m/s "
        "along x, the arccosh solution), and the solve time of a full burn (median of "
        f"{suite.repeats} up to N = 1024). `eikonal (cell)` starts from the source cell as a "
        "mask, `eikonal (point)` from the point, factored; `dense` is the paper's rule by "
        "`scipy.ndimage.grey_erosion` over the whole grid; scikit-fmm's `travel_time` from "
        "the source cell or from a 4-cell disk with exact times on its edge.",
        markdown_table(["case", "N", "solver", "max error", "mean error", "time [ms]"], [
            [r["case"], str(r["N"]), r["solver"], f"{100 * r['max_error']:.2g}%",
             f"{100 * r['mean_error']:.2g}%", f"{1e3 * r['seconds']:.1f}"] for r in rows]),
        rows)


def heat_rows(counts: list[int]) -> list[dict]:
    """Per particle count: ms per step of the exact and the binned heat, the binned error."""
    rows = []
    for count in counts:
        exact_ms, _ = particle_heat_timing(count, binned=False)
        binned_ms, error = particle_heat_timing(count, binned=True)
        rows.append({"particles": count, "exact_ms": exact_ms, "binned_ms": binned_ms,
                     "binned_max_error": error})
    return rows


def heat_table(rows: list[dict]) -> tuple[list[str], list[list[str]]]:
    """The heat table's header and cells (for :func:`markdown_table` or ``format_table``)."""
    return (["particles", "exact ms/step", "binned ms/step", "binned max error"],
            [[str(h["particles"]), f"{h['exact_ms']:.2f}", f"{h['binned_ms']:.2f}",
              f"{100 * h['binned_max_error']:.2f}%"] for h in rows])


def heat_section(suite: Suite) -> Section:
    rows = heat_rows(suite.particle_counts)
    return Section(
        "heat", "Heat (eq. 2): particles moved, cooled and heating a 17x17x2 lattice",
        "The exact sum is a compiled single-precision loop over the pairs; the binned one "
        "the two-level sum of `particles.bin_size`, with its largest error against it.",
        markdown_table(*heat_table(rows)), rows)


def integrator_section(suite: Suite) -> Section:
    rows = integrator_rows(suite.integrator_sets or list(SHIPPED_SETS), suite.integrator_rates,
                           0.5, suite.reference_rate)
    return Section(
        "integrators", "Integrators: a 9x9x2 sheet held along one edge, swinging down",
        "Each of Table 1's sets as the scenes read them (and one 10,000x stiffer), released "
        "flat under gravity for 0.5 s; error = the largest vertex distance from a reference "
        f"at dt = 1/{suite.reference_rate} s, over the side. The reference is symplectic Euler "
        "on both faces at a quarter of its stable substep (the implicit scheme for the stiff "
        "set), so `midsurface`'s error here is mostly the difference between its "
        "discretisation and the two-face lattice's (its clamp, its faces following the "
        "mid-surface); its own accuracy is the *Materials* section's swing against its "
        "refinement.",
        markdown_table(["set", "dt [s]", "scheme", "stable", "error", "ms/step"], [
            [r["set"], f"1/{round(1 / r['dt'])}", r["scheme"]] + (
                [r["note"], "-", "-"] if "note" in r else
                ["yes" if r["stable"] else "no", f"{100 * r['error']:.3f}%",
                 f"{r['ms_per_step']:.2f}"]) for r in rows]),
        rows)


def swing_section(suite: Suite, names: list[str]) -> Section:
    rows = swing_energy_rows(names, suite.swing_seconds)
    return Section(
        "swing", "Shell solvers: how each keeps an undamped swing's energy",
        f"Each lattice scene's sheet, undamped, held along one edge and released flat, "
        f"{suite.swing_seconds:g} s at the scene's dt with its self-contact: the largest gain "
        "and loss of energy over the swing's largest drop of potential energy, couples turned "
        "over, the most crossings of the mid-surface through itself (every third of a "
        "second), substeps a step and ms per step (`burnsim bench swing`).",
        markdown_table(*swing_table(rows)), rows)


def swing_table(rows: list[dict]) -> tuple[list[str], list[list[str]]]:
    """The shell solvers' swing table: header and cells."""
    return (["experiment", "lattice", "scheme", "largest gain", "largest loss", "inverted",
             "crossings", "substeps", "ms/step"],
            [[r["experiment"], f"{r['lattice']}^2" if "lattice" in r else "-", r["scheme"]]
             + ([r["note"], "-", "-", "-", "-", "-"] if "note" in r
                else [f"{100 * r['gain']:.2f}%", f"{100 * r['loss']:.2f}%",
                      f"{r['inverted']:.0f}", str(r["crossings"]), str(r["substeps"]),
                      f"{r['ms_per_step']:.1f}"])
             for r in rows])


def materials_section(names: list[str]) -> Section:
    rows = material_rows(names)
    swings = swing_rows(names)
    table = markdown_table(*material_table(rows))
    swing = markdown_table(*material_swing_table(swings))
    return Section(
        "materials", "Materials: each sheet against the real one it is named for",
        "No fire, 6 s under gravity (`burnsim bench materials`): the bending length `c` of a "
        "Peirce strip (ASTM D1388, an overhang of twice the real `c`) beside the real "
        "material's, the 0.3 m sheet clamped along one edge (tip droop), held by its corners "
        "(centre sag) and hung by its top edge (largest spring strain).",
        table, rows,
        outro="Then each sheet swings, held along one edge and released flat, for 1 s at "
              "its scene's dt, against the scene's own scheme at 8x its substeps:\n\n" + swing,
        extra={"swing": swings})


def material_table(rows: list[dict]) -> tuple[list[str], list[list[str]]]:
    """Each sheet against its real material: header and cells."""
    return (["experiment", "q [g/m^2]", "B [N m]", "t [mm]", "c [cm]", "real c [cm]",
             "droop [%]", "corner sag [cm]", "hung strain [%]", "inverted", "real material"],
            [[r["experiment"], f"{1e3 * r['areal_density']:.0f}",
              f"{r['bending_stiffness']:.3g}", f"{1e3 * r['thickness']:.2f}",
              f"{100 * r['bending_length']:.2f}",
              f"{100 * r['real_low']:.1f}-{100 * r['real_high']:.1f}",
              f"{100 * r['tip_droop_share']:.0f}", f"{100 * r['corner_sag']:.2f}",
              f"{100 * r['hung_stretch']:.2f}", f"{r['inverted']:.0f}", r["real_source"]]
             for r in rows])


def material_swing_table(rows: list[dict]) -> tuple[list[str], list[list[str]]]:
    """Each sheet's swing against its scene's own scheme refined: header and cells."""
    return (["experiment", "scheme", "error 0.5 s [%]", "error 1 s [%]", "energy lost [mJ]",
             "reference's [mJ]", "ms/step"],
            [[r["experiment"], r["scheme"], f"{100 * r['error_0.5']:.3g}",
              f"{100 * r['error_1']:.3g}", f"{1e3 * r['energy_lost']:.3g}",
              f"{1e3 * r['reference_energy_lost']:.3g}", f"{r['ms_per_step']:.1f}"]
             for r in rows])


def scene_table(rows: list[dict], record: bool = True) -> tuple[list[str], list[list[str]]]:
    """Each experiment's steps/s, its step's share per process and (``record``) what a
    recording adds: header and cells."""
    processes = [p for p in PROCESSES if p != "recording"]
    return (["experiment", "steps/s", *processes, *(["recording"] if record else [])], [
        [r["experiment"], f"{r['steps_per_s']:.1f}",
         *[f"{100 * r['shares'][p]:.0f}%" if p in r["shares"] else "-" for p in processes],
         *([f"{100 * r['recording_overhead']:+.0f}%"] if record else [])] for r in rows])


def scene_section(suite: Suite, names: list[str]) -> Section:
    rows = scene_rows(names, suite.scene_steps, repeats=suite.repeats)
    return Section(
        "scenes", "Scenes: every experiment's steps/s and where its step goes",
        f"{suite.scene_steps} steps of each experiment without a recording (median of "
        f"{suite.repeats} runs); the share of the step per process from a profiled run "
        "(FFD includes the cells' normals and eq. (1)'s speed); what writing the recording "
        "adds to the wall time.",
        markdown_table(*scene_table(rows)), rows)


def scaling_section(suite: Suite) -> Section:
    rows, exponent = scaling_rows(suite.scaling_sizes, suite.scaling_steps)
    return Section(
        "scaling", "Scaling: a flat spread-only burn",
        f"From the centre, {suite.scaling_steps} steps, each N in a fresh process.",
        markdown_table(["N", "ms/step", "steps/s", "peak memory [MiB]"], [
            [str(r["N"]), f"{r['ms_per_step']:.2f}", f"{1e3 / r['ms_per_step']:.0f}",
             f"{r['peak_bytes'] / 2**20:.0f}"] for r in rows]),
        {"rows": rows, "exponent": exponent},
        outro=f"ms/step grows as N^{exponent:.2f} (2: with the area; 1: with the front).")


def sections(suite: Suite, experiments: list[str],
             lattice_scenes: list[str]) -> list[Callable[[], Section]]:
    """The suite's sections in the order they print, each run when called."""
    chosen = [lambda: spread_section(suite), lambda: heat_section(suite),
              lambda: integrator_section(suite)]
    if suite.swing_seconds > 0 and lattice_scenes:
        chosen.append(lambda: swing_section(suite, lattice_scenes))
    if suite.materials and lattice_scenes:
        chosen.append(lambda: materials_section(lattice_scenes))
    return chosen + [lambda: scene_section(suite, experiments), lambda: scaling_section(suite)]


def page(suite: Suite, done: list[Section], command: str, plot: str | None) -> str:
    """The benchmarks page: how and where it was measured, then every section."""
    from burnsim.version import __version__

    machine = (f"{os.cpu_count()} cores, {platform.processor() or platform.machine()}, "
               f"Python {platform.python_version()}, burnsim {__version__}")
    head = [
        "# Benchmarks",
        f"Written by `{command}` on {datetime.date.today().isoformat()} ({suite.name} suite; "
        f"{machine}). Do not edit by hand: run the command again. Timings are wall-clock "
        "medians on one machine and vary by a tenth or more between hours; no test asserts "
        "a speed. Each section says what it measured.",
    ]
    if plot is not None:
        head.append(f"![Speed against error of the spread solvers (--plot)]({plot})")
    return "\n\n".join(head + [s.markdown() for s in done]) + "\n"
