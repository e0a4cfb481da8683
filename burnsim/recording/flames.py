"""The flame surface a recording draws at ``/fire/flames``: a tapered tongue over each
burning vertex of the display mesh, as tall as the glowing gas above it (the particles
hotter than ``recording.glow_temperature``), yellow-white at its base to deep red at its tip
(:func:`burnsim.run.appearance.flame_tongues`)."""

from __future__ import annotations

import numpy as np
import rerun as rr

from burnsim.recording.layout import flame_ramp
from burnsim.run.appearance import DisplayMesh, burning_vertices, flame_heights, flame_tongues
from burnsim.run.model import Model
from burnsim.run.state import State

#: A tongue shorter than this share of the display spacing is not drawn (a flat disc on the
#: sheet, not a flame).
LEAST_HEIGHT = 0.5
#: The fewest tongues the mesh has room for.
LEAST_ROOM = 16


class FlameSurface:
    """The flames of one sheet (``which``: the state's lattice it stands on), frame by frame.

    The mesh has room for a power of two of tongues: its triangles and colours (the same
    for every tongue) are logged only when the room changes, the unused tongues folded to
    a point, and every other frame logs the positions alone (a third of the bytes).
    """

    def __init__(self, model: Model, glow_temperature: float, mesh: DisplayMesh, which: str):
        gravity = np.linalg.norm(model.gravity)
        self.up = -model.gravity / gravity if gravity > 0 else np.array([0.0, 0.0, 1.0])
        self.glow_temperature = glow_temperature
        self.mesh = mesh
        self.which = which
        self.spacing = mesh.factor * model.grid.spacing  # [m] between display vertices
        self.room = 0  # tongues the logged triangles hold; 0: nothing shown

    def archetype(self, model: Model, state: State):
        """What to log at ``/fire/flames`` now: a Mesh3D (whole when the room changed, else
        its positions), a Clear when the last flame has gone out, or None."""
        burning = burning_vertices(self.mesh, model, state)
        lattice = getattr(state, self.which)
        if burning.size and lattice is not None:
            bases = self.mesh.positions(model, lattice.positions)[burning].astype(np.float64)
        else:
            bases = self.mesh.rest_positions()[burning].astype(np.float64)
        pool = state.particles
        glowing = pool.alive & (pool.temperature >= self.glow_temperature)
        tips = flame_heights(bases, pool.position[glowing], self.up, self.spacing)
        standing = tips > LEAST_HEIGHT * self.spacing
        count = int(standing.sum())
        if count == 0:
            shown, self.room = self.room > 0, 0
            return rr.Clear(recursive=False) if shown else None
        resized = count > self.room or (4 * count < self.room and self.room > LEAST_ROOM)
        if resized:
            self.room = max(LEAST_ROOM, 1 << (count - 1).bit_length())
        spare = self.room - count
        bases = np.concatenate([bases[standing], np.repeat(bases[standing][:1], spare, 0)])
        tips = np.concatenate([tips[standing], np.zeros(spare)])
        points, colours, triangles = flame_tongues(bases, tips, self.spacing, self.up,
                                                   flame_ramp)
        points.reshape(self.room, -1, 3)[count:] = bases[0]
        return rr.Mesh3D.from_fields(vertex_positions=points,
                                     vertex_colors=colours if resized else None,
                                     triangle_indices=triangles if resized else None)
