"""How a burnsim recording looks: its entity styles (the cells' colours, the flames'
ramp, the lattice's lines), the metrics' plot colours and the layouts (blueprints) a
recording opens on, with ids stable from run to run."""

from __future__ import annotations

import uuid

import numpy as np
import pyarrow as pa
import rerun as rr
import rerun.blueprint as rrb

from burnsim.run.model import Model
from burnsim.shell.lattice import STRUCTURAL

APPLICATION_ID = "burnsim"
PROPERTIES = "burnsim"
SWEEP_PROPERTIES = "burnsim_sweep"  # the properties of a sweep's overlay instead
STATUS_PROPERTIES = "burnsim_status"  # how the run ended, sent as it closes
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


def flame_ramp(share: np.ndarray) -> np.ndarray:
    """The flame's colour (K, 3) float64 at ``share`` (K,) of the way from the glow
    temperature (0, deep red) to the birth temperature (1, yellow-white)."""
    share = np.atleast_1d(share)
    return np.stack([np.interp(share, FLAME_STOPS, FLAME_RAMP[:, c]) for c in range(3)],
                    axis=-1)


def particle_style(radius: float) -> tuple[list[tuple[int, int, int]], np.ndarray]:
    """Each band's colour and drawn radius [m] (float32): light grey smoke at a third of
    ``radius``, the flame from half ``radius`` at the glow temperature to twice it at
    birth."""
    heat = np.linspace(0.0, 1.0, FLAME_BANDS)
    flame = flame_ramp(heat)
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
        rrb.SelectionPanel(state="collapsed"),  # the views take the room; a click opens it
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
        rrb.SelectionPanel(state="collapsed"),  # the views take the room; a click opens it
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
