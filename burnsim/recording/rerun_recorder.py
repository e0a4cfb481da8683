"""The Rerun recorder: one ``.rrd`` per run, replayable, queryable and comparable.

Entities (stable; docs/recordings.md documents them):

- ``/sheet/cells`` — cell states as a segmentation image (0 unburnt,
  1 burning, 2 burnt) with an annotation context, every frame; drawn as the
  sheet stands in the 3D view: its top row is the sheet's far edge (largest y).
- ``/sheet/ignition_time`` — ignition time per cell [s] as a tensor, -1 where
  not yet ignited, rows as ``/sheet/cells``; every simulated second and at the
  last frame (it holds the whole history of the front, so more often would
  only grow the file).
- ``/sheet/mesh`` — the sheet mesh with per-vertex colours, burnt blocks
  removed; positions every frame when a lattice deforms it, else once.
- ``/lattice/vertices`` and ``/lattice/springs`` — the bottom layer's control
  vertices (blue points) and the top layer as red grid lines along its
  structural springs, every frame, when the scene has a lattice; only material
  that is left (springs with at least half their stiffness, and the vertices
  they hold).
- ``/fire/flames`` — the flame surface, every frame, when the scene has
  particles (``recording.flames`` surface or both): a tapered tongue over each
  burning vertex of the display mesh, as tall as the glowing gas above it,
  yellow-white at its base to deep red at its tip.
- ``/fire/particles`` — live fire particles, every frame, when the scene has
  particles and ``recording.flames`` is particles or both: positions, a
  temperature band (class id; its colour, static, from deep red at
  ``recording.glow_temperature`` to yellow-white at birth, light grey smoke
  below it when ``recording.smoke``) and the band's radius (larger the hotter).
- ``/metrics/<name>`` — every scalar metric, every frame.

A comparison run (``lattice.model = both``) records each sheet under its
model: ``/ours/sheet/mesh``, ``/ours/lattice/...``, ``/melek/sheet/mesh``,
``/melek/lattice/...``, and the strain of each as ``/metrics/ours/...`` and
``/metrics/melek/...``, with a blueprint that shows them side by side.

Timelines: ``step`` (sequence) and ``sim_time`` (duration). Wall-clock
``log_time`` is off, so the same config and seed give the same file
contents. Properties: experiment, config (JSON), config hash, seed, and
the burnsim and rerun versions (``burnsim``), sent as the run starts; how it
ended (``burnsim_status``: complete, interrupted or failed, with its last step
and time and the error), sent as it closes, so a recording without them was
never closed.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import rerun as rr

from burnsim.config import Experiment
from burnsim.errors import BurnsimError
from burnsim.fire.cells import STATE_NAMES
from burnsim.recording.flames import FlameSurface
from burnsim.recording.layout import (
    APPLICATION_ID,
    LATTICE_LINE_COLOUR,
    LATTICE_LINE_RADIUS,
    LATTICE_VERTEX_COLOUR,
    LATTICE_VERTEX_RADIUS,
    PROPERTIES,
    SMOKE_BANDS,
    STATE_COLOURS,
    STATUS_PROPERTIES,
    blueprint,
    comparison_blueprint,
    grid_lines,
    line_strips,
    metric_colours,
    particle_bands,
    particle_style,
    sheets,
    with_stable_ids,
)
from burnsim.recording.sinks import LiveSession, RecordingError, RecordingFile
from burnsim.run.appearance import DisplayMesh, display_cells
from burnsim.run.model import Model
from burnsim.run.recorder import Recorder, RunInfo
from burnsim.run.state import State
from burnsim.shell.burnout import LIVE_SPRING
from burnsim.shell.state import LatticeState

#: Frames of metrics buffered before they are sent as columns.
METRIC_BATCH = 64
#: Seconds the closing flush may wait for a live viewer to take what is left [s].
FLUSH_TIMEOUT = 30.0


def seen_from_above(cells: np.ndarray) -> np.ndarray:
    """A (rows, cols) cell array as an image shows the sheet seen from its front: the
    image's top row is the sheet's far edge (largest y; a hung sheet's top), so a fire
    climbing a curtain climbs the image. A view (rows reversed)."""
    return cells[::-1]


class RerunRecorder(Recorder):
    """Writes a run to ``path`` (a ``.rrd`` file) and, where ``live`` is given, streams
    it to that viewer or server as well: the same content and layout. ``path`` may be
    None for a run that is only watched live.

    After :meth:`close`, :attr:`written` says whether the file is in place, and
    :attr:`kept_previous` whether an existing file was left as it was because the run
    was stopped before it recorded anything past its first frame, and :attr:`live_lost`
    why a live viewer did not take the whole run (it went away), or None.
    """

    def __init__(self, path: str | Path | None, config: Experiment,
                 live: LiveSession | None = None):
        if path is None and live is None:
            raise BurnsimError("a recording needs a file, a live viewer, or both")
        self.path = Path(path) if path is not None else None
        self.file = RecordingFile(self.path) if self.path is not None else None
        self.live = live
        self.written = False
        self.kept_previous = False
        self.live_lost: str | None = None  # why a live viewer lost part of the run
        self.options = config.recording
        self.total_steps = config.total_steps
        self.stream: rr.RecordingStream | None = None
        self.mesh: DisplayMesh | None = None
        self._kept_vertices: np.ndarray | None = None  # (K,) mesh vertices logged
        self._kept_triangle_count = 0
        self._next_ignition_log = 0.0
        self._last_state: tuple[Model, State] | None = None
        self._ignition_logged_step: int | None = None
        self._metric_rows: list[tuple[int, float, dict[str, float]]] = []
        self._metric_styled = False
        self._band_radii = np.zeros(0, np.float32)
        self._frames = 0

    def reserve(self, replace: bool = False) -> None:
        """Take the file's lock now (a second writer of the path is refused while this
        run holds it), and refuse a file that is there unless ``replace``: checked under
        the lock, so two runs started together never both write it."""
        if self.file is None:
            return
        self.file.check_writable()
        self.file.acquire()
        if not replace and self.path.exists():
            self.file.release()
            raise RecordingError(f"{self.path} exists; pass --force to overwrite it")

    def open(self, run: RunInfo, model: Model) -> None:
        # Chunks are cut every 256 logged rows, never by the clock or by size: their
        # boundaries follow the data, so the same run gives recordings that compare equal.
        batching = rr.ChunkBatcherConfig(flush_num_rows=256, flush_num_bytes=2**40,
                                         flush_tick=3600.0)
        stream = rr.RecordingStream(APPLICATION_ID, recording_id=f"{run.experiment}-"
                                    f"{run.config_hash}", batcher_config=batching)
        stream.set_log_time_enabled(False)
        layout = with_stable_ids(comparison_blueprint() if len(sheets(model)) > 1
                                 else blueprint(), run.experiment)
        sinks = []
        if self.file is not None:
            if not self.file.locked:  # a caller that did not reserve it: taken now
                self.reserve(replace=True)
            try:
                sinks.append(self.file.sink())
            except BurnsimError:
                self.file.release()
                raise
        if self.live is not None:
            sinks.append(self.live.sink())
        try:
            stream.set_sinks(*sinks, default_blueprint=layout)
        except Exception as exc:  # rerun raises its own error types for unwritable paths
            if self.file is not None:
                self.file.opened()
                stream.disconnect()
                self.file.finish(keep=False)
            raise RecordingError(f"cannot write recording {self.path}: {exc}") from None
        if self.file is not None:
            self.file.opened()
        stream.send_property(PROPERTIES, rr.AnyValues(
            experiment=run.experiment, config=run.config_json, config_hash=run.config_hash,
            seed=run.seed, burnsim_version=run.burnsim_version, rerun_version=rr.__version__,
        ))
        self.stream = stream
        # The 3D views put "up" against gravity: +y for a hanging sheet, else +z.
        hanging = abs(model.gravity[1]) > abs(model.gravity[2])
        stream.log("/", rr.ViewCoordinates.RIGHT_HAND_Y_UP if hanging
                   else rr.ViewCoordinates.RIGHT_HAND_Z_UP, static=True)
        if self.options.cells:
            stream.log("/sheet/cells", rr.AnnotationContext(
                [rr.AnnotationInfo(id=k, label=name, color=STATE_COLOURS[k])
                 for k, name in STATE_NAMES.items()]), static=True)
        if self.options.mesh:
            self.mesh = DisplayMesh.build(model, display_cells(
                model, self.options.mesh_cells, self.options.mesh_per_lattice_cell))
            # Static data shadows temporal data of the same component in Rerun: only what
            # never changes (a flat sheet's positions) is static; triangles are per frame.
            if model.lattice is None:
                stream.log("/sheet/mesh", rr.Mesh3D.from_fields(
                    vertex_positions=self.mesh.rest_positions()), static=True)
        self._sheets = sheets(model)
        if model.particles is not None:
            if self.options.flames != "surface":
                self._log_particle_style(model)
            self.flames = FlameSurface(model, self.options.glow_temperature,
                                       self.mesh or DisplayMesh.build(model, display_cells(
                                           model, self.options.mesh_cells,
                                           self.options.mesh_per_lattice_cell)),
                                       self._sheets[0][1])
        if model.lattice is not None:
            self._strip_points, self._strip_springs = grid_lines(model.lattice)
            for prefix, _ in self._sheets:  # the lattice's style, once: colours and sizes
                stream.log(f"{prefix}/lattice/vertices", rr.Points3D.from_fields(
                    colors=LATTICE_VERTEX_COLOUR, radii=LATTICE_VERTEX_RADIUS), static=True)
                stream.log(f"{prefix}/lattice/springs", rr.LineStrips3D.from_fields(
                    colors=LATTICE_LINE_COLOUR, radii=LATTICE_LINE_RADIUS), static=True)

    def frame(self, model: Model, state: State, metrics: dict[str, float]) -> None:
        failed = self.file.failure() if self.file is not None else None
        if failed is not None:  # a full disk, say: the run stops here, with this error
            raise failed
        stream = self.stream
        self._frames += 1
        stream.set_time("step", sequence=state.step)
        stream.set_time("sim_time", duration=state.time)
        grid = model.grid
        if self.options.cells:
            stream.log("/sheet/cells", rr.SegmentationImage(seen_from_above(
                grid.unpad(state.cells.state))))
            if state.time >= self._next_ignition_log - 1e-9:
                self._log_ignition_time(model, state)
                self._next_ignition_log = math.floor(state.time + 1e-9) + 1.0
        if self.mesh is not None:
            triangles = self.mesh.kept_triangles(model, state)
            # Burnt blocks never come back, so the kept set changes iff its size does.
            changed = (self._kept_vertices is None
                       or len(triangles) != self._kept_triangle_count)
            if changed:
                self._kept_triangle_count = len(triangles)
                if model.lattice is None:  # the static positions hold every vertex
                    self._kept_vertices = np.arange(len(self.mesh.rest_positions()))
                else:  # only the vertices the kept triangles use are logged from now on
                    self._kept_vertices, local = np.unique(triangles, return_inverse=True)
                    triangles = local.reshape(-1, 3).astype(np.uint32)
            kept = self._kept_vertices
            colours = self.mesh.vertex_colours(model, state)[kept]
            for prefix, which in self._sheets:
                lattice = getattr(state, which)
                if self._kept_triangle_count == 0:  # the viewer refuses a mesh of no triangles
                    if changed:
                        stream.log(f"{prefix}/sheet/mesh", rr.Clear(recursive=False))
                    continue
                stream.log(f"{prefix}/sheet/mesh", rr.Mesh3D.from_fields(
                    vertex_positions=(self.mesh.positions(model, lattice.positions)[kept]
                                      if lattice is not None else None),
                    vertex_colors=colours, triangle_indices=triangles if changed else None))
        if model.lattice is not None:
            for prefix, which in self._sheets:
                self._log_lattice(model, prefix, getattr(state, which))
        if model.particles is not None and self.options.flames != "surface":
            self._log_particles(model, state)
        if model.particles is not None and self.options.flames != "particles":
            self._log_flames(model, state)
        if self.options.metrics:
            self._metric_rows.append((state.step, state.time, metrics))
            if len(self._metric_rows) >= METRIC_BATCH:
                self._send_metrics()
        self._last_state = (model, state)

    def _log_lattice(self, model: Model, prefix: str, lattice: LatticeState) -> None:
        """The bottom layer's control vertices (blue points) and the top layer as red grid
        lines along its structural springs, of the material that is left (burnt-away
        pieces fall or blow out of the view). The lines hold the top vertices, so they
        are not logged twice."""
        x = lattice.positions.astype(np.float32)
        live = lattice.spring_weight >= LIVE_SPRING
        held = np.zeros(len(x), bool)
        held[model.lattice.springs[live].ravel()] = True
        bottom = held[:model.lattice.couples]
        self.stream.log(f"{prefix}/lattice/vertices", rr.Points3D.from_fields(
            positions=x[:model.lattice.couples][bottom]))
        # The grid lines, broken where a spring has burnt.
        cut = self._strip_springs < 0
        cut[~cut] = ~live[self._strip_springs[~cut]]
        self.stream.log(f"{prefix}/lattice/springs", rr.LineStrips3D.from_fields(
            strips=line_strips(x[self._strip_points], np.flatnonzero(cut) + 1)))

    def _log_particles(self, model: Model, state: State) -> None:
        """Live particles: positions, a temperature band each (2 bytes; the band's colour,
        in the static annotation context, runs from faint grey smoke below the glow
        temperature through deep red to yellow-white at birth) and the band's radius, so
        the flame shrinks and reddens as it cools."""
        pool = state.particles
        band = particle_bands(pool.temperature[pool.alive], model.particles, self.options)
        shown = band >= 0
        self.stream.log("/fire/particles", rr.Points3D.from_fields(
            positions=pool.position[pool.alive][shown].astype(np.float32),
            class_ids=band[shown].astype(np.uint16),
            radii=self._band_radii[band[shown]]))

    def _log_flames(self, model: Model, state: State) -> None:
        """The flame surface of this frame (see :class:`FlameSurface`), when it changed."""
        drawn = self.flames.archetype(model, state)
        if drawn is not None:
            self.stream.log("/fire/flames", drawn)

    def _log_particle_style(self, model: Model) -> None:
        """What every frame's particles share: each temperature band's colour, and the
        radius [m] drawn for it."""
        colours, self._band_radii = particle_style(model.particles.radius)
        self.stream.log("/fire/particles", rr.AnnotationContext(
            [rr.AnnotationInfo(id=k, label=("smoke" if k < SMOKE_BANDS else "flame")
                               + f" {k}", color=colour)
             for k, colour in enumerate(colours)]), static=True)

    def _send_metrics(self) -> None:
        """Send the buffered metric rows as columns (much faster than one log per value)."""
        rows, self._metric_rows = self._metric_rows, []
        if not rows:
            return
        if not self._metric_styled:  # each metric's name and colour, once
            for name, colour in metric_colours(list(rows[0][2])).items():
                self.stream.log(f"/metrics/{name}", rr.SeriesLines(names=name, colors=colour),
                                static=True)
            self._metric_styled = True
        indexes = [rr.TimeColumn("step", sequence=[r[0] for r in rows]),
                   rr.TimeColumn("sim_time", duration=[r[1] for r in rows])]
        for name in rows[0][2]:
            values = np.array([r[2][name] for r in rows], dtype=np.float64)
            self.stream.send_columns(f"/metrics/{name}", indexes=indexes,
                                     columns=rr.Scalars.columns(scalars=values))

    def _log_ignition_time(self, model: Model, state: State) -> None:
        grid = model.grid
        times = np.where(grid.unpad(state.front.ignited), grid.unpad(state.front.arrival), -1.0)
        self.stream.log("/sheet/ignition_time", rr.Tensor(
            seen_from_above(times).astype(np.float32), dim_names=("y, far edge first", "x")))
        self._ignition_logged_step = state.step

    def close(self, error: BaseException | None = None) -> None:
        """Finish the recording and rename its file into place; ``error`` is what stopped
        the run early (None for a run that ended), stored as its status. Ctrl-C or
        SIGTERM arriving while it closes (a run stopped just as it ends) does not leave
        it half-written: the close is finished, then the interruption goes on."""
        try:
            self._finish(error)
        except KeyboardInterrupt:
            self._finish(error or KeyboardInterrupt())
            raise

    def _finish(self, error: BaseException | None) -> None:
        if self.stream is None:  # never opened (the build failed): only the lock to free
            if self.file is not None:
                self.file.release()
            return
        self._send_metrics()
        if self._last_state is not None:
            model, state = self._last_state
            if self.options.cells and self._ignition_logged_step != state.step:
                self.stream.set_time("step", sequence=state.step)
                self.stream.set_time("sim_time", duration=state.time)
                self._log_ignition_time(model, state)
        self.stream.send_property(STATUS_PROPERTIES, rr.AnyValues(**self._status(error)))
        try:
            self.stream.flush(timeout_sec=FLUSH_TIMEOUT)
        except Exception as exc:  # rerun's errors: a live viewer that went away, a timeout
            if self.live is None:
                raise
            self.live_lost = f"the live viewer at {self.live.url} stopped taking the run ({exc})"
        self.stream.disconnect()
        self.stream = None
        if self.file is None:
            return
        # A run stopped before it recorded more than its first frame does not replace a
        # recording that was there.
        stopped = isinstance(error, KeyboardInterrupt)
        self.kept_previous = stopped and self._frames <= 1 and self.path.exists()
        try:
            self.file.finish(keep=not self.kept_previous)
        except RecordingError:
            if isinstance(error, RecordingError):
                return  # the run already stops with this error
            raise
        self.written = not self.kept_previous

    def _status(self, error: BaseException | None) -> dict[str, object]:
        """How the run ended, as the recording stores it: ``complete``, ``interrupted``
        (Ctrl-C, SIGTERM) or ``failed`` (with the error), and the step and time the run
        reached (the state the recorder was last handed, as it stands now)."""
        state = self._last_state[1] if self._last_state is not None else None
        status = ("complete" if error is None
                  else "interrupted" if isinstance(error, KeyboardInterrupt) else "failed")
        return {"status": status, "last_step": state.step if state is not None else 0,
                "total_steps": self.total_steps,
                "last_time": state.time if state is not None else 0.0,
                "reason": "" if error is None else str(error) or type(error).__name__}
