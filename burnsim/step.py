"""One simulation step: the processes of DESIGN.md §1, in order."""

from __future__ import annotations

from burnsim import cells, ignition, spread
from burnsim.model import Model
from burnsim.state import State


def start_sources(model: Model, state: State, until: float) -> None:
    """Ignition sources whose start time is at most ``until`` [s] give the front its start."""
    while (state.next_source < len(model.sources)
           and model.sources[state.next_source].start <= until):
        source = model.sources[state.next_source]
        state.front.add_seeds(*ignition.source_seeds(source, model.grid, state.centres,
                                                     state.slowness, model.start_radius))
        state.next_source += 1


def step(model: Model, state: State) -> None:
    """Advance ``state`` by one time step ``model.dt``."""
    until = (state.step + 1) * model.dt  # not accumulated: no drift over many steps
    start_sources(model, state, until)
    ignited = spread.advance(state.front, model.kernel, state.centres, state.slowness, until)
    cells.ignite(state.cells, ignited)
    cells.burn_out(state.cells, state.front.arrival, model.burn_duration, until)
    state.step += 1
    state.time = until
