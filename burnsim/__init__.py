"""burnsim: thin sheets burning — fire spread, deformation, flames — recorded to Rerun."""

from burnsim.config import Experiment
from burnsim.config.files import load_experiment
from burnsim.errors import BurnsimError, NonFiniteStateError, UnphysicalStateError, UsageError
from burnsim.recording.record import record
from burnsim.run.simulate import Result, simulate
from burnsim.version import __version__

__all__ = ["BurnsimError", "Experiment", "NonFiniteStateError", "Result", "UnphysicalStateError",
           "UsageError", "__version__", "load_experiment", "record", "simulate"]
