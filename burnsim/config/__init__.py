"""What a run is asked to be: the experiment config and the files it comes from.

- :mod:`~burnsim.config.schema`: the config's sections, strict pydantic models with units
  and ranges.
- :mod:`~burnsim.config.experiment`: the whole config, :class:`Experiment`, and its checks
  across sections (stability, sizes).
- :mod:`~burnsim.config.files`: finding, reading, overriding and writing experiment files.
- :mod:`~burnsim.config.shell_material`: a lattice's springs, thickness and mass derived from
  its material in physical units.
- :mod:`~burnsim.config.masks`: ignition mask images.
- :mod:`~burnsim.config.resources`: what a run needs of the machine (its peak memory).

The edges and the run's model builder read these models; the fire and the shell never do.
"""

from burnsim.config.experiment import Experiment, stable_step_bound
from burnsim.config.schema import (
    Environment,
    Grain,
    Ignition,
    Integrator,
    Lattice,
    LineIgnition,
    MaskIgnition,
    Material,
    Particles,
    PointIgnition,
    Recording,
    Sheet,
    Spread,
    Wind,
)

__all__ = ["Environment", "Experiment", "Grain", "Ignition", "Integrator", "Lattice",
           "LineIgnition", "MaskIgnition", "Material", "Particles", "PointIgnition", "Recording",
           "Sheet", "Spread", "Wind", "stable_step_bound"]
