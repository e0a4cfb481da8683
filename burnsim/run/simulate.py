"""The run loop: build the model once, step it, hand frames to a recorder."""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from burnsim.config import Experiment
from burnsim.config.files import (
    ConfigError,
    check_inputs,
    config_hash,
    config_json,
    validate,
)
from burnsim.errors import (
    NonFiniteStateError,
    NotConvergedError,
    UnphysicalStateError,
    UsageError,
)
from burnsim.run.metrics import evaluate, largest_live_strain, most_stretched_spring
from burnsim.run.model import Model, build_model, lattice_solver, solver_problem
from burnsim.run.recorder import NullRecorder, Recorder, RunInfo
from burnsim.run.state import State, initial_state
from burnsim.run.step import step
from burnsim.shell.solvers import Solver
from burnsim.version import __version__


@dataclass
class Result:
    """The outcome of :func:`simulate`.

    Attributes:
        config: the config that ran.
        model: its model.
        state: the final state.
        solver: the lattice's solver (its last step's substeps), or None.
        times: (F,) float64 [s] simulated time of each frame, from t = 0.
        metrics: name -> (F,) float64, every metric at each frame: the steps at the
            recording's frame rate (``recording.frame_rate``; at ``1 / dt``, every step),
            the first and the last step included, recorded or not.
        frame_steps: the F steps of those frames, which the recorder was handed.
        wall_time: seconds of wall-clock time the step loop took.
        build_time: seconds it took to build the model and the first state.
    """

    config: Experiment
    model: Model
    state: State
    solver: Solver | None
    times: np.ndarray
    metrics: dict[str, np.ndarray]
    frame_steps: list[int]
    wall_time: float
    build_time: float = 0.0

    @property
    def steps(self) -> int:
        return self.state.step

    def at(self, name: str, seconds: float) -> float:
        """Metric ``name`` at the frame nearest ``seconds`` [s] of simulated time (a frame
        within half a frame's interval of it: ``recording.frame_rate`` sets the interval)."""
        frame = int(np.argmin(np.abs(self.times - seconds)))
        return float(self.metrics[name][frame])

    def final_metrics(self) -> dict[str, float]:
        return {name: float(values[-1]) for name, values in self.metrics.items()}


def frame_schedule(dt: float, steps: int, frame_rate: float) -> np.ndarray:
    """Steps recorded at ``frame_rate`` frames per simulated second.

    Step 0, every step in which ``t * frame_rate`` passes a whole number, and
    the last step. ``dt`` [s], ``frame_rate`` [1/s]; returns sorted int64 steps.
    """
    frame_index = np.floor(np.arange(steps + 1) * dt * frame_rate + 1e-9)
    chosen = np.flatnonzero(np.diff(frame_index) > 0) + 1
    return np.unique(np.concatenate([[0], chosen, [steps]])).astype(np.int64)


class History:
    """Every metric's value after each step, kept as the run goes: in arrays grown by
    doubling, so a long run's history is never allocated whole before its first step
    (and a run stopped early holds only what it ran)."""

    def __init__(self, expected: int):
        self.capacity = min(expected, 1024)
        self.count = 0
        self.columns: dict[str, np.ndarray] = {}

    def append(self, values: dict[str, float]) -> None:
        """Add the values after one more step (a metric first seen now is NaN before)."""
        if self.count == self.capacity:
            self.capacity *= 2
            for name, column in self.columns.items():
                grown = np.full(self.capacity, np.nan)
                grown[:self.count] = column[:self.count]
                self.columns[name] = grown
        for name, value in values.items():
            column = self.columns.get(name)
            if column is None:
                column = self.columns[name] = np.full(self.capacity, np.nan)
            column[self.count] = value
        self.count += 1

    def arrays(self) -> dict[str, np.ndarray]:
        """name -> (count,) float64, one value after each step so far."""
        return {name: column[:self.count] for name, column in self.columns.items()}


def run_info(config: Experiment) -> RunInfo:
    """The identity of a run of ``config``."""
    return RunInfo(config.name, config_json(config), config_hash(config), config.seed,
                   __version__)


def interruption(error: BaseException) -> KeyboardInterrupt | None:
    """The Ctrl-C (or SIGTERM, a KeyboardInterrupt subclass) inside ``error``'s chain, or
    None: a signal that lands while Numba loads a compiled kernel reaches Python as a
    SystemError caused by the KeyboardInterrupt."""
    seen = error
    while seen is not None:
        if isinstance(seen, KeyboardInterrupt):
            return seen
        seen = seen.__cause__ or seen.__context__
    return None


def advance(model: Model, state: State, solver: Solver | None) -> None:
    """One step; a solver that does not converge stops the run with its step and time."""
    try:
        step(model, state, solver)
    except NotConvergedError as exc:
        raise UnphysicalStateError(exc.what, state.step + 1, state.time + model.dt,
                                   exc.where) from None


def torn_where(model: Model, state: State) -> str:
    """Where the most stretched spring of the lattice is, and its rest length against its
    first, in words: a rest length far below its first is a curl that the couples'
    rest curvature asks of a spring longer than the curl's radius."""
    spring, middle = most_stretched_spring(model, state)
    rest = state.lattice.rest_length[spring]
    first = model.lattice.rest_length[spring]
    return (f"spring {spring} at ({middle[0]:.3g}, {middle[1]:.3g}, {middle[2]:.3g}) m, its "
            f"rest length {rest:.3g} m ({rest / first:.0%} of its first): a state no sheet "
            "survives, a blow-up of the solver, a load past the material's, or a curl "
            "tighter than the lattice holds, where the rest length has shrunk far (a finer "
            "lattice holds it; raise lattice.tear_strain only for a material that stretches "
            "this far)")


def runnable(config: Experiment, steps: int | None) -> Experiment:
    """``config`` checked as ``burnsim run`` checks it before it steps: a validated
    :class:`Experiment` (a dict is validated into one), a step count within the cap, the
    mask files it reads and the memory it takes here; a ConfigError naming the field
    otherwise, or a UsageError for what is not a config at all."""
    if isinstance(config, dict):
        config = validate(config, "config")
    if not isinstance(config, Experiment):
        raise UsageError(f"simulate() and record() take an Experiment "
                         f"(burnsim.load_experiment) or a dict of its fields, not "
                         f"{type(config).__name__}")
    if steps is not None:
        if isinstance(steps, bool) or not isinstance(steps, int):
            raise UsageError(f"steps = {steps!r}: must be a whole number")
        config = validate({**config.model_dump(mode="json", exclude={"duration", "steps"}),
                           "steps": steps}, "simulate(steps=...)", {"steps": f"steps={steps}"})
    check_inputs(config, config.name)
    problem = solver_problem(config)
    if problem is not None:
        raise ConfigError(config.name, [problem])
    return config


def run_loop(config: Experiment, model: Model, state: State, solver: Solver | None,
             recorder: Recorder, history: History, frames: list[int],
             progress: Callable[[int, int], None] | None) -> None:
    """Step ``state`` with ``solver`` to the end of the run: after every step the lattice's
    strain is checked within ``lattice.tear_strain`` (and the step itself checks it
    finite); at the frame rate, the metrics are taken (each checked finite), kept in
    ``history`` and handed to ``recorder`` with the frame. A blow-up is reported once, by
    these checks, not as numpy warnings."""
    total = model.steps
    # The tear bound is the dynamics' (ours): Melek's chain of rigid folds is a kinematic
    # baseline whose overstretch is the result it shows (Fig. 6), not a state to stop.
    lattice = config.lattice
    tear_strain = (lattice.tear_strain if lattice is not None and lattice.model != "melek"
                   else math.inf)
    schedule = set(frame_schedule(model.dt, total, model.frame_rate).tolist())
    with np.errstate(over="ignore", invalid="ignore", divide="ignore"):
        if progress is not None:
            progress(0, total)
        for k in range(total + 1):
            if k > 0:
                advance(model, state, solver)
                if math.isfinite(tear_strain):
                    check_tear(model, state, tear_strain)
            if k in schedule:
                values = evaluate(model, state)
                for name, value in values.items():
                    if not math.isfinite(value):
                        raise NonFiniteStateError(f"metric {name}", state.step, state.time,
                                                  "in the metrics of the whole sheet")
                history.append(values)
                recorder.frame(model, state, values)
                frames.append(k)
            if progress is not None and k > 0:
                progress(k, total)


def check_tear(model: Model, state: State, tear_strain: float) -> None:
    """Stop where and when a live spring of the lattice is strained past ``tear_strain``."""
    strain = largest_live_strain(model, state)
    if strain > tear_strain:
        raise UnphysicalStateError(
            f"a spring strained by {strain:.3g}, past lattice.tear_strain = {tear_strain:g}",
            state.step, state.time, torn_where(model, state))


def simulate(config: Experiment, *, recorder: Recorder | None = None,
             steps: int | None = None,
             progress: Callable[[int, int], None] | None = None,
             on_built: Callable[[float], None] | None = None) -> Result:
    """Run ``config`` and return its final state and metric history.

    Args:
        config: a validated experiment.
        recorder: where frames go (default: nowhere).
        steps: run this many steps instead of the config's.
        progress: called as ``progress(step, total)`` once the model is built
            (step 0) and after every step.
        on_built: called with the seconds the model and first state took to build
            (:attr:`Result.build_time`) as soon as they are built.

    The recorder is closed however the run ends (a non-finite state raises
    :class:`~burnsim.errors.NonFiniteStateError`, Ctrl-C raises
    KeyboardInterrupt), so what was recorded stays readable.
    """
    config = runnable(config, steps)
    recorder = recorder or NullRecorder()
    stopped: BaseException | None = None
    try:
        building = time.perf_counter()
        rng = np.random.default_rng(config.seed)
        model = build_model(config, rng)
        state = initial_state(model, rng)
        solver = lattice_solver(model)
        build_time = time.perf_counter() - building
        if on_built is not None:
            on_built(build_time)
        history, frames = History(len(frame_schedule(model.dt, model.steps,
                                                     model.frame_rate))), list[int]()
        started = time.perf_counter()
        recorder.open(run_info(config), model)
        run_loop(config, model, state, solver, recorder, history, frames, progress)
    except BaseException as exc:
        stopped = interruption(exc) or exc  # a Ctrl-C in a kernel's load, in any part
        if stopped is not exc:
            raise stopped from None
        raise
    finally:
        recorder.close(stopped)
    wall = time.perf_counter() - started
    times = np.asarray(frames, dtype=float) * model.dt
    return Result(config, model, state, solver, times, history.arrays(), frames, wall,
                  build_time)
