"""The recorder interface and the null recorder (tests, benchmarks, ``--no-record``)."""

from __future__ import annotations

from dataclasses import dataclass

from burnsim.run.model import Model
from burnsim.run.state import State


@dataclass(frozen=True)
class RunInfo:
    """What identifies a run: stored with its recording.

    Attributes:
        experiment: experiment name.
        config_json: the fully resolved config, canonical JSON.
        config_hash: hash of ``config_json``.
        seed: random seed.
        burnsim_version: version of burnsim that made the run.
    """

    experiment: str
    config_json: str
    config_hash: str
    seed: int
    burnsim_version: str


class Recorder:
    """Receives a run's frames; subclasses decide where they go.

    The simulation calls :meth:`open` once before the first frame,
    :meth:`frame` at the recording frame rate (step 0 included), and
    :meth:`close` once at the end, also when the run stops early (with what stopped it).
    """

    def open(self, run: RunInfo, model: Model) -> None:
        """Start the recording of ``run``; ``model`` holds what never changes."""

    def frame(self, model: Model, state: State, metrics: dict[str, float]) -> None:
        """Record the current ``state`` and its ``metrics``."""

    def close(self, error: BaseException | None = None) -> None:
        """Flush and finish; the output must be readable after this. ``error`` is what
        stopped the run early (a non-finite state, Ctrl-C), None for a run that ended."""


class NullRecorder(Recorder):
    """Records nothing."""
