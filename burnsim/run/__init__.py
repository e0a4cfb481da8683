"""The run: what a run is and how it steps.

- :mod:`~burnsim.run.model`: what a run never changes, built once from a config.
- :mod:`~burnsim.run.state`: what it changes, step by step.
- :mod:`~burnsim.run.step`: one step, the processes in docs/design.md's order.
- :mod:`~burnsim.run.coupling`: where the fire and the lattice meet in a step.
- :mod:`~burnsim.run.simulate`: the run loop, its frame schedule and its checks.
- :mod:`~burnsim.run.metrics`: observables, pure functions of Model and State.
- :mod:`~burnsim.run.appearance`: what the sheet looks like (display mesh, colours).
- :mod:`~burnsim.run.cases`: Table 1 and controlled lattice cases for tests and benchmarks.
- :mod:`~burnsim.run.recorder`: the protocol a recorder implements (the run never knows where
  its output goes).
"""
