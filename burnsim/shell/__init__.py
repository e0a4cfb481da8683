"""The shell: the two-face FFD lattice and its physics.

- :mod:`~burnsim.shell.lattice`: the lattice's rest state, couples and springs.
- :mod:`~burnsim.shell.ffd`: the free-form deformation that embeds the sheet in the lattice.
- :mod:`~burnsim.shell.deformation`: the turn D per couple and the rest shape it curls (eqs. 4-8).
- :mod:`~burnsim.shell.forces`: springs, gravity, wind, ground and strain (eqs. 9-12).
- :mod:`~burnsim.shell.integrators`: explicit, symplectic and implicit steps (eqs. 13-15).
- :mod:`~burnsim.shell.implicit`: the linearised backward Euler step.
- :mod:`~burnsim.shell.materials`: the burnt areas' mass and springs.
- :mod:`~burnsim.shell.melek`: the Melek-style baseline, a kinematic chain of rigid folds.

Functions of arrays. The shell embeds the fire's cell grid (:mod:`burnsim.fire.grid`), and
nothing else of the fire.
"""
