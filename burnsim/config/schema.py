"""The sections of an experiment config: strict pydantic models with physical bounds.

The edges (the CLI, the experiment loader, sweeps, benchmarks) and the run's model
builder read these models; the fire and the shell work on the plain values and arrays
that :mod:`burnsim.run.model` builds from them. The whole
config, which holds these sections, is :class:`burnsim.config.experiment.Experiment`.

Every field states its unit and range in its description, and the range is
enforced. Sections a scene does not use may be left out; the process behind
them is then neither allocated nor stepped. The module runs past 400 lines because
it is the config's one reference: every field's unit, range and meaning spelt out.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Annotated, Literal

from pydantic import BaseModel, ConfigDict, Field, field_validator, model_validator


class Strict(BaseModel):
    """Base of every config section: unknown keys are errors, values are validated.

    Strict types: a bool is not a number, a string is not a number or a bool (an int
    is a float); NaN and infinities are refused as not finite. Tuples may be given as
    lists (TOML has no tuples), their items still strict.
    """

    model_config = ConfigDict(extra="forbid", strict=True, allow_inf_nan=False,
                              validate_default=True, validate_assignment=True)


Coordinate = Annotated[float, Field(ge=0.0, description="sheet coordinate [m]")]


class Grain(Strict):
    """Seeded per-cell variation of the spread speed, for a ragged natural front."""

    amplitude: float = Field(
        0.0, ge=0.0, lt=1.0,
        description="relative standard deviation of the cell speed [1], 0 = off, range [0, 1)",
    )
    correlation_length: float = Field(
        0.005, gt=0.0, le=10.0,
        description="correlation length of the variation [m], range (0, 10]",
    )


class Material(Strict):
    """What the sheet is made of (paper Table 1, plus the constants we chose)."""

    V0: float = Field(
        ..., gt=0.0, le=1000.0,
        description=(
            "flat-sheet spread speed, eq. (1) [cells/s at N = 128]; the physical speed is "
            "V0 * side / 128 m/s whatever the resolution; range (0, 1000]"
        ),
    )
    Cv: float = Field(
        0.0, ge=0.0, le=1000.0,
        description="slope coefficient of eq. (1) [1]; the fire stalls where Cv*grad^2 >= 1",
    )
    burn_duration: float = Field(
        1.0, gt=0.0, le=3600.0,
        description="time a cell burns before it is burnt [s], range (0, 3600]",
    )
    grain: Grain = Field(default_factory=Grain, description="per-cell speed variation")


class Sheet(Strict):
    """The sheet: an N x N grid of square cells over a square of side `side`."""

    side: float = Field(1.0, gt=0.0, le=100.0, description="side length L [m], range (0, 100]")
    cells: int = Field(128, ge=8, le=8192, description="cells per side N [1], range [8, 8192]")
    material: Material

    @property
    def spacing(self) -> float:
        """Cell size h = L / N [m]."""
        return self.side / self.cells


class PointIgnition(Strict):
    """Fire started at one point of the sheet."""

    x: Coordinate
    y: Coordinate
    time: float = Field(0.0, ge=0.0, description="time the point catches fire [s], >= 0")


class LineIgnition(Strict):
    """Fire started along a straight segment of the sheet."""

    start: tuple[Coordinate, Coordinate] = Field(..., strict=False,
                                                 description="segment start (x, y) [m]")
    end: tuple[Coordinate, Coordinate] = Field(..., strict=False,
                                               description="segment end (x, y) [m]")
    time: float = Field(0.0, ge=0.0, description="time the segment catches fire [s], >= 0")


class MaskIgnition(Strict):
    """Fire started on the cells an image marks (resampled to the grid)."""

    path: str = Field(
        ..., min_length=1,
        description="image (PNG, ...) or .npy array; relative paths are from the experiment file",
    )
    time: float = Field(0.0, ge=0.0, description="time the marked cells catch fire [s], >= 0")
    threshold: float = Field(
        0.5, gt=0.0, lt=1.0,
        description="grey level above which a pixel ignites [1], range (0, 1); white burns",
    )


class Ignition(Strict):
    """Where and when the fire starts: any mix of points, lines and mask images."""

    points: list[PointIgnition] = Field(default_factory=list)
    lines: list[LineIgnition] = Field(default_factory=list)
    masks: list[MaskIgnition] = Field(default_factory=list)

    @model_validator(mode="after")
    def _at_least_one(self) -> Ignition:
        if not (self.points or self.lines or self.masks):
            raise ValueError("needs at least one of points, lines or masks")
        return self


class Spread(Strict):
    """How the fire front moves over the cells."""

    method: Literal["eikonal", "moore", "von_neumann"] = Field(
        "eikonal",
        description=(
            "eikonal: upwind eikonal solver converging to the true arrival times; moore / "
            "von_neumann: the paper's neighbour rule on 8 / 4 neighbours (lattice metric)"
        ),
    )
    order: Literal[1, 2] = Field(2, description="eikonal upwind order [1], 1 or 2")
    start_radius: float = Field(
        4.0, ge=0.0, le=32.0,
        description=(
            "eikonal only: cells within this many cells of an ignition start from their exact "
            "arrival time (straight 3D distance / speed) [cells], range [0, 32]"
        ),
    )


Vector3 = tuple[float, float, float]


class ShellMaterial(Strict):
    """The sheet's material in physical units; the lattice's mass, springs, face
    separation and damping follow from it (:mod:`burnsim.config.shell_material`), so the
    sheet bends, stretches and weighs the same at any lattice size."""

    areal_density: float = Field(
        ..., gt=0.0, le=100.0, description="mass per area q [kg/m^2], range (0, 100]")
    stretch_stiffness: float = Field(
        ..., gt=0.0, le=1e9,
        description="in-plane force per unit width per unit strain S [N/m], range (0, 1e9]")
    bending_stiffness: float = Field(
        ..., gt=0.0, le=1e6,
        description="moment per unit width per unit curvature B [N m], range (0, 1e6]")
    damping_rate: float = Field(
        0.0, ge=0.0, le=1e4,
        description="velocity damping per unit mass, eq. (12)'s Cdamping / mass [1/s], "
                    "range [0, 1e4]")
    spring_ratio: tuple[Annotated[float, Field(gt=0.0)], Annotated[float, Field(gt=0.0)],
                        Annotated[float, Field(ge=0.0)]] = Field(
        (1.0, 1.0, 1.0), strict=False,
        description="Kstructure : Kshear : Kflex [1], each > 0 (Kflex >= 0): how the "
                    "stretch stiffness is shared among the springs (Table 1's proportions)")


class Lattice(Strict):
    """The FFD control lattice of couples and its mass-spring dynamics (paper §4).

    Table 1 gives ``mass, Cp, Cdamping, Kstructure, Kshear, Kflex``; every
    other value is ours to choose and each experiment file says what it chose.
    """

    material: ShellMaterial | None = Field(
        None,
        description="the sheet's material in physical units; when given, mass, Cdamping, "
                    "Kstructure, Kshear, Kflex and thickness are derived from it (and may "
                    "be left out)")
    model: Literal["ours", "melek", "both"] = Field(
        "ours",
        description="deformation: ours (D turns the adjacent couples, springs carry it), "
                    "melek (D turns the whole far side rigidly, nothing relaxes it), or both "
                    "(one fire, two sheets: the fire follows ours; metrics and recording of each)")
    tear_strain: float = Field(
        1.0, gt=0.0, le=100.0,
        description="a spring of the lattice stretched past this strain [1] has left "
                    "every sheet's range: the run stops (exit 3) saying where and when. "
                    "Paper tears at 1-4% strain, cotton and silk wovens at 10-40% (their "
                    "elongation at break), so the default 1.0 (the spring twice its rest "
                    "length) is a state no material survives, a solver's blow-up or a "
                    "config out of its range; range (0, 100]")
    nx: int = Field(16, ge=1, le=256, description="lattice cells along x [1], range [1, 256]")
    ny: int = Field(16, ge=1, le=256, description="lattice cells along y [1], range [1, 256]")
    thickness: float = Field(
        0.002, gt=0.0, le=1.0,
        description="distance between the top and bottom layers [m], range (0, 1]")
    basis: Literal["trilinear", "bernstein"] = Field(
        "trilinear",
        description="FFD basis: trilinear (local, default) or bernstein (Sederberg-Parry)")
    mass: float = Field(..., gt=0.0, le=1e4, description="sheet mass [kg] (Table 1)")
    Cp: float = Field(1.0, ge=0.0, le=1e6, description="pyrolysis coefficient, eq. (3) (Table 1)")
    Cdamping: float = Field(
        1.7, ge=0.0, le=1e6,
        description="damping coefficient, eq. (12) [kg/s for the whole sheet] (Table 1)")
    Kstructure: float = Field(..., gt=0.0, le=1e9, description="structural springs [N/m]")
    Kshear: float = Field(..., gt=0.0, le=1e9, description="shear springs [N/m]")
    Kflex: float = Field(..., gt=0.0, le=1e9, description="flexion springs [N/m]")
    Kbetween: float | None = Field(
        None, gt=0.0, le=1e9,
        description="springs between the faces, straight and crossed [N/m]; they keep the "
                    "couples across the mid-surface so the faces carry bending; unset = "
                    "Kstructure. With a [lattice.material] they carry part of its stretch "
                    "stiffness S and must stay below S / 2 (the faces take the rest)")
    alpha: float = Field(
        0.0, ge=-1e6, le=1e6,
        description="heat deformation coefficient, eq. (6): shrinkage of a face per unit of "
                    "heat it receives more than the other [1 per unit of heat]; the rest "
                    "curvature grows by alpha dT / thickness")
    beta: float = Field(
        0.0, ge=-1e6, le=1e6,
        description="pyrolysis deformation coefficient, eq. (6): face shrinkage per unit of "
                    "pyrolysis difference [1 per unit of pyrolysis]")
    max_curvature: float | None = Field(
        None, gt=0.0, le=1e6,
        description="largest rest curvature the charring can give [1/m] (a material that "
                    "curls no tighter than a radius of 1 / max_curvature); unbounded if unset")
    self_contact: float | None = Field(
        None, ge=0.71, le=4.0,
        description="distance the sheet keeps from itself where it meets itself (a flap "
                    "curling onto the sheet, a fold), in lattice spacings [1], range "
                    "[0.71, 4]: below 1/sqrt(2) of a spacing a couple can slip through a "
                    "flat cell of four others; unset = no self-contact (the sheet may pass "
                    "through itself)")
    contact_restitution: float = Field(
        0.0, ge=0.0, le=1.0,
        description="where the sheet meets itself, the share of a pair's approach speed it "
                    "parts with [1], range [0, 1]: 0 = inelastic (a fold lands and stays: "
                    "cloth and paper layers do not bounce off each other), 1 = elastic "
                    "(contact takes no energy)")
    Ct: float = Field(1.0, ge=0.0, le=1e9, description="heat coefficient, eq. (2) [1]")
    dmin: float = Field(
        0.005, gt=0.0, le=10.0,
        description="minimum distance of eqs. (2) and (3) [m], range (0, 10]")
    heat_source: Literal["particles", "flame_points"] = Field(
        "particles",
        description="what heats the lattice (eq. 2): the fire particles of [particles] "
                    "(the paper's flames), or flame_points, a fixed point flame_height above "
                    "each burning cell at flame_temperature (cheaper: no particle sums; for a "
                    "controlled case or a quick look)")
    burning_faces: Literal["exposed", "top"] = Field(
        "exposed",
        description="which faces of a burning cell burn (its flames, eq. 2's heat sources, "
                    "eq. 3's pyrolysis): exposed, each face the ground does not cover "
                    "(environment.quench_distance; a sheet on a table burns on its top, a hung "
                    "sheet on both faces, half its fire on each); top, the top face alone, as "
                    "the paper draws its flames")
    flame_height: float = Field(
        0.01, ge=0.0, le=10.0,
        description="height of a burning cell's heat source above its top face [m] "
                    "(heat_source = flame_points)")
    flame_temperature: float = Field(
        1200.0, ge=0.0, le=1e5, description="temperature of that heat source [K]")
    heat_bin: float | None = Field(
        None, gt=0.0, le=1.0,
        description="merge heat and pyrolysis sources in cubes of this side [m] (faster; "
                    "within 2% of the exact sums for a side <= dmin / 2); unset = exact sums")
    buoyancy: float = Field(
        0.0, ge=0.0, le=1e6,
        description="upward pressure on the sheet per unit of heat received per second "
                    "[N s / (heat m^2)]: each vertex is pushed by it times its area")
    stretch_limit: float | None = Field(
        None, gt=0.0, le=10.0,
        description="Provot's deformation constraint: largest spring strain [1], off if unset")
    stretch_passes: int = Field(
        4, ge=1, le=1000,
        description="most Jacobi passes of Provot's projection per step [1], range [1, 1000]: "
                    "a pass ends early once no spring is past the limit; violent forces (a "
                    "storm, an impulsive start) need more to hold it")
    residual_mass: float = Field(
        0.05, gt=0.0, le=1.0,
        description="share of an area's mass left once it has burnt (ash) [1], range (0, 1]")
    weakening_time: float = Field(
        1.0, gt=0.0, le=1e3,
        description="time over which springs of burnt material fade out [s], range (0, 1000]")

    @property
    def between_stiffness(self) -> float:
        """The springs between the faces [N/m]: ``Kbetween``, or ``Kstructure`` where unset."""
        return self.Kbetween if self.Kbetween is not None else self.Kstructure


@dataclass(frozen=True)
class SchemeTraits:
    """What a config must hold for a time-integration scheme (its solver is
    :mod:`burnsim.shell.solvers`'s of the same name).

    Attributes:
        step_bounded: its step itself must stay below the stiffness bound (explicit).
        substepped: it steps in substeps.
        spring_substeps: its substeps must each stay below the springs' stiffness bound
            (symplectic; the midsurface scheme's follow its own bending bound, which its
            solver checks).
        self_contact: it holds the sheet off itself (in its substeps).
        ground_friction: it applies the ground's friction (in its substeps).
        limits_stretch: it applies Provot's ``lattice.stretch_limit`` after its update (the
            midsurface scheme holds the stretch by the material's own S instead).
        factorises: it keeps a sparse factorisation (memory grows faster than the lattice).
    """

    step_bounded: bool
    substepped: bool
    spring_substeps: bool
    self_contact: bool
    ground_friction: bool
    limits_stretch: bool
    factorises: bool


#: Every scheme by name: the one table the config's checks read.
SCHEMES = {
    "symplectic": SchemeTraits(step_bounded=False, substepped=True, spring_substeps=True,
                               self_contact=True, ground_friction=True, limits_stretch=True,
                               factorises=False),
    "implicit": SchemeTraits(step_bounded=False, substepped=False, spring_substeps=False,
                             self_contact=False, ground_friction=False, limits_stretch=True,
                             factorises=True),
    "explicit": SchemeTraits(step_bounded=True, substepped=False, spring_substeps=False,
                             self_contact=False, ground_friction=False, limits_stretch=True,
                             factorises=False),
    "midsurface": SchemeTraits(step_bounded=False, substepped=True, spring_substeps=False,
                               self_contact=True, ground_friction=True, limits_stretch=False,
                               factorises=False),
}


class Integrator(Strict):
    """How the lattice is stepped in time (eqs. 13-15 and stable alternatives)."""

    scheme: Literal["symplectic", "implicit", "explicit", "midsurface"] = Field(
        "symplectic",
        description="symplectic: semi-implicit Euler, implicit damping, automatic substeps; "
                    "implicit: linearised backward Euler by CG with a cached LU "
                    "preconditioner (stable at any step, converged statics, numerically "
                    "damped); explicit: the paper's; midsurface: the couples' midpoints as "
                    "a discrete shell (bending, twist and stretch forces) by velocity "
                    "Verlet in substeps from a frequency bound that holds, the faces at "
                    "-+ thickness / 2 along its normal")
    substeps: int | None = Field(
        None, ge=1, le=100_000,
        description="substeps per step [1]; unset = automatic from the lattice's highest "
                    "frequency (a power iteration, capped by the stiffness bound)")
    max_substeps: int = Field(
        2000, ge=1, le=100_000, description="most automatic substeps per step [1]")
    step_fraction: float = Field(
        0.9, gt=0.0, le=1.0,
        description="symplectic: the automatic substep h keeps h omega_max under 2 times "
                    "this [1], range (0, 1]; 2 / omega_max is the stability limit, and a "
                    "smaller fraction follows a fast flap more closely")
    tolerance: float = Field(
        1e-6, gt=0.0, lt=1.0,
        description="implicit: relative residual at which CG stops [1], range (0, 1)")
    max_iterations: int = Field(
        200, ge=1, le=100_000,
        description="implicit: most CG iterations per step [1]")
    refactor_after: int = Field(
        10, ge=1, le=100_000,
        description="implicit: rebuild the LU preconditioner when CG needed more "
                    "iterations than this [1]")

    @property
    def traits(self) -> SchemeTraits:
        """What this scheme asks of a config (:data:`SCHEMES`)."""
        return SCHEMES[self.scheme]


#: The strongest mean wind a config may give [m/s]: Beaufort 12 (a hurricane) starts at
#: 32.7 m/s; past it no sheet stays whole in the open, and no fire spreads over one.
MAX_WIND = 33.0
#: The strongest gravity a config may give [m/s^2]: Jupiter's surface gravity is 24.8, the
#: strongest of the solar system's planets; burnsim's scenes are under Earth's 9.81.
MAX_GRAVITY = 30.0


def _bounded(vector: tuple[float, float, float], limit: float, what: str):
    size = math.sqrt(sum(c * c for c in vector))
    if not size <= limit:
        raise ValueError(f"{what} of magnitude {size:.4g}: must be at most {limit:g}")
    return vector


class Wind(Strict):
    """A uniform wind, optionally gusting, acting on the sheet as an outer force."""

    @field_validator("velocity")
    @classmethod
    def _physical_wind(cls, velocity):
        return _bounded(velocity, MAX_WIND, "a wind [m/s]")

    velocity: Vector3 = Field((0.0, 0.0, 0.0), strict=False,
                              description=f"mean wind velocity [m/s], at most {MAX_WIND:g} "
                                          "m/s in magnitude")
    gust_amplitude: float = Field(
        0.0, ge=0.0, le=10.0, description="relative amplitude of the gusts [1], range [0, 10]")
    gust_period: float = Field(2.0, gt=0.0, le=1e4, description="period of the gusts [s]")
    air_density: float = Field(
        1.204, ge=0.0, le=100.0,
        description="density of the air rho [kg/m^3], range [0, 100]: 1.204, dry air at 20 C "
                    "and 101.325 kPa (ISO 2533's standard atmosphere)")
    drag_coefficient: float = Field(
        1.17, ge=0.0, le=3.0,
        description="pressure drag coefficient C_d of the sheet across the flow [1], range "
                    "[0, 3]: 1.17, a square flat plate normal to the flow (Hoerner, "
                    "Fluid-Dynamic Drag, 1965, ch. 3); F = rho C_d A ((w - v).n) |(w - v).n| n / 2 "
                    "on the sheet's area A, once")


Edge = Literal["top", "bottom", "left", "right", "corners"]


class Friction(Strict):
    """Coulomb friction of the ground plane on the sheet, static and kinetic
    (:mod:`burnsim.shell.ground`): a sheet on the table holds unless it is pulled along the
    table harder than ``static`` times its weight, and slides against ``kinetic`` times it."""

    static: float = Field(
        0.4, ge=0.0, le=2.0,
        description="static friction coefficient mu_s [1], range [0, 2]: 0.4, within the "
                    "0.28-0.49 measured for objects on paper over a wooden plank (The Physics "
                    "Factbook, 'Coefficients of Friction for Paper', 2005) and the 0.3-0.5 "
                    "given for paper on wood")
    kinetic: float = Field(
        0.3, ge=0.0, le=2.0,
        description="kinetic friction coefficient mu_k [1], range [0, 2], at most static: "
                    "0.3, chosen a quarter below the static one, as sliding paper measures "
                    "below its static friction (TAPPI T 549 measures both)")

    @model_validator(mode="after")
    def _kinetic_at_most_static(self):
        if self.kinetic > self.static:
            raise ValueError(f"friction.kinetic = {self.kinetic:g} exceeds friction.static = "
                             f"{self.static:g}: a sliding sheet never holds harder than a "
                             "resting one; give kinetic <= static")
        return self


class Environment(Strict):
    """Gravity, the ground, and what holds the sheet."""

    gravity: Vector3 = Field((0.0, 0.0, -9.81), strict=False,
                             description=f"gravity [m/s^2], at most {MAX_GRAVITY:g} m/s^2 in "
                                         "magnitude")

    @field_validator("gravity")
    @classmethod
    def _physical_gravity(cls, gravity):
        return _bounded(gravity, MAX_GRAVITY, "a gravity [m/s^2]")

    ground: float | None = Field(
        None, ge=-1e4, le=1e4,
        description="height z of a ground plane the sheet rests on [m]; none if unset")
    friction: Friction | None = Field(
        None, description="the ground's Coulomb friction on the sheet; none if unset (needs "
                          "a ground)")
    quench_distance: float = Field(
        0.005, gt=0.0, le=1.0,
        description="a face of the sheet that faces the ground from closer than this burns no "
                    "flame [m], range (0, 1]: the ground keeps the air from it, so a sheet lying "
                    "on a table burns on its top and a flap lifted off it on both faces; "
                    "chosen: twice the quenching distance of hydrocarbon flames in air "
                    "(2-2.5 mm, Turns, An Introduction to Combustion, ch. 8), as the table "
                    "also cools the face")
    pinned_edges: list[Edge] = Field(
        default_factory=list,
        description="lattice edges held in place: top (y = side), bottom (y = 0), left, right, "
                    "or corners (the four corner couples)")
    wind: Wind | None = Field(None, description="wind; none if unset")


class Particles(Strict):
    """Fire particles emitted by the burning cells (paper §4.2(1))."""

    capacity: int = Field(
        10_000, ge=1, le=1_000_000, description="pool size [1], range [1, 1e6]")
    emission_rate: float = Field(
        2.0, gt=0.0, le=1e4,
        description="particles per burning cell per second [1/s], for a cell at N = 128; a "
                    "cell of another size emits in proportion to its area")
    lifetime: float = Field(1.5, gt=0.0, le=100.0, description="longest life [s]")
    temperature: float = Field(1400.0, gt=0.0, le=1e5, description="temperature at birth [K]")
    ambient: float = Field(293.0, gt=0.0, le=1e4, description="air temperature [K]")
    cooling: float = Field(1.5, ge=0.0, le=1e3, description="Newton cooling rate [1/s]")
    death_temperature: float = Field(
        500.0, ge=0.0, le=1e5, description="a particle dies below this temperature [K]")
    buoyancy: float = Field(
        4.0, ge=0.0, le=1e4,
        description="upward acceleration per relative excess temperature [m/s^2]")
    drag: float = Field(2.0, ge=0.0, le=1e4, description="drag toward the wind [1/s]")
    initial_speed: float = Field(
        0.1, ge=0.0, le=100.0, description="speed along the cell normal at birth [m/s]")
    jitter: float = Field(
        0.05, ge=0.0, le=100.0, description="standard deviation of the birth velocity [m/s]")
    radius: float = Field(0.003, gt=0.0, le=1.0, description="drawn radius [m]")
    heat: Literal["exact", "binned"] = Field(
        "exact", description="eq. (2): exact sum, or exact near each vertex and cube "
                             "aggregates of bin_size far from it (within 1%)")
    bin_size: float | None = Field(
        None, gt=0.0, le=1.0, description="cube side for heat = binned [m]; unset = 0.03")


class Recording(Strict):
    """What a run writes to its recording."""

    frame_rate: float = Field(
        15.0, gt=0.0, le=1000.0,
        description="recorded frames per simulated second [1/s], range (0, 1000]: 15, every "
                    "other step at dt = 1/30 s, plays smoothly and halves the file of 30",
    )
    cells: bool = Field(True, description="log the cell grid (state, ignition time)")
    mesh: bool = Field(True, description="log the sheet mesh")
    mesh_cells: int = Field(
        64, ge=1, le=4096,
        description="most display cells per side of the recorded mesh [1], range [1, 4096]",
    )
    mesh_per_lattice_cell: int = Field(
        3, ge=1, le=64,
        description="display cells per lattice cell side of a deforming sheet [1], range "
                    "[1, 64]: the trilinear FFD is bilinear within a lattice cell, so 3 show "
                    "its bend to within h^2 kappa / 18 (0.2 mm at paper's tightest curl) and "
                    "blocks of 3 x 3 cells at N = 128; more only grow the file (positions are "
                    "logged every frame)",
    )
    metrics: bool = Field(True, description="log the scalar metrics")
    glow_temperature: float = Field(
        798.0, gt=0.0, le=1e5,
        description="[K] fire particles hotter than this are drawn as flame, on a ramp from "
                    "deep red here to yellow-white at birth, larger the hotter: 798 K is the "
                    "Draper point, where a hot body starts to glow visibly, so what is drawn "
                    "as flame is the gas that glows; cooler particles still heat the sheet "
                    "(eq. 2)")
    flames: Literal["surface", "particles", "both"] = Field(
        "surface",
        description="how the flames are drawn: surface (/fire/flames: a tapered tongue of "
                    "flame over the burning sheet, as tall as the glowing gas above it, "
                    "yellow-white at its base to deep red at its tip), particles "
                    "(/fire/particles: the glowing gas particles themselves), or both")
    smoke: bool = Field(
        False, description="also draw the particles cooler than glow_temperature, as small "
                           "light grey smoke (they rise above the flame and still heat the "
                           "sheet); false: only the glowing flame is drawn")
