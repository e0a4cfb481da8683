"""``burnsim bench``: speed against error, printed as tables (never asserted in tests)."""

from __future__ import annotations

import json
import os
from pathlib import Path
from typing import Annotated

import typer

from burnsim.cli.base import fail, rerun_logs, unwritable
from burnsim.errors import BurnsimError

bench_app = typer.Typer(help="Benchmarks: speed against error, printed as tables.",
                        rich_markup_mode=None, invoke_without_command=True)

def lattice_scenes(names: list[str] | None, verb: str) -> list[str]:
    """The experiments ``names`` (default: every one with a lattice); a named flat sheet, or
    a name that is not an experiment, is one line and exit 2 (``verb``: what it would not
    do without a lattice)."""
    from burnsim.config.files import experiment_names, load_experiment

    try:
        flat = {n for n in names or experiment_names() if load_experiment(n).lattice is None}
    except BurnsimError as exc:
        raise fail(str(exc)) from None
    if names and flat:
        raise fail(f"{sorted(flat)[0]}: a flat sheet (no lattice): nothing {verb}")
    return [n for n in names or experiment_names() if n not in flat]


@bench_app.callback()
def bench_suite(
    context: typer.Context,
    quick: Annotated[bool, typer.Option("--quick", help="the short suite (under a minute "
                                        "on 2 cores) instead of the full one")] = False,
    json_path: Annotated[Path | None, typer.Option(
        "--json", metavar="PATH", help="also write every figure as JSON")] = None,
    plot_path: Annotated[Path | None, typer.Option(
        "--plot", metavar="PATH.png", help="also plot the spread solvers' speed against "
        "error (needs matplotlib: burnsim[plot])")] = None,
    markdown_path: Annotated[Path | None, typer.Option(
        "--markdown", metavar="PATH.md", help="also write the tables as the benchmarks page "
        "(docs/benchmarks.md)")] = None,
) -> None:
    """Without a subcommand: the whole suite (spread, heat, integrators, the shell solvers'
    swing and the materials in the full suite, scenes, scaling) as Markdown tables; each
    figure says what it measured."""
    if context.invoked_subcommand is not None:
        return
    from burnsim.bench import suite as benches
    from burnsim.config.files import experiment_names

    rerun_logs(False)
    if plot_path is not None:
        try:
            import matplotlib  # noqa: F401
        except ImportError:
            raise fail("--plot needs matplotlib: pip install \"burnsim[plot]\"") from None
    paths = (("--json", json_path), ("--plot", plot_path), ("--markdown", markdown_path))
    for option, path in paths:
        problem = unwritable(path) if path is not None else None
        if problem:  # before the suite runs, not after its minutes
            raise fail(f"{option} {path}: {problem}")
    suite = benches.SUITES["quick" if quick else "full"]
    report: dict = {"suite": suite.name}
    done = []
    for run_section in benches.sections(suite, experiment_names(), lattice_scenes(None, "")):
        section = run_section()
        done.append(section)
        report[section.key] = section.data
        report.update(section.extra)
        typer.echo(("\n" if len(done) > 1 else "") + section.markdown())
    if plot_path is not None:
        write_or_fail(plot_path, lambda: bench_plot(report["spread"], plot_path))
    if json_path is not None:
        write_or_fail(json_path, lambda: json_path.write_text(json.dumps(report, indent=1)))
    if markdown_path is not None:
        command = " ".join(["burnsim bench"] + (["--quick"] if quick else []) + [
            f"{option} {path}" for option, path in paths if path is not None])
        plot = (None if plot_path is None else
                os.path.relpath(plot_path.resolve(), markdown_path.resolve().parent))
        write_or_fail(markdown_path, lambda: markdown_path.write_text(
            benches.page(suite, done, command, plot)))


def bench_plot(spread: list[dict], path: Path) -> None:
    from burnsim import bench

    bench.plot_speed_error(spread, path)


def write_or_fail(path: Path, write) -> None:
    """``write()``, or one line naming ``path`` and exit 2 when it cannot be written."""
    try:
        write()
    except OSError as exc:
        raise fail(f"cannot write {path}: {exc.strerror}") from None


@bench_app.command("spread")
def bench_spread(
    cells: Annotated[list[int] | None, typer.Option(
        "--cells", help="resolutions of the accuracy table (repeatable)")] = None,
    step_cells: Annotated[list[int] | None, typer.Option(
        "--step-cells", help="resolutions of the ms/step table (repeatable)")] = None,
    seconds: Annotated[float, typer.Option(help="simulated seconds of the timed burn")] = 10.0,
) -> None:
    """Front solvers on the flat point source: max relative error and time; ms per step."""
    from burnsim import bench

    for n in [*(cells or []), *(step_cells or [])]:
        if not 8 <= n <= 4096:
            raise fail(f"--cells / --step-cells = {n}: allowed range is [8, 4096]")
    if not 0 < seconds <= 3600:
        raise fail(f"--seconds = {seconds}: allowed range is (0, 3600]")
    methods = ["von_neumann", "moore", "eikonal", "eikonal (point)"]
    try:
        import skfmm  # noqa: F401

        methods.append("skfmm")
    except ImportError:
        typer.echo("(scikit-fmm not installed: its column is left out)", err=True)
    rows = []
    bench.spread_accuracy(8, "eikonal")  # load the compiled kernel before timing
    for n in cells or [128, 256, 512]:
        found = [bench.spread_accuracy(n, m) for m in methods]
        rows.append([str(n)] + [f"{100 * r.max_error:.3f}% ({1e3 * r.seconds:.0f} ms)"
                                for r in found])
    typer.echo("max relative arrival error, cells >= 0.1 L from a centre point source "
               "(solve time)")
    typer.echo(bench.format_table(["N", *methods], rows))
    timed = []
    for n in step_cells or [128, 512, 1024]:
        ms, steps = bench.spread_step_time(n, seconds)
        timed.append([str(n), str(steps), f"{ms:.3f}"])
    typer.echo(f"\nflat eikonal burn from the centre, {seconds:g} s simulated, dt = 1/30 s")
    typer.echo(bench.format_table(["N", "steps", "ms/step"], timed))


@bench_app.command("integrators")
def bench_integrators(
    scale: Annotated[float, typer.Option(
        help="spring stiffness as a multiple of Table 1's (1000: the shipped experiments)")
    ] = 1000.0,
) -> None:
    """ms per step of each integrator, and the largest stable dt per Table 1 set."""
    from burnsim import bench
    from burnsim.config.schema import SCHEMES
    from burnsim.run.cases import TABLE_1

    if not 0 < scale <= 1e6:
        raise fail(f"--scale = {scale}: allowed range is (0, 1e6]")
    rows = []
    for n in (16, 32):
        for scheme, traits in SCHEMES.items():
            dt = 1 / 30
            if traits.step_bounded:
                dt = bench.largest_stable_dt("fig8-paper", scale, scheme, None, 1 / 30)
            ms, substeps = bench.integrator_step_time(n, scheme, dt, scale)
            rows.append([f"{n + 1}x{n + 1}x2", scheme, f"{dt:.3g}", str(substeps), f"{ms:.3f}"])
    typer.echo(f"ms per step, Table 1 paper set, springs x{scale:g}, hanging from its top edge")
    typer.echo(bench.format_table(["lattice", "scheme", "dt [s]", "substeps", "ms/step"], rows))
    schemes = [("explicit", "explicit", None), ("symplectic, 1 substep", "symplectic", 1),
               ("symplectic, auto", "symplectic", None), ("implicit", "implicit", None)]
    rows = []
    for table in TABLE_1:
        for factor in (1.0, scale):
            found = [bench.largest_stable_dt(table, factor, scheme, substeps)
                     for _, scheme, substeps in schemes]
            rows.append([table, f"x{factor:g}"] + [
                ">= 1" if dt >= 1.0 else f"{dt:.3g}" for dt in found])
    typer.echo("\nlargest stable dt [s] (9x9x2 lattice, kicked, 2 s; tried up to 1 s)")
    typer.echo(bench.format_table(["set", "springs"] + [name for name, _, _ in schemes], rows))


@bench_app.command("particles", short_help="ms per particle step with eq. (2), exact and "
                   "binned, and the binned error")
def bench_particles() -> None:
    """ms per particle step with eq. (2) onto a 17x17x2 lattice: exact and binned."""
    from burnsim import bench
    from burnsim.bench.suite import heat_rows, heat_table

    typer.echo("particles moved, cooled and heating a 17x17x2 lattice (eq. 2), dmin = 0.01 m; "
               "binned: exact within 6 cm, 3 cm cubes beyond")
    typer.echo(bench.format_table(*heat_table(heat_rows([500, 2_000, 10_000]))))


@bench_app.command("materials", short_help="each scene's sheet clamped, corner-held, hung and "
                   "swinging, beside the real material")
def bench_materials(
    names: Annotated[list[str] | None, typer.Argument(
        help="experiments with a lattice (default: every one)")] = None,
    swing: Annotated[bool, typer.Option(
        "--swing/--no-swing", help="also swing each sheet with each scheme (slower)")] = True,
) -> None:
    """Each scene's sheet, no fire: a Peirce strip (ASTM D1388) and the 30 cm sheet clamped
    along one edge, held by its four corners, hung by its top edge, and released to swing:
    its bending length against the real material's, and each integrator's swing error."""
    from burnsim import bench
    from burnsim.bench.suite import material_swing_table, material_table

    chosen = lattice_scenes(names, "bends")
    table = material_table(bench.material_rows(chosen))
    typer.echo("no fire, 6 s under gravity: c from a Peirce strip of twice the real bending "
               "length; the 0.3 m sheet clamped (tip droop), corner-held (centre sag) and hung "
               "by its top edge (largest spring strain)")
    typer.echo(bench.format_table(*table))
    if not swing:
        return
    typer.echo("\nswing: held along one edge, released flat, at the scene's dt; error: largest "
               "vertex distance from the scene's own scheme at 8x its substeps, over the side")
    typer.echo(bench.format_table(*material_swing_table(bench.swing_rows(chosen))))


@bench_app.command("swing", short_help="how each scheme keeps an undamped swinging sheet's "
                   "energy")
def bench_swing(
    names: Annotated[list[str] | None, typer.Argument(
        help="experiments with a lattice (default: every one)")] = None,
    seconds: Annotated[float, typer.Option(
        "--seconds", help="how long each sheet swings [s], range (0, 60]")] = 10.0,
    lattice: Annotated[int | None, typer.Option(
        "--lattice", help="lattice cells per side, range [2, 256] (default: each scene's; 32 "
                          "gives 33^2 couples)")]
        = None,
    schemes: Annotated[list[str] | None, typer.Option(
        "--scheme", help="a scheme to swing, repeatable (default: symplectic, implicit and "
                         "midsurface)")] = None,
    restitution: Annotated[float | None, typer.Option(
        "--restitution", help="the self-contact's restitution, range [0, 1] (default: each "
                              "scene's; 1 makes it elastic, so only the solver can gain or "
                              "lose energy)")] = None,
) -> None:
    """Each scene's sheet, undamped, held along one edge and released flat: each scheme's
    largest energy gain and loss over the swing's largest drop of potential energy, couples
    turned over, crossings of the sheet through itself, substeps and ms per step (the
    solver candidates' table)."""
    from burnsim import bench
    from burnsim.bench.suite import swing_table
    from burnsim.bench.swing import SCHEMES

    if not 0 < seconds <= 60:
        raise fail(f"--seconds = {seconds}: allowed range is (0, 60]")
    if lattice is not None and not 2 <= lattice <= 256:
        raise fail(f"--lattice = {lattice}: allowed range is [2, 256]")
    if restitution is not None and not 0 <= restitution <= 1:
        raise fail(f"--restitution = {restitution}: allowed range is [0, 1]")
    known = SCHEMES
    for scheme in schemes or ():
        if scheme not in known:
            raise fail(f"--scheme = {scheme}: allowed are {', '.join(known)}")
    rows = bench.swing_energy_rows(lattice_scenes(names, "swings"), seconds,
                                   tuple(schemes) if schemes else known, lattice,
                                   restitution)
    contact = ("each scene's self-contact" if restitution is None else
               f"self-contact at restitution {restitution:g}")
    typer.echo(f"undamped, held along one edge, released flat, {seconds:g} s at the scene's dt, "
               f"{contact}; energy change over the swing's largest drop of potential energy")
    typer.echo(bench.markdown_table(*swing_table(rows)))


@bench_app.command("lattice", short_help="each scene run whole on finer lattices: does its "
                   "shape converge")
def bench_lattice(
    names: Annotated[list[str] | None, typer.Argument(
        help="experiments with a lattice (default: every one)")] = None,
    lattices: Annotated[list[int] | None, typer.Option(
        "--lattice", help="lattice cells per side, repeatable, range [2, 256] (default: 16 "
                          "and 32, 17^2 and 33^2 couples)")] = None,
    seconds: Annotated[float | None, typer.Option(
        "--seconds", help="how long each run is [s], range (0, 600] (default: the scene's "
                          "duration)")] = None,
    set_: Annotated[list[str] | None, typer.Option(
        "--set", metavar="dotted.path=value", help="override a field of every scene, on "
        "every lattice (repeatable): integrator.max_substeps=10000 lets a finer lattice "
        "take the substeps it needs")] = None,
) -> None:
    """Each scene run whole, without a recording, on each lattice: its lift, out-of-plane,
    mean height and burnt share at its end, and their change from the coarser lattice; the
    share of its curled couples held at max_curvature, couples turned over, crossings of the
    sheet through itself, substeps and steps/s."""
    from burnsim import bench
    from burnsim.bench.lattice import lattice_rows, lattice_table
    from burnsim.config.files import load_experiment

    chosen = lattices or [16, 32]
    for n in chosen:
        if not 2 <= n <= 256:
            raise fail(f"--lattice = {n}: allowed range is [2, 256]")
    if seconds is not None and not 0 < seconds <= 600:
        raise fail(f"--seconds = {seconds}: allowed range is (0, 600]")
    scenes = lattice_scenes(names, "to refine")
    overrides = tuple(set_ or ())
    for name in scenes:  # bad input is refused before the long runs, not after them
        try:
            load_experiment(name, list(overrides))
        except BurnsimError as exc:
            raise fail(str(exc)) from None
    rows = lattice_rows(scenes, chosen, seconds, overrides)
    settings = ("its own settings" if not overrides else
                "its own settings with " + ", ".join(overrides))
    typer.echo(f"each scene run whole at {settings}, no recording; in brackets, the "
               "change from the row before over this row's value")
    typer.echo(bench.markdown_table(*lattice_table(rows)))


@bench_app.command("scenes", short_help="each experiment's steps/s and where its step goes")
def bench_scenes(
    names: Annotated[list[str] | None, typer.Argument(
        help="experiments (default: every one)")] = None,
    steps: Annotated[int, typer.Option("--steps", help="steps of each run, range [1, "
                                       "100000]")] = 900,
    repeats: Annotated[int, typer.Option("--repeats", help="timed runs of each, their "
                                         "median reported, range [1, 20]")] = 3,
    record: Annotated[bool, typer.Option("--record/--no-record", help="also time each "
                                         "run writing a recording")] = True,
) -> None:
    """The full suite's scene table alone: each experiment's first ``--steps`` steps
    without a recording (the median of ``--repeats`` runs, after an untimed one that
    compiles the kernels), the share of its step in each process from one profiled run, and
    what writing a recording adds."""
    from burnsim import bench
    from burnsim.bench.suite import scene_table
    from burnsim.config.files import experiment_names, load_experiment

    if not 1 <= steps <= 100_000:
        raise fail(f"--steps = {steps}: allowed range is [1, 100000]")
    if not 1 <= repeats <= 20:
        raise fail(f"--repeats = {repeats}: allowed range is [1, 20]")
    chosen = names or experiment_names()
    for name in chosen:
        try:
            load_experiment(name)
        except BurnsimError as exc:
            raise fail(str(exc)) from None
    rerun_logs(False)
    rows = bench.scene_rows(chosen, steps, record=record, repeats=repeats)
    typer.echo(f"{steps} steps of each experiment, no recording, median of {repeats} "
               f"run{'s' if repeats > 1 else ''}; the step's share per process from a "
               "profiled run")
    typer.echo(bench.markdown_table(*scene_table(rows, record)))
