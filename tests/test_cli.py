"""The command line: exit codes and messages, through typer's runner and a real subprocess."""

import json
import os
import subprocess
import sys
import tomllib
from pathlib import Path

import pytest
from typer.testing import CliRunner

from burnsim.cli import app
from burnsim.config.files import experiment_names

runner = CliRunner()


def invoke(*args):
    return runner.invoke(app, list(args))


def assert_user_error(result, *needles):
    assert result.exit_code == 2, result.output
    assert "Traceback" not in result.output
    for needle in needles:
        assert needle in result.stderr


def test_list_names_every_experiment_with_its_description():
    result = invoke("list")
    assert result.exit_code == 0
    lines = result.stdout.splitlines()
    assert [line.split()[0] for line in lines] == experiment_names()
    assert all(len(line.split()) > 1 for line in lines)


def test_show_prints_the_resolved_config_as_toml():
    result = invoke("show", "paper")
    assert result.exit_code == 0
    shown = tomllib.loads(result.stdout)
    assert shown["name"] == "paper"
    assert shown["spread"]["order"] == 2  # a default, filled in
    assert shown["recording"]["frame_rate"] == 15.0


def test_validate_accepts_good_files_and_lists_every_error(tmp_path):
    good = invoke("validate", "experiments/paper.toml", "experiments/spread-circle.toml")
    assert good.exit_code == 0
    bad = tmp_path / "bad.toml"
    bad.write_text('name = "bad"\nduration = 1\nwat = 1\n[sheet]\ncells = 3\n'
                   '[sheet.material]\nV0 = 3\n[[ignition.points]]\nx = 0.5\ny = 0.5\n')
    result = invoke("validate", "experiments/paper.toml", str(bad))
    assert_user_error(result, f"{bad}: sheet.cells = 3: Input should be greater than or equal",
                      f"{bad}: wat: unknown field")


def test_schema_is_json_schema_with_units():
    result = invoke("schema")
    assert result.exit_code == 0
    schema = json.loads(result.stdout)
    assert schema["additionalProperties"] is False
    assert "[m]" in schema["$defs"]["Sheet"]["properties"]["side"]["description"]


def test_run_unknown_experiment_lists_known_names():
    assert_user_error(invoke("run", "no-such-thing"), "unknown experiment", "paper")


def test_run_bad_override_names_the_field():
    assert_user_error(invoke("run", "paper", "--set", "sheet.cells=2", "--no-record"),
                      "sheet.cells = 2")
    assert_user_error(invoke("run", "paper", "--seed", "-4", "--no-record"), "seed = -4")
    assert_user_error(invoke("run", "paper", "--steps", "0", "--no-record"), "steps = 0")


def test_run_prints_a_summary():
    result = invoke("run", "spread-circle", "--set", "sheet.cells=32", "--steps", "20",
                    "--no-record")
    assert result.exit_code == 0, result.output
    for field in ("steps          20", "simulated time", "wall time", "steps/s",
                  "(not recorded)", "burnt_fraction"):
        assert field in result.stdout


def test_run_refuses_to_overwrite_without_force(tmp_path):
    out = tmp_path / "run.rrd"
    out.write_bytes(b"keep me")
    assert_user_error(invoke("run", "spread-circle", "--out", str(out), "--steps", "2"),
                      "exists", "--force")
    assert out.read_bytes() == b"keep me"
    assert_user_error(invoke("run", "spread-circle", "--out", str(tmp_path / "x.txt")),
                      "must end in .rrd")


@pytest.mark.parametrize("args", [["run", "nope"], ["show", "nope"], ["inspect", "nope.rrd"]])
@pytest.mark.slow
def test_console_script_exits_2_without_traceback(args):
    env = dict(os.environ, CI="1")
    done = subprocess.run([sys.executable, "-m", "burnsim.cli", *args], capture_output=True,
                          text=True, env=env, timeout=120)
    assert done.returncode == 2
    assert done.stderr.startswith("error: ")
    assert "Traceback" not in done.stderr


@pytest.mark.parametrize(("args", "needle"), [
    (["bench", "spread", "--cells", "2"], "allowed range is [8, 4096]"),
    (["bench", "integrators", "--scale", "-1"], "--scale = -1.0"),
])
def test_bench_refuses_bad_options(args, needle):
    assert_user_error(invoke(*args), needle)


@pytest.mark.parametrize("args", [["run", "{dir}", "--no-record"], ["validate", "{dir}"],
                                  ["inspect", "{dir}"], ["compare", "{dir}", "{dir}"]])
def test_a_directory_is_named_as_one(args, tmp_path):
    out = CliRunner().invoke(app, [a.format(dir=tmp_path) for a in args])
    assert out.exit_code == 2
    assert f"{tmp_path}: is a directory" in out.stderr and "Traceback" not in out.output


def write_mask_experiment(folder, mask_path: str):
    text = (Path(__file__).parents[1] / "experiments" / "spread-circle.toml").read_text()
    text = text.replace("[[ignition.points]]", f"[[ignition.masks]]\npath = '{mask_path}'\n"
                        "[[ignition.points]]", 1)
    path = folder / "masked.toml"
    path.write_text(text)
    return path


def test_validate_refuses_a_mask_that_run_could_not_read(tmp_path):
    path = write_mask_experiment(tmp_path, "missing.png")
    out = CliRunner().invoke(app, ["validate", str(path)])
    assert out.exit_code == 2
    assert "ignition.masks.0.path" in out.stderr and "cannot read" in out.stderr


def test_a_mask_given_with_set_is_found_from_where_the_user_stands(tmp_path, monkeypatch):
    import numpy as np

    mask = np.zeros((8, 8), bool)
    mask[3:5, 3:5] = True
    np.save(tmp_path / "here.npy", mask)
    monkeypatch.chdir(tmp_path)
    out = CliRunner().invoke(app, ["run", "spread-circle", "--no-record", "--steps", "3",
                                   "--set", "ignition.masks=[{path='here.npy'}]"])
    assert out.exit_code == 0, out.output


def test_a_run_off_a_terminal_reports_its_progress_on_stderr():
    out = CliRunner().invoke(app, ["run", "spread-circle", "--no-record", "--steps", "20",
                                   "--set", "sheet.cells=32"])
    assert out.exit_code == 0, out.output
    lines = out.stderr.splitlines()
    assert lines[0] == "building the model: 32 x 32 cells"  # before the build, however long
    assert lines[1].startswith("model built in ") and lines[1].endswith("; 20 steps")
    assert lines[-1].startswith("step 20/20 (100%)")
    wall = next(line for line in out.stdout.splitlines() if line.startswith("wall time"))
    total, built = float(wall.split()[2]), float(wall.split("built in ")[1].split()[0])
    assert total >= built >= 0  # the build is shown and counted (a 32^2 build can take < 0.5 ms)


def test_help_reads_cleanly_with_defaults():
    out = CliRunner().invoke(app, ["run", "--help"])
    assert out.exit_code == 0
    assert "<bool>" not in out.stdout and "--no-record " in out.stdout
    assert "[default: paper]" in out.stdout
