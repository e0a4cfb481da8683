"""The scene suite: every named experiment's steps/s, the share of each process in its step,
and what a recording adds."""

from __future__ import annotations

import numpy as np

from burnsim.config.files import load_experiment
from burnsim.run.simulate import simulate

#: Processes of a step, as docs/design.md lists them, and the function that runs each.
PROCESSES = {
    "spread": ("burnsim/fire/spread.py", "advance"),
    "particles": ("burnsim/run/step.py", "flames"),
    "heat (eqs. 2, 3)": ("burnsim/run/coupling.py", "receive_heat_and_pyrolysis"),
    "deformation": ("burnsim/shell/step.py", "curl_rest_shape"),
    "forces": ("burnsim/shell/step.py", "outer_forces"),
    "integrator": ("burnsim/shell/solvers.py", "step"),
    "FFD": ("burnsim/run/coupling.py", "embed_sheet"),
    "Melek": ("burnsim/run/coupling.py", "step_melek"),
    "metrics": ("burnsim/run/metrics.py", "evaluate"),
    "recording": ("burnsim/recording/rerun_recorder.py", "frame"),
}


def scene_rows(names: list[str], steps: int, record: bool = True,
               repeats: int = 3) -> list[dict]:
    """Steps/s of each named experiment for ``steps`` steps without a recording (the
    median of ``repeats`` runs, after a short untimed one that compiles the kernels), the
    share of its step time in each process (from a
    profile of one more run), and the time a recording adds: the median of ``repeats``
    runs writing one (to a temporary file), each after a plain one, against the plain
    runs' median."""
    import cProfile
    import pstats
    import tempfile
    from pathlib import Path

    from burnsim.recording.rerun_recorder import RerunRecorder

    rows = []
    for name in names:
        config = load_experiment(name, steps=steps)
        # A first run compiles (or loads) the kernels it calls: never timed.
        simulate(load_experiment(name, steps=min(steps, 3)))
        if record:
            with tempfile.TemporaryDirectory() as folder:
                simulate(config, steps=min(steps, 3), recorder=RerunRecorder(
                    Path(folder) / "warm-up.rrd", config))
        plain, recorded = [], []
        for _ in range(max(1, repeats)):
            result = simulate(config)
            plain.append(result.wall_time)
            if record:
                with tempfile.TemporaryDirectory() as folder:
                    recorded.append(simulate(config, recorder=RerunRecorder(
                        Path(folder) / "bench.rrd", config)).wall_time)
        profile = cProfile.Profile()
        profile.enable()
        simulate(config)
        profile.disable()
        stats = pstats.Stats(profile).stats
        total = sum(t[3] for (f, _, fn), t in stats.items()
                    if (fn, f.endswith("burnsim/run/step.py")) == ("step", True)
                    or (fn, f.endswith("burnsim/run/metrics.py")) == ("evaluate", True))
        shares = {}
        for process, (path, function) in PROCESSES.items():
            spent = sum(t[3] for (f, _, fn), t in stats.items()
                        if fn == function and f.endswith(path))
            if spent > 0 and process != "recording":
                shares[process] = spent / total
        wall = float(np.median(plain))
        row = {"experiment": name, "steps": result.steps,
               "steps_per_s": result.steps / wall, "shares": shares}
        if record:
            row["recording_overhead"] = float(np.median(recorded)) / wall - 1.0
        rows.append(row)
    return rows
