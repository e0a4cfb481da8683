"""The shell: the two-face FFD lattice and its physics.

- :mod:`~burnsim.shell.lattice`: the lattice's rest state, couples and springs.
- :mod:`~burnsim.shell.ffd`: the free-form deformation that embeds the sheet in the lattice.
- :mod:`~burnsim.shell.deformation`: the turn D per couple and the rest shape it curls (eqs. 4-8).
- :mod:`~burnsim.shell.forces`: springs, gravity, wind, ground and strain (eqs. 9-12).
- :mod:`~burnsim.shell.state`: what a run changes in the lattice.
- :mod:`~burnsim.shell.step`: the lattice's own part of a step (curl, forces, material loss,
  integration), in order.
- :mod:`~burnsim.shell.solvers`: one solver object per scheme, chosen once, owning its scratch.
- :mod:`~burnsim.shell.integrators`: explicit, symplectic and implicit steps on arrays
  (eqs. 13-15).
- :mod:`~burnsim.shell.implicit`: the linearised backward Euler step.
- :mod:`~burnsim.shell.midsurface`: the mid-surface's discrete shell in small steps.
- :mod:`~burnsim.shell.midsurface_kernel`: its compiled substeps, laid out as stencils.
- :mod:`~burnsim.shell.frequency`: a bound of its highest frequency, which sets its substeps.
- :mod:`~burnsim.shell.stencil`: the springs grouped by index offset for the compiled substeps.
- :mod:`~burnsim.shell.contact`: self-contact between the couples.
- :mod:`~burnsim.shell.ground`: the ground's Coulomb friction, where it stops a couple.
- :mod:`~burnsim.shell.geometry`: normals and the mid-surface.
- :mod:`~burnsim.shell.burnout`: what burning takes from each couple: its mass and springs.
- :mod:`~burnsim.shell.melek`: the Melek-style baseline, a kinematic chain of rigid folds.

Functions of arrays and plain constants (no config models). The shell embeds the fire's
cell grid (:mod:`burnsim.fire.grid`), and nothing else of the fire.
"""
