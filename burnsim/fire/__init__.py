"""The fire: the cell grid, its states and front, ignition, the flames and the heat they give.

- :mod:`~burnsim.fire.grid`: the cell grid and its padded flat indexing.
- :mod:`~burnsim.fire.cells`: cell states (unburnt, burning, burnt) and the fringe.
- :mod:`~burnsim.fire.ignition`: ignition points, lines and masks.
- :mod:`~burnsim.fire.spread`: the flat speed with its seeded grain, the spread speed
  (eq. 1) and the front solvers.
- :mod:`~burnsim.fire.marching`: the compiled fast march the eikonal front runs on.
- :mod:`~burnsim.fire.heap`: the march's binary heap of cells by time.
- :mod:`~burnsim.fire.particles`: the fire particles (paper §4.2(1)).
- :mod:`~burnsim.fire.heat`: heat (eq. 2) and pyrolysis (eq. 3) received by control vertices.

Functions of arrays; nothing here knows the lattice's state.
"""
