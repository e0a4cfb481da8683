"""What a user of burnsim would try and must get one clear answer for: validate and run
refuse alike what a run cannot do, before it starts, with one line and exit 2; what a run
does that its file does not make plain is said as a note; no input gives a traceback."""

from __future__ import annotations

import re

import numpy as np
import pytest
from typer.testing import CliRunner

from burnsim.cli import app
from burnsim.config import resources
from burnsim.config.masks import load_mask
from burnsim.errors import BurnsimError
from burnsim.run.simulate import History

FLAT = ('name = "x"\n{length}\ndt = {dt}\n[sheet]\ncells = 16\nside = 0.3\n'
        '[sheet.material]\nV0 = 3.5\n[[ignition.points]]\nx = 0.15\ny = 0.15\n'
        'time = {start}\n')


def flat_file(tmp_path, length="duration = 12.0", dt="0.0333333333333", start=0.0):
    path = tmp_path / "x.toml"
    path.write_text(FLAT.format(length=length, dt=dt, start=start))
    return path


def invoke(*args):
    return CliRunner().invoke(app, [str(a) for a in args])


def refused(result, *needles):
    assert result.exit_code == 2, result.output
    assert "Traceback" not in result.output
    for needle in needles:
        assert needle in result.stderr, result.stderr


@pytest.mark.parametrize(("dt", "steps"), [("1e-7", "1.2e+08"), ("1e-9", "1.2e+10")])
def test_more_steps_than_a_run_may_take_are_refused_by_validate_and_run(tmp_path, dt, steps):
    path = flat_file(tmp_path, dt=dt)
    for command in (["validate", path], ["run", path, "--no-record"]):
        refused(invoke(*command), f"= {steps} steps, more than the 10,000,000 a run may take")


def test_a_metric_history_this_machine_cannot_hold_is_refused(tmp_path, monkeypatch):
    """10 million steps, a frame each, keep about 1 GiB of metric history: refused on a
    machine with 0.5 GiB free, by validate and run alike, naming the steps."""
    monkeypatch.setattr(resources, "available_bytes", lambda: 0.5 * 2**30)
    path = flat_file(tmp_path, length="steps = 10000000", dt="1e-3")
    path.write_text(path.read_text() + "\n[recording]\nframe_rate = 1000.0\n")
    for command in (["validate", path], ["run", path, "--no-record"]):
        refused(invoke(*command), "steps: 10,000,000 steps keep a metric history of about",
                "0.5 GiB this machine has available")


def test_the_metric_history_grows_as_the_run_goes():
    history = History(10_000_001)
    assert history.capacity == 1024  # not ten million slots before the first step
    for k in range(3000):
        history.append({"a": float(k), **({"b": 1.0} if k >= 2000 else {})})
    columns = history.arrays()
    assert history.capacity == 4096
    np.testing.assert_array_equal(columns["a"], np.arange(3000.0))
    assert np.isnan(columns["b"][:2000]).all() and (columns["b"][2000:] == 1.0).all()


def test_a_step_longer_than_the_duration_is_refused(tmp_path):
    path = flat_file(tmp_path, length="duration = 0.5", dt="1.0")
    for command in (["validate", path], ["run", path, "--no-record"]):
        refused(invoke(*command), "dt = 1.0 s is longer than duration = 0.5 s")


def test_a_duration_rounded_up_and_a_late_ignition_are_said(tmp_path):
    path = flat_file(tmp_path, length="duration = 1.0", dt="0.3")
    shown = invoke("validate", path)
    assert shown.exit_code == 0
    assert ("note: duration = 1 s is not a whole number of steps of dt = 0.3 s: the run "
            "takes 4 steps, 1.2 s") in shown.stdout
    ran = invoke("run", path, "--no-record")
    assert ran.exit_code == 0 and "note: duration = 1 s is not a whole number" in ran.stderr
    late = invoke("run", "spread-lines", "--steps", "30", "--no-record")
    assert late.exit_code == 0
    assert "note: ignition.points.0.time = 3 s is after the run ends at 1 s" in late.stderr


def test_a_run_in_which_nothing_burns_is_said(tmp_path):
    """Allowed (the shell's controlled cases have no fire), but never silently."""
    path = flat_file(tmp_path, start=50.0)
    for command in (["validate", path], ["run", path, "--no-record"]):
        done = invoke(*command)
        assert done.exit_code == 0, done.output
        assert "note: every ignition starts after the run ends at 12 s: nothing burns" in (
            done.output)


@pytest.mark.parametrize("force", [[], ["--force"]])
def test_an_output_that_is_a_folder_is_refused_before_the_run(tmp_path, force):
    folder = tmp_path / "a.rrd"
    folder.mkdir()
    refused(invoke("run", "spread-circle", "--steps", "5", "--out", folder, *force),
            f"--out {folder}: is a folder")
    assert list(tmp_path.iterdir()) == [folder] and not list(folder.iterdir())


def test_out_and_no_record_together_are_refused():
    refused(invoke("run", "spread-circle", "--no-record", "--out", "x.rrd"),
            "--out x.rrd and --no-record: give one or the other")


def test_a_huge_mask_image_is_refused_before_it_is_decoded(tmp_path, monkeypatch):
    from PIL import Image

    Image.new("L", (64, 64), 255).save(tmp_path / "big.png")
    monkeypatch.setattr(Image, "MAX_IMAGE_PIXELS", 4000)  # as Pillow's guard, made small
    with pytest.raises(BurnsimError, match="64 x 64 pixels, more than the 4,000"):
        load_mask(tmp_path / "big.png", 16, 16, 0.5)  # Pillow would warn: over the limit
    monkeypatch.setattr(Image, "MAX_IMAGE_PIXELS", 1000)
    with pytest.raises(BurnsimError, match="over 2,000 pixels, more than the 1,000"):
        load_mask(tmp_path / "big.png", 16, 16, 0.5)  # Pillow would refuse: twice over
    refused(invoke("run", "spread-circle", "--no-record", "--set",
                   f'ignition.masks=[{{path="{tmp_path / "big.png"}"}}]'), "over 2,000 pixels")


def test_a_transparent_pixel_is_not_in_the_mask(tmp_path):
    """White everywhere, opaque on the left half only: the mask is the left half; an
    image transparent everywhere marks nothing."""
    from PIL import Image

    pixels = np.zeros((32, 32, 4), np.uint8)
    pixels[..., :3] = 255
    pixels[:, :16, 3] = 255
    Image.fromarray(pixels, "RGBA").save(tmp_path / "half.png")
    mask = load_mask(tmp_path / "half.png", 16, 16, 0.5)
    assert mask[:, :8].all() and not mask[:, 8:].any()
    pixels[..., 3] = 0
    Image.fromarray(pixels, "RGBA").save(tmp_path / "clear.png")
    with pytest.raises(BurnsimError, match="no pixel above threshold"):
        load_mask(tmp_path / "clear.png", 16, 16, 0.5)


def test_an_empty_array_mask_is_one_line(tmp_path):
    np.save(tmp_path / "empty.npy", np.zeros((0, 0)))
    refused(invoke("run", "spread-circle", "--no-record", "--set",
                   f'ignition.masks=[{{path="{tmp_path / "empty.npy"}"}}]'),
            "expected a non-empty 2D array, got shape (0, 0)")


def test_bench_refuses_an_unwritable_report_before_it_runs():
    refused(invoke("bench", "--json", "/missing/dir/x.json"),
            "--json /missing/dir/x.json: its folder /missing/dir does not exist")


@pytest.mark.parametrize("args, needle", [
    (["--lattice", "1"], "--lattice = 1: allowed range is [2, 256]"),
    (["--scheme", "verlet"], "--scheme = verlet: allowed are symplectic, implicit, midsurface"),
    (["--seconds", "0"], "--seconds = 0.0: allowed range is (0, 60]"),
])
def test_bench_swing_refuses_a_lattice_scheme_or_length_it_cannot_swing(args, needle):
    refused(invoke("bench", "swing", "cloth", *args), needle)


def test_bench_help_lists_every_suite_whole():
    shown = invoke("bench", "--help")
    words = " ".join(shown.stdout.split())
    assert "particles ms per particle step with eq. (2), exact and binned, and the binned " \
           "error" in words, shown.stdout


@pytest.mark.parametrize("kind", ["file", "folder"])
def test_a_file_or_folder_named_like_an_experiment_does_not_shadow_it(tmp_path, monkeypatch,
                                                                      kind):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "paper").mkdir() if kind == "folder" else (tmp_path / "paper").write_text("x")
    shown = invoke("show", "paper")
    assert shown.exit_code == 0 and 'name = "paper"' in shown.stdout
    own = invoke("show", "./paper")  # written as a path, it is the path
    assert own.exit_code == 2


def test_show_says_which_fields_are_unset_and_what_that_means():
    shown = invoke("show", "cloth").stdout
    comments = shown[shown.index("# Unset"):]
    for field in ("steps", "lattice.Kbetween", "particles.bin_size", "integrator.substeps",
                  "environment.wind"):
        assert f"#   {field}: " in comments
    assert "unset = Kstructure" in comments


def test_one_build_time_is_printed(tmp_path):
    ran = invoke("run", "spread-circle", "--steps", "5", "--no-record")
    assert ran.exit_code == 0
    progress = re.findall(r"model built in ([0-9.]+) s", ran.stderr)
    summary = re.findall(r"\(model built in ([0-9.]+) s\)", ran.stdout)
    assert progress == summary and len(summary) == 1
    assert "building the model: 128 x 128 cells" in ran.stderr
