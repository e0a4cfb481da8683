"""burnsim: thin sheets burning — fire spread, deformation, flames — recorded to Rerun."""

from burnsim.config import Experiment
from burnsim.config.files import load_experiment
from burnsim.errors import BurnsimError
from burnsim.run.simulate import Result, simulate
from burnsim.version import __version__

__all__ = ["BurnsimError", "Experiment", "Result", "__version__", "load_experiment", "simulate"]
