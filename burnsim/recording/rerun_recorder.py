"""The Rerun recorder: one ``.rrd`` per run, replayable, queryable and comparable.

Entities (stable; the README documents them):

- ``/sheet/cells`` — cell states as a segmentation image (0 unburnt,
  1 burning, 2 burnt) with an annotation context, every frame.
- ``/sheet/ignition_time`` — ignition time per cell [s] as a tensor, -1 where
  not yet ignited; every simulated second and at the last frame (it holds the
  whole history of the front, so more often would only grow the file).
- ``/sheet/mesh`` — the sheet mesh with per-vertex colours, burnt blocks
  removed; positions every frame when a lattice deforms it, else once.
- ``/lattice/vertices`` and ``/lattice/springs`` — the bottom layer's control
  vertices (blue points) and the top layer as red grid lines along its
  structural springs, every frame, when the scene has a lattice; only material
  that is left (springs with at least half their stiffness, and the vertices
  they hold).
- ``/fire/particles`` — live fire particles, every frame, when the scene has
  particles: positions, a temperature band (class id; its colour, static, from deep
  red at ``recording.glow_temperature`` to yellow-white at birth, light grey smoke
  below it when ``recording.smoke``) and the band's radius (larger the hotter).
- ``/metrics/<name>`` — every scalar metric, every frame.

A comparison run (``lattice.model = both``) records each sheet under its
model: ``/ours/sheet/mesh``, ``/ours/lattice/...``, ``/melek/sheet/mesh``,
``/melek/lattice/...``, and the strain of each as ``/metrics/ours/...`` and
``/metrics/melek/...``, with a blueprint that shows them side by side.

Timelines: ``step`` (sequence) and ``sim_time`` (duration). Wall-clock
``log_time`` is off, so the same config and seed give the same file
contents. Properties: experiment, config (JSON), config hash, seed, and
the burnsim and rerun versions.
"""

from __future__ import annotations

import itertools
import math
import os
import uuid
from pathlib import Path

import numpy as np
import pyarrow as pa
import rerun as rr
import rerun.blueprint as rrb

from burnsim.config import Experiment
from burnsim.errors import BurnsimError
from burnsim.fire.cells import STATE_NAMES
from burnsim.run.appearance import DisplayMesh, display_cells
from burnsim.run.metrics import LIVE_SPRING
from burnsim.run.model import Model
from burnsim.run.recorder import Recorder, RunInfo
from burnsim.run.state import LatticeState, State
from burnsim.shell.lattice import STRUCTURAL

APPLICATION_ID = "burnsim"
PROPERTIES = "burnsim"
SWEEP_PROPERTIES = "burnsim_sweep"  # the properties of a sweep's overlay instead
METRIC_BATCH = 64  # frames of metrics buffered before they are sent as columns
STATE_COLOURS = {0: (236, 228, 205), 1: (255, 120, 0), 2: (40, 40, 40)}
FLAME_BANDS = 12  # temperature bands of the glowing particles, from glow to birth
SMOKE_BANDS = 4  # bands of the cooler ones, from death to glow
#: The flame's colour ramp, glow temperature to birth: deep red, red, orange, yellow,
#: yellow-white (the colours of a black body from about 800 K to 1400 K, brightened for
#: the screen), at these shares of the way from the glow temperature to the birth one.
FLAME_RAMP = np.array([[140, 20, 0], [225, 60, 0], [255, 140, 10], [255, 215, 70],
                       [255, 250, 215]], dtype=float)
FLAME_STOPS = np.array([0.0, 0.2, 0.42, 0.65, 0.9])
SMOKE_COLOURS = ((120, 120, 120), (165, 162, 158))  # the coolest smoke to the smoke at glow


#: Distinct line colours (Tableau 10): the k-th series of a plot takes the k-th.
SERIES_COLOURS = ((31, 119, 180), (255, 127, 14), (44, 160, 44), (214, 39, 40),
                  (148, 103, 189), (140, 86, 75), (227, 119, 194), (127, 127, 127),
                  (188, 189, 34), (23, 190, 207))

#: The metrics each plot of a run's layout shows, in the order of their colours.
PLOTS = {
    "fire": ("burnt_fraction", "burning_fraction", "ignited_fraction"),
    "sheet": ("lift", "mean_height", "sheet_strain_p95", "strain_p95", "sheet_overstretched"),
    "strain": tuple(f"{name}/{key}" for name in ("ours", "melek")
                    for key in ("sheet_strain_max", "corner_strain_max", "sheet_overstretched")),
}

#: Legends sit top left, where the rising curves of a burn are not yet.
LEGEND = rrb.PlotLegend(corner=rrb.Corner2D.LeftTop, visible=True)


def series_colour(index: int) -> tuple[int, int, int]:
    """The colour of the ``index``-th series of a plot."""
    return SERIES_COLOURS[index % len(SERIES_COLOURS)]


def metric_colours(names: list[str]) -> dict[str, tuple[int, int, int]]:
    """A colour for every metric: in each plot its position there, so no two series of
    a plot share one; a metric in no plot takes its place among those."""
    colours = {name: series_colour(k) for shown in PLOTS.values()
               for k, name in enumerate(shown)}
    rest = [name for name in names if name not in colours]
    colours.update({name: series_colour(k) for k, name in enumerate(rest)})
    return {name: colours[name] for name in names}


def particle_bands(temperature: np.ndarray, spec, options) -> np.ndarray:
    """The drawn band of each particle of ``temperature`` (K,) [K]: ``SMOKE_BANDS`` up
    to ``SMOKE_BANDS + FLAME_BANDS - 1`` for the glowing ones (hotter, higher),
    ``0 .. SMOKE_BANDS - 1`` for smoke, -1 where smoke is not drawn. int64 (K,)."""
    glow = options.glow_temperature
    flame = np.clip((temperature - glow) / max(spec.temperature - glow, 1e-9), 0.0, 1.0)
    smoke = np.clip((temperature - spec.death_temperature)
                    / max(glow - spec.death_temperature, 1e-9), 0.0, 1.0)
    band = np.where(temperature >= glow,
                    SMOKE_BANDS + np.rint(flame * (FLAME_BANDS - 1)).astype(np.int64),
                    np.rint(smoke * (SMOKE_BANDS - 1)).astype(np.int64))
    return band if options.smoke else np.where(temperature >= glow, band, -1)


def particle_style(radius: float) -> tuple[list[tuple[int, int, int]], np.ndarray]:
    """Each band's colour and drawn radius [m] (float32): light grey smoke at a third of
    ``radius``, the flame from half ``radius`` at the glow temperature to twice it at
    birth."""
    heat = np.linspace(0.0, 1.0, FLAME_BANDS)
    flame = np.stack([np.interp(heat, FLAME_STOPS, FLAME_RAMP[:, c]) for c in range(3)],
                     axis=-1)
    smoke = np.linspace(*np.array(SMOKE_COLOURS, dtype=float), SMOKE_BANDS)
    colours = [tuple(int(round(c)) for c in colour) for colour in np.vstack([smoke, flame])]
    radii = np.concatenate([np.full(SMOKE_BANDS, 1 / 3), 0.5 + 1.5 * heat]) * radius
    return colours, radii.astype(np.float32)


def sheets(model: Model) -> list[tuple[str, str]]:
    """The recorded sheets: (entity prefix, which lattice state) pairs.

    One sheet at ``/sheet/mesh`` and ``/lattice/...``; a comparison run
    (``lattice.model = both``) records ``/ours/...`` and ``/melek/...``.
    """
    if model.lattice is not None and model.lattice.physics.model == "both":
        return [("/ours", "lattice"), ("/melek", "baseline")]
    return [("", "lattice")]


def comparison_blueprint() -> rrb.Blueprint:
    """Side by side: the cells, the two sheets, and both models' strain in one plot."""
    strain = [f"/metrics/{name}" for name in PLOTS["strain"]]
    return rrb.Blueprint(
        rrb.Horizontal(
            rrb.Spatial2DView(name="cells", origin="/sheet/cells"),
            rrb.Spatial3DView(name="ours", origin="/ours", contents=["/ours/**", "/fire/**"]),
            rrb.Spatial3DView(name="melek", origin="/melek",
                              contents=["/melek/**", "/fire/**"]),
            rrb.TimeSeriesView(name="strain", origin="/metrics", contents=strain,
                               plot_legend=LEGEND),
            column_shares=[1, 2, 2, 1],
        ),
        collapse_panels=False,
    )


def blueprint() -> rrb.Blueprint:
    """The layout a recording opens on: cells (2D), sheet (3D), metrics (plots)."""
    return rrb.Blueprint(
        rrb.Horizontal(
            rrb.Vertical(
                rrb.Spatial2DView(name="cells", origin="/sheet/cells"),
                rrb.TensorView(name="ignition time [s]", origin="/sheet/ignition_time"),
            ),
            rrb.Spatial3DView(name="sheet", origin="/",
                              contents=["/sheet/mesh", "/lattice/**", "/fire/**"]),
            rrb.Vertical(
                *[rrb.TimeSeriesView(name=plot, origin="/metrics", plot_legend=LEGEND,
                                     contents=[f"/metrics/{name}" for name in PLOTS[plot]])
                  for plot in ("fire", "sheet")],
            ),
            column_shares=[1, 2, 1],
        ),
        collapse_panels=False,
    )


def grid_lines(lattice) -> tuple[np.ndarray, np.ndarray]:
    """The top layer's structural springs as polylines: each row, then each column.

    Returns ``points`` (L,) int64, top-layer vertex indices in drawing order, and
    ``springs`` (L - 1,) int64, the structural spring from ``points[i]`` to
    ``points[i + 1]``, or -1 where one line ends and the next begins.
    """
    per_layer = (lattice.nx + 1) * (lattice.ny + 1)
    top = per_layer + np.arange(per_layer).reshape(lattice.ny + 1, lattice.nx + 1)
    points = np.concatenate([top.ravel(), top.T.ravel()])
    structural = np.flatnonzero((lattice.kind == STRUCTURAL)
                                & (lattice.springs[:, 0] >= per_layer))
    ends = np.sort(lattice.springs[structural], axis=1)
    keys = ends[:, 0] * (2 * per_layer) + ends[:, 1]
    order = np.argsort(keys)
    pairs = np.sort(np.stack([points[:-1], points[1:]], axis=1), axis=1)
    wanted = pairs[:, 0] * (2 * per_layer) + pairs[:, 1]
    found = np.minimum(np.searchsorted(keys[order], wanted), len(keys) - 1)
    springs = np.where(keys[order][found] == wanted, structural[order][found], -1)
    return points, springs


def line_strips(points: np.ndarray, breaks: np.ndarray) -> pa.ListArray:
    """Polylines of ``points`` (L, 3) float32 [m], a new one starting at each index of
    ``breaks`` (sorted), as the Arrow array Rerun stores: built from the flat points
    and the strips' offsets at once (Rerun converts a list of arrays strip by strip,
    which cost 4 ms a frame for a 17 x 17 lattice cut by the fire)."""
    offsets = np.concatenate([[0], breaks, [len(points)]]).astype(np.int32)
    flat = pa.FixedSizeListArray.from_arrays(pa.array(points.reshape(-1), pa.float32()), 3)
    kind = rr.components.LineStrip3DBatch._ARROW_DATATYPE
    return pa.ListArray.from_arrays(pa.array(offsets), flat.cast(kind.value_type), type=kind)


#: How the lattice is drawn: bottom vertices as blue points, the top layer as red lines
#: (colour as RGB, radius [m]).
LATTICE_VERTEX_COLOUR, LATTICE_VERTEX_RADIUS = (90, 140, 255), 0.0015
LATTICE_LINE_COLOUR, LATTICE_LINE_RADIUS = (235, 120, 100), 0.0004

#: Namespace of the blueprint's container and view ids.
BLUEPRINT_NAMESPACE = uuid.uuid5(uuid.NAMESPACE_URL, "https://burnsim/blueprint")


def with_stable_ids(layout: rrb.Blueprint, experiment: str) -> rrb.Blueprint:
    """The layout with every container and view id derived from the experiment and the
    item's place in the tree (Rerun draws them at random), so that two runs of one
    config write the same blueprint."""
    def visit(item, path: str) -> None:
        item.id = uuid.uuid5(BLUEPRINT_NAMESPACE, f"{experiment}/{path}")
        for index, child in enumerate(getattr(item, "contents", None) or []):
            if hasattr(child, "id"):
                visit(child, f"{path}/{index}")

    visit(layout.root_container, "root")
    return layout


#: Numbers the partial files of the recorders of one process.
_PARTIALS = itertools.count()


class RerunRecorder(Recorder):
    """Writes a run to ``path`` (a ``.rrd`` file)."""

    def __init__(self, path: str | Path, config: Experiment):
        self.path = Path(path)
        # Written beside the target and renamed onto it when the run ends, however it
        # ends: an existing file is only ever replaced by a complete recording, and two
        # runs never write into one file.
        self.partial = self.path.with_name(
            f".{self.path.name}.{os.getpid()}-{next(_PARTIALS)}.partial.rrd")
        self.written = False
        self.options = config.recording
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

    def check_writable(self) -> None:
        """A BurnsimError now if the recording cannot be written where it goes (before
        Rerun sees the path, so an unwritable one is one clear error, and a run can refuse
        it before it builds anything)."""
        try:
            self.partial.touch()
            self.partial.unlink()
        except OSError as exc:
            raise BurnsimError(f"cannot write recording {self.path}: "
                               f"{exc.strerror or exc}") from None

    def open(self, run: RunInfo, model: Model) -> None:
        self.check_writable()
        # Chunks are cut every 256 logged rows, never by the clock or by size: their
        # boundaries follow the data, so the same run gives recordings that compare equal.
        batching = rr.ChunkBatcherConfig(flush_num_rows=256, flush_num_bytes=2**40,
                                         flush_tick=3600.0)
        stream = rr.RecordingStream(APPLICATION_ID, recording_id=f"{run.experiment}-"
                                    f"{run.config_hash}", batcher_config=batching)
        stream.set_log_time_enabled(False)
        try:
            layout = with_stable_ids(comparison_blueprint() if len(sheets(model)) > 1
                                     else blueprint(), run.experiment)
            stream.save(self.partial, default_blueprint=layout)
        except Exception as exc:  # rerun raises its own error types for unwritable paths
            self.partial.unlink(missing_ok=True)
            raise BurnsimError(f"cannot write recording {self.path}: {exc}") from None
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
            self._log_particle_style(model)
        if model.lattice is not None:
            self._strip_points, self._strip_springs = grid_lines(model.lattice)
            for prefix, _ in self._sheets:  # the lattice's style, once: colours and sizes
                stream.log(f"{prefix}/lattice/vertices", rr.Points3D.from_fields(
                    colors=LATTICE_VERTEX_COLOUR, radii=LATTICE_VERTEX_RADIUS), static=True)
                stream.log(f"{prefix}/lattice/springs", rr.LineStrips3D.from_fields(
                    colors=LATTICE_LINE_COLOUR, radii=LATTICE_LINE_RADIUS), static=True)

    def frame(self, model: Model, state: State, metrics: dict[str, float]) -> None:
        stream = self.stream
        stream.set_time("step", sequence=state.step)
        stream.set_time("sim_time", duration=state.time)
        grid = model.grid
        if self.options.cells:
            stream.log("/sheet/cells", rr.SegmentationImage(grid.unpad(state.cells.state)))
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
        if model.particles is not None:
            self._log_particles(model, state)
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
        self.stream.log("/sheet/ignition_time",
                        rr.Tensor(times.astype(np.float32), dim_names=("y", "x")))
        self._ignition_logged_step = state.step

    def close(self) -> None:
        """Finish the file and rename it into place. Ctrl-C or SIGTERM arriving while it
        closes (a run stopped just as it ends) does not leave it half-written: the close
        is finished, then the interruption goes on."""
        try:
            self._finish()
        except KeyboardInterrupt:
            self._finish()
            raise

    def _finish(self) -> None:
        if self.stream is None:
            return
        self._send_metrics()
        if self._last_state is not None and self.options.cells:
            model, state = self._last_state
            if self._ignition_logged_step != state.step:
                self.stream.set_time("step", sequence=state.step)
                self.stream.set_time("sim_time", duration=state.time)
                self._log_ignition_time(model, state)
        self.stream.flush()
        self.stream.disconnect()
        self.stream = None
        os.replace(self.partial, self.path)
        self.written = True
