"""The benchmark suite's references are right (speed itself is never asserted): the band
solver reproduces the paper's rule written the plain way, and the suite writes every
section it prints."""

from __future__ import annotations

import json

import numpy as np
import pytest
from typer.testing import CliRunner

from burnsim import bench
from burnsim.cli import app
from burnsim.config.files import load_experiment
from burnsim.fire.spread import arrival_times


@pytest.mark.parametrize("method", ["moore", "von_neumann"])
def test_the_band_solver_equals_the_dense_ndimage_rule(method):
    ignited, _, spacing, _ = bench.point_source_case(48)
    dense, _ = bench.dense_rule_times(48, method)
    band = arrival_times(np.full(ignited.shape, bench.SPEED), ignited, spacing, method=method)
    np.testing.assert_allclose(band, dense, rtol=1e-12)


@pytest.mark.slow
def test_the_suite_writes_every_section(tmp_path, monkeypatch):
    from burnsim.bench import suite

    monkeypatch.setattr(suite, "SUITES", {"quick": suite.Suite(
        "quick", [32], 32, 3, [64, 128], 3, [100], ["fig8-paper"], [30], 120,
        swing_seconds=0.2)})
    monkeypatch.setattr("burnsim.config.files.experiment_names",
                        lambda: ["spread-circle", "hard-paper"])
    out, plot, page = tmp_path / "bench.json", tmp_path / "bench.png", tmp_path / "docs/b.md"
    page.parent.mkdir()
    done = CliRunner().invoke(app, ["bench", "--quick", "--json", str(out), "--plot", str(plot),
                                    "--markdown", str(page)])
    assert done.exit_code == 0, done.output
    report = json.loads(out.read_text())
    assert {r["solver"] for r in report["spread"]} >= {"eikonal (cell)", "eikonal (point)", "moore",
                                                          "dense moore"}
    assert [h["particles"] for h in report["heat"]] == [100]
    assert [s["experiment"] for s in report["scenes"]] == ["spread-circle", "hard-paper"]
    assert {(r["experiment"], r["scheme"]) for r in report["swing"]} == {
        ("hard-paper", scheme) for scheme in ("symplectic", "implicit", "midsurface")}
    assert [r["N"] for r in report["scaling"]["rows"]] == [64, 128]
    assert {r["scheme"] for r in report["integrators"]} == {"explicit", "symplectic",
                                                             "implicit", "midsurface"}
    assert plot.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    written = page.read_text()
    for section in ("## Spread", "## Heat", "## Integrators", "## Shell solvers", "## Scenes",
                    "## Scaling"):
        assert section in done.stdout
        assert section in written
    assert written.startswith("# Benchmarks")
    assert f"--markdown {page}" in written  # the command that wrote it
    assert "](../bench.png)" in written  # the plot, relative to the page


def test_the_implicit_scheme_converges_to_the_accurate_one_as_dt_shrinks():
    """Backward Euler is first order: its distance from symplectic Euler at its stable
    substep (the bench's reference) shrinks with dt (by 2.4x for 4x here, not yet in the
    asymptotic range). Before the damping force was put into its right-hand side it
    grew as dt shrank (the step damped changes of velocity, never the velocity)."""
    rows = bench.integrator_rows(["fig8-paper"], [240, 960], 0.5, 3840)
    error = {round(1 / r["dt"]): r["error"] for r in rows if r["scheme"] == "implicit"}
    assert error[960] < 0.5 * error[240]


def test_peirce_bending_length_is_beam_theory_for_a_small_droop():
    """A plate of stiffness B and weight q per area droops q l^4 / (8 B) at its tip (small
    droop): Peirce's formula then gives back (B / q)^(1/3)."""
    side, stiffness, weight = 0.3, 0.5, 0.5  # m, N m, N/m^2: a droop of 1 mm
    droop = weight * side**4 / (8 * stiffness)
    found = bench.peirce_bending_length(side, np.arctan2(droop, side))
    assert found == pytest.approx((stiffness / weight) ** (1 / 3), rel=1e-3)
    assert bench.peirce_bending_length(side, 0.0) == np.inf


@pytest.mark.slow
def test_a_scene_sheet_as_a_cantilever_has_its_lattice_bending_length():
    """The silk's Peirce strip (drooping near the standard's 41.5 degrees) measures its
    lattice's own bending length (B / q g)^(1/3) within 10%; held by its corners it sags
    less than the 30 cm sheet clamped on one edge droops."""
    (row,) = bench.material_rows(["silk"])
    assert row["bending_length"] == pytest.approx(row["lattice_bending_length"], rel=0.1)
    assert 0 < row["corner_sag"] < row["tip_droop"]


@pytest.mark.slow
def test_bench_materials_prints_every_named_sheet_and_refuses_a_flat_one():
    done = CliRunner().invoke(app, ["bench", "materials", "hard-paper", "--no-swing"])
    assert done.exit_code == 0, done.output
    (line,) = [r for r in done.stdout.splitlines() if r.startswith("hard-paper ")]
    assert "board" in line
    flat = CliRunner().invoke(app, ["bench", "materials", "spread-circle"])
    assert flat.exit_code == 2 and "a flat sheet (no lattice)" in flat.stderr


def test_the_swing_bench_tables_every_scheme_and_refuses_a_bad_duration():
    done = CliRunner().invoke(app, ["bench", "swing", "hard-paper", "--seconds", "0.5"])
    assert done.exit_code == 0, done.output
    rows = [line.split("|")[1:-1] for line in done.stdout.splitlines()
            if line.startswith("| hard-paper")]
    assert [r[2].strip() for r in rows] == ["symplectic", "implicit", "midsurface"]
    midsurface = rows[2]
    own = load_experiment("hard-paper").lattice.nx + 1
    assert midsurface[1].strip() == f"{own}^2"  # the scene's own lattice
    assert float(midsurface[3].strip(" %")) < 0.5  # no energy gained
    assert midsurface[5].strip() == "0"  # no couple turned over
    assert midsurface[6].strip() == "0"  # nor through the sheet
    refused = CliRunner().invoke(app, ["bench", "swing", "--seconds", "0"])
    assert refused.exit_code == 2 and "--seconds = 0.0: allowed range is (0, 60]" in (
        refused.stderr)
    flat = CliRunner().invoke(app, ["bench", "swing", "spread-circle"])
    assert flat.exit_code == 2 and "a flat sheet" in flat.stderr


def test_the_swing_bench_swings_one_scheme_on_a_lattice_of_its_own():
    done = CliRunner().invoke(app, ["bench", "swing", "cloth", "--seconds", "0.5",
                                    "--lattice", "8", "--scheme", "midsurface"])
    assert done.exit_code == 0, done.output
    rows = [line.split("|")[1:-1] for line in done.stdout.splitlines()
            if line.startswith("| cloth")]
    assert [(r[1].strip(), r[2].strip()) for r in rows] == [("9^2", "midsurface")]


def test_the_lattice_bench_runs_a_scene_on_each_lattice_and_gives_the_change():
    """Cloth held by its corners, 1 s on 5^2 and 9^2 couples: it sags on both, turns no
    couple over, does not pass through itself, and each change is the rows' own."""
    coarse, fine = bench.lattice_rows(["cloth"], [4, 8], seconds=1.0,
                                      overrides=("lattice.max_curvature=40",))
    assert (coarse["lattice"], fine["lattice"]) == (5, 9)
    assert coarse["mean_height"] < 0 and fine["mean_height"] < 0
    assert fine["change_mean_height"] == pytest.approx(
        (fine["mean_height"] - coarse["mean_height"]) / abs(fine["mean_height"]))
    assert "change_lift" not in coarse
    assert fine["inverted"] == 0 and fine["crossings"] == 0
    assert 0.0 <= fine["at_cap"] <= 1.0  # given a max_curvature, the share is measured
    refused = CliRunner().invoke(app, ["bench", "lattice", "cloth", "--lattice", "1"])
    assert refused.exit_code == 2 and "--lattice = 1: allowed range is [2, 256]" in (
        refused.stderr)


def test_the_lattice_bench_takes_overrides_to_every_run_and_refuses_bad_ones_first():
    """``--set`` reaches each lattice's run (too few substeps allowed: the row says so, with
    the value given), and a bad one is refused before any run, exit 2."""
    (row,) = bench.lattice_rows(["cloth"], [8], 0.1, ("integrator.max_substeps=5",))
    assert "more than integrator.max_substeps = 5" in row["note"]
    refused = CliRunner().invoke(app, ["bench", "lattice", "cloth", "--lattice", "8", "--set",
                                       "integrator.max_substeps=0"])
    assert refused.exit_code == 2 and "Traceback" not in refused.output
    assert "integrator.max_substeps = 0" in refused.stderr


def test_the_scene_bench_tables_each_named_scene_and_refuses_bad_counts():
    """``burnsim bench scenes``: one row per named experiment, its steps/s positive and its
    processes' shares of the step adding to at most the whole; a count out of range, or a
    name that is no experiment, is one line and exit 2."""
    done = CliRunner().invoke(app, ["bench", "scenes", "curtain", "spread-circle", "--steps",
                                    "5", "--repeats", "1", "--no-record"])
    assert done.exit_code == 0, done.output
    rows = [line.split("|")[1:-1] for line in done.output.splitlines()
            if line.startswith("| ") and not line.startswith("| experiment")]
    assert [row[0].strip() for row in rows] == ["curtain", "spread-circle"]
    for row in rows:
        assert float(row[1]) > 0.0
        shares = [float(cell.strip().rstrip("%")) for cell in row[2:] if cell.strip() != "-"]
        assert 0 < sum(shares) <= 100 + len(shares)  # each rounded to a per cent
    for args, message in ((["--steps", "0"], "--steps = 0: allowed range is [1, 100000]"),
                          (["--repeats", "21"], "--repeats = 21: allowed range is [1, 20]"),
                          (["nope"], "nope: unknown experiment")):
        refused = CliRunner().invoke(app, ["bench", "scenes", *args])
        assert refused.exit_code == 2 and message in refused.output
        assert "Traceback" not in refused.output
