"""The whole experiment config: its sections, how long it runs, and the checks across them.

A config that validates here is one the simulation can run: the front crosses few enough
cells per step, the lattice's integrator is stable at ``dt`` (or takes enough substeps), and
the sections agree with one another.
"""

from __future__ import annotations

import json
import math
from typing import Any

from pydantic import Field, ValidationError, model_validator

from burnsim.config import shell_material
from burnsim.config.schema import (
    SCHEMES,
    Environment,
    Ignition,
    Integrator,
    Lattice,
    Particles,
    Recording,
    Sheet,
    ShellMaterial,
    Spread,
    Strict,
)

#: Most cells the front may cross in one step: a step marches the front over the sheet's shape
#: and slopes at its start, which a front that crosses more runs past.
MAX_CELLS_PER_STEP = 8.0
#: Most steps a run may take, given as ``steps`` or as ``duration / dt``: the run loop's
#: per-step bookkeeping (the metric history, the frame schedule) grows with it.
MAX_STEPS = 10_000_000


def stable_step_bound(config: Experiment) -> float:
    """Largest explicit step [s] for the lattice: ``0.9 * 2 / sqrt(2 sum(k) / m)``.

    Uses the stiffest node (sum of its springs' stiffness: 4 structural, 4 shear,
    4 flexion, and 5 between the faces) and the lightest vertex mass
    (the residual mass of a burnt area), so the bound holds for the whole run.
    Explicit damping adds ``dt < 2 m / c`` for the explicit scheme.
    """
    lattice = config.lattice
    vertices = 2 * (lattice.nx + 1) * (lattice.ny + 1)
    mass = lattice.mass / vertices * lattice.residual_mass * 0.25
    k_sum = (4 * (lattice.Kstructure + lattice.Kshear + lattice.Kflex)
             + 5 * lattice.between_stiffness)
    bound = 0.9 * 2.0 / math.sqrt(2.0 * k_sum / mass)
    damping = lattice.Cdamping / vertices
    if config.integrator.traits.step_bounded and damping > 0:
        bound = min(bound, 0.9 * 2.0 * mass / damping)
    return bound


def _positive_number(value: Any) -> bool:
    """Whether a raw config value is a number above 0 (a bool is not one)."""
    return not isinstance(value, bool) and isinstance(value, (int, float)) and value > 0


class Experiment(Strict):
    """One named experiment: a scene, how long to run it, and what to record."""

    name: str = Field(
        ..., pattern=r"^[a-z0-9][a-z0-9_-]*$", max_length=64,
        description="experiment name: lower-case letters, digits, '-' and '_'",
    )
    description: str = Field("", max_length=2000, description="what the experiment shows")
    seed: int = Field(0, ge=0, le=2**32 - 1, description="random seed [1], range [0, 2^32)")
    duration: float | None = Field(
        None, gt=0.0, le=86400.0,
        description="simulated time [s], range (0, 86400]; give this or steps",
    )
    steps: int | None = Field(
        None, ge=1, le=MAX_STEPS, description="number of steps [1], at most 10,000,000; give "
        "this or duration",
    )
    dt: float = Field(1.0 / 30.0, gt=0.0, le=1.0, description="time step [s], range (0, 1]")
    sheet: Sheet
    ignition: Ignition
    spread: Spread = Field(default_factory=Spread)
    lattice: Lattice | None = Field(None, description="deforming lattice; a flat sheet if unset")
    particles: Particles | None = Field(None, description="fire particles; none if unset")
    integrator: Integrator = Field(default_factory=Integrator)
    environment: Environment = Field(default_factory=Environment)
    recording: Recording = Field(default_factory=Recording)

    @model_validator(mode="before")
    @classmethod
    def _lattice_of_material(cls, data: Any) -> Any:
        """Fill the lattice fields a ``[lattice.material]`` gives (mass, springs, thickness,
        damping); a value given beside the material must be the one it gives."""
        if not isinstance(data, dict):
            return data
        lattice = data.get("lattice")
        if not isinstance(lattice, dict):
            return data
        if not isinstance(lattice.get("material"), dict):
            return data
        sheet = data.get("sheet")
        side = sheet.get("side", Sheet.model_fields["side"].default) if isinstance(
            sheet, dict) else None
        try:
            material = ShellMaterial.model_validate(lattice["material"])
        except ValidationError:
            return data  # the field errors are reported where they are
        if not _positive_number(side):
            return data  # so is a bad side
        # the between springs' tilt on the finer of the two spacings (every scene's lattice is
        # square)
        counts = {axis: lattice.get(axis, Lattice.model_fields[axis].default)
                  for axis in ("nx", "ny")}
        for axis, n in counts.items():  # the springs derive from the spacing: checked first
            if isinstance(n, bool) or not isinstance(n, int) or n < 1:
                raise ValueError(f"lattice.{axis} = {json.dumps(n, default=str)}: must be a "
                                 "whole number of at least 1 (lattice.material's springs are "
                                 "derived from the lattice's spacing)")
        between = lattice.get("Kbetween")
        if not (between is None or _positive_number(between)):
            return data  # the field errors are reported where they are
        count = max(counts.values())
        derived = shell_material.lattice_values(material.model_dump(), side, side / count,
                                                  between)
        wrong = shell_material.conflicts(lattice, derived)
        if wrong:
            raise ValueError(
                f"{', '.join(wrong)}: lattice.material gives "
                + ", ".join(f"{name} = {derived[name]:.6g}" for name in
                            shell_material.DERIVED)
                + "; leave these out, or leave out the material")
        return {**data, "lattice": {**lattice, **derived}}

    @model_validator(mode="after")
    def _consistent(self) -> Experiment:
        if (self.duration is None) == (self.steps is None):
            raise ValueError("give exactly one of duration [s] or steps")
        if self.duration is not None and self.dt > self.duration * (1 + 1e-9):
            raise ValueError(
                f"dt = {self.dt} s is longer than duration = {self.duration} s: a run takes "
                f"whole steps, so it would simulate {self.dt} s; give dt <= duration")
        if self.total_steps > MAX_STEPS:
            raise ValueError(
                f"duration / dt = {self.duration} s / {self.dt} s = {self.total_steps:.3g} "
                f"steps, more than the {MAX_STEPS:,} a run may take; use a larger dt or a "
                "shorter duration")
        side = self.sheet.side
        for kind, items in (("points", self.ignition.points), ("lines", self.ignition.lines)):
            for k, item in enumerate(items):
                coords = [(item.x, item.y)] if kind == "points" else [item.start, item.end]
                for x, y in coords:
                    if x > side or y > side:
                        raise ValueError(
                            f"ignition.{kind}.{k} = ({x}, {y}) lies outside the sheet: "
                            f"coordinates must be in [0, {side}] m"
                        )
        cells_per_step = self.sheet.material.V0 * self.sheet.cells / 128.0 * self.dt
        if cells_per_step > MAX_CELLS_PER_STEP:
            dt_max = MAX_CELLS_PER_STEP * 128.0 / (self.sheet.material.V0 * self.sheet.cells)
            raise ValueError(
                f"dt = {self.dt} s lets the front cross {cells_per_step:.1f} cells per step; "
                f"at most {MAX_CELLS_PER_STEP:g} allowed: dt <= {dt_max:.4g} s for this V0 and N"
            )
        if self.environment.friction is not None and self.environment.ground is None:
            raise ValueError("environment.friction is the ground's: give environment.ground "
                             "too, or leave friction unset")
        if self.lattice is not None:
            self._check_lattice(self.lattice)
        return self

    def _ignitions(self) -> list[tuple[str, float]]:
        """Every ignition source as (dotted field, start time [s])."""
        return [(f"ignition.{kind}.{k}", item.time)
                for kind in ("points", "lines", "masks")
                for k, item in enumerate(getattr(self.ignition, kind))]

    @property
    def end_time(self) -> float:
        """Simulated time at the end of the run [s]: ``total_steps * dt``."""
        return self.total_steps * self.dt

    @property
    def notes(self) -> list[str]:
        """What a run of this config does that its file may not make plain (printed by
        ``run`` and ``validate``, never an error): a duration rounded up to whole steps,
        an ignition that starts after the end, or a run in which nothing burns."""
        found = []
        if self.duration is not None and self.end_time > self.duration * (1 + 1e-9):
            found.append(f"duration = {self.duration:.6g} s is not a whole number of steps of "
                         f"dt = {self.dt:.6g} s: the run takes {self.total_steps} steps, "
                         f"{self.end_time:.6g} s")
        sources = self._ignitions()
        late = [(field, start) for field, start in sources if start > self.end_time]
        if late and len(late) == len(sources):
            found.append(f"every ignition starts after the run ends at {self.end_time:.6g} "
                         "s: nothing burns (as in a controlled case without fire)")
        else:
            found += [f"{field}.time = {start:.6g} s is after the run ends at "
                      f"{self.end_time:.6g} s: it burns nothing" for field, start in late]
        return found

    def _check_lattice(self, lattice: Lattice) -> None:
        cells = self.sheet.cells
        if lattice.heat_source == "particles" and self.particles is None:
            raise ValueError(
                "lattice.heat_source = particles needs a [particles] section (the flames "
                "that heat the lattice); add one, or set lattice.heat_source = "
                "\"flame_points\" for fixed points above the burning cells")
        ground = self.environment.ground
        if ground is not None and ground > -0.5 * lattice.thickness + 1e-12:
            raise ValueError(
                f"environment.ground = {ground} m lies above the sheet's bottom face "
                f"(z = {-0.5 * lattice.thickness:g} m): the table must be below the sheet, "
                "ground <= -lattice.thickness / 2")
        if lattice.nx > cells or lattice.ny > cells:
            raise ValueError(
                f"lattice.nx = {lattice.nx}, lattice.ny = {lattice.ny}: the lattice may not be "
                f"finer than the cells (at most sheet.cells = {cells} per side)")
        if lattice.basis == "bernstein" and max(lattice.nx, lattice.ny) > 32:
            raise ValueError("lattice.basis = bernstein: degree above 32 is not supported "
                             "(its weights underflow); use nx, ny <= 32 or trilinear")
        bound = stable_step_bound(self)
        scheme, traits = self.integrator.scheme, self.integrator.traits
        if traits.step_bounded and self.dt > bound:
            raise ValueError(
                f"integrator.scheme = explicit is unstable at dt = {self.dt} s for these springs "
                f"and masses (bound {bound:.3g} s); use symplectic or implicit, or a smaller dt")
        substeps = self.integrator.substeps
        if traits.spring_substeps and substeps is not None and substeps * bound < self.dt:
            needed = math.ceil(self.dt / bound)
            raise ValueError(
                f"integrator.substeps = {substeps} is too few for these springs and masses: "
                f"symplectic Euler needs at least {needed} at dt = {self.dt:.4g} s (its stable "
                f"step is {bound:.3g} s); leave it unset for automatic substeps")
        if traits.spring_substeps and substeps is None:
            needed = math.ceil(self.dt / bound)
            if needed > self.integrator.max_substeps:
                raise ValueError(
                    f"integrator: these springs need {needed} symplectic substeps per step, "
                    f"more than integrator.max_substeps = {self.integrator.max_substeps}; "
                    "raise integrator.max_substeps, use scheme = implicit, or a smaller dt")
        if lattice.self_contact is not None and not traits.self_contact:
            holding = " or ".join(f'"{name}"' for name, held in SCHEMES.items()
                                  if held.self_contact)
            raise ValueError(
                f"lattice.self_contact acts in the substeps of integrator.scheme = {holding}, "
                f"not {scheme}; use one of them, or leave self_contact unset")
        if lattice.contact_restitution > 0.0 and lattice.self_contact is None:
            raise ValueError(
                f"lattice.contact_restitution = {lattice.contact_restitution:g} needs "
                "lattice.self_contact (the distance the sheet keeps from itself); set it, or "
                "leave contact_restitution unset")
        if self.environment.friction is not None and not traits.ground_friction:
            holding = " or ".join(f'"{name}"' for name, held in SCHEMES.items()
                                  if held.ground_friction)
            raise ValueError(
                f"environment.friction acts in the substeps of integrator.scheme = {holding}, "
                f"not {scheme}; use one of them, or leave friction unset")
        if lattice.stretch_limit is not None and not traits.limits_stretch:
            holding = " or ".join(f'"{name}"' for name, held in SCHEMES.items()
                                  if held.limits_stretch)
            raise ValueError(
                f"lattice.stretch_limit is Provot's projection after the update of "
                f"integrator.scheme = {holding}, not {scheme} (whose stretch is the "
                f"material's own stiffness); use one of them, or leave stretch_limit unset")

    @property
    def total_steps(self) -> int:
        """Steps the run takes: `steps`, or `duration / dt` rounded up.

        A quotient within a relative 1e-9 of a whole number counts as that number, so
        a `dt` written to 13 digits (0.0333333333333) gives 1,200 steps for 40 s, not 1,201.
        """
        if self.steps is not None:
            return self.steps
        ratio = self.duration / self.dt
        nearest = round(ratio)
        if abs(ratio - nearest) <= 1e-9 * max(1.0, ratio):
            return max(1, nearest)
        return max(1, math.ceil(ratio))
