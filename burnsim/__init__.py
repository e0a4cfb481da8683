"""burnsim: thin sheets burning — fire spread, deformation, flames — recorded to Rerun."""

__version__ = "0.1.0"

from burnsim.config import Experiment  # noqa: E402
from burnsim.errors import BurnsimError  # noqa: E402
from burnsim.experiments import load_experiment  # noqa: E402
from burnsim.simulate import Result, simulate  # noqa: E402

__all__ = ["BurnsimError", "Experiment", "Result", "__version__", "load_experiment", "simulate"]
