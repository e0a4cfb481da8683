"""Sheets in physical units: the lattice a material gives, and the controlled cases that
compare each scene's sheet with the real material it is named after."""

import math

import numpy as np
import pytest

from burnsim.bench.materials import (
    REAL_BENDING_LENGTH,
    SETTLE_RATE,
    clamped_droop,
    held_sheet,
    lattice_stretch_stiffness,
    material_rows,
    peirce_bending_length,
    swing_rows,
)
from burnsim.config.files import ConfigError, load_experiment
from burnsim.config.shell_material import lattice_values
from burnsim.shell.lattice import bending_stiffness

#: The scenes whose lattice is derived from a material in physical units.
MATERIAL_SCENES = ["paper", "cloth", "silk", "hard-paper"]


@pytest.mark.parametrize("name", ["paper", "melek-vs-ours", "cloth", "curtain", "silk",
                                  "hard-paper"])
def test_the_lattice_has_the_material_s_stiffness_and_weight(name):
    config = load_experiment(name)
    lattice, material = config.lattice, config.lattice.material
    assert bending_stiffness(lattice.Kstructure, lattice.Kshear, lattice.Kflex,
                             lattice.thickness) == pytest.approx(material.bending_stiffness)
    # every spring stretched by a uniform strain: the faces' and the between springs' between them
    # (a sheet's border has half the springs of its inside: the lattice comes within 5%,
    # paper's faces, which carry all of its stretch, 4.2% short, and half as far at twice the
    # lattice, below)
    assert lattice_stretch_stiffness(config) == pytest.approx(material.stretch_stiffness,
                                                              rel=0.05)
    assert lattice.mass == pytest.approx(material.areal_density * config.sheet.side**2)
    assert lattice.Cdamping == pytest.approx(material.damping_rate * lattice.mass)
    ratio = np.array(material.spring_ratio)
    springs = np.array([lattice.Kstructure, lattice.Kshear, lattice.Kflex])
    assert springs / springs[0] == pytest.approx(ratio / ratio[0])


@pytest.mark.parametrize("name", ["cloth", "paper"])
def test_a_finer_lattice_or_a_smaller_sheet_is_the_same_material(name):
    base = load_experiment(name)
    twice = 2 * base.lattice.nx
    finer = load_experiment(name, [f"lattice.nx={twice}", f"lattice.ny={twice}",
                                   "integrator.max_substeps=100000"])
    smaller = load_experiment(name, ["sheet.side=0.1", "ignition.points.0.x=0.05",
                                     "ignition.points.0.y=0.05",
                                     "integrator.max_substeps=100000"])
    for other in (finer, smaller):
        # the between springs tilt by t / h, so a finer lattice's carry a little
        # less of the stretch, its faces a little more: under 4e-3 here (cloth's 0.32 mm
        # faces on the smaller sheet's 3.1 mm spacing)
        assert other.lattice.thickness == pytest.approx(base.lattice.thickness, rel=5e-3)
        assert other.lattice.Kstructure == pytest.approx(base.lattice.Kstructure, rel=5e-3)
        # and the sheet stretches as the material does on either (its border aside)
        assert lattice_stretch_stiffness(other) == pytest.approx(
            base.lattice.material.stretch_stiffness, rel=0.05)
    # the border's share falls with the spacing: the error at twice the lattice is half
    target = base.lattice.material.stretch_stiffness
    coarse = abs(lattice_stretch_stiffness(base) - target)
    assert 0 < abs(lattice_stretch_stiffness(finer) - target) < 0.6 * coarse
    assert smaller.lattice.mass == pytest.approx(base.lattice.mass / 9)


def test_paper_s_faces_are_the_sandwich_of_its_own_stretch_and_bending():
    """Paper's between springs carry 0.3% of its stretch, so its faces carry the rest, S / 2
    each, and stand ``t = 2 sqrt(B / S)`` apart (``B = S t^2 / 4``, the sandwich of two faces
    at -+ t / 2): 52 um for newsprint's S and B, where a softer lattice stood 2.1 mm apart."""
    paper = load_experiment("paper")
    lattice, material = paper.lattice, paper.lattice.material
    sandwich = 2.0 * math.sqrt(material.bending_stiffness / material.stretch_stiffness)
    assert lattice.thickness == pytest.approx(sandwich, rel=0.01)
    assert lattice.thickness < 0.1 * paper.sheet.side / lattice.nx


def test_a_lattice_stretch_apart_from_its_material_s_is_refused():
    with pytest.raises(ConfigError) as refused:
        load_experiment("silk", ["lattice.stretch_stiffness=100"])
    assert "lattice.stretch_stiffness" in str(refused.value)


def test_between_springs_that_would_carry_all_of_the_stretch_are_refused():
    with pytest.raises(ConfigError) as refused:
        load_experiment("silk", ["lattice.Kbetween=61"])  # silk's S / 2 is 60 N/m
    assert "lattice.Kbetween = 61 N/m" in str(refused.value)
    assert "give lattice.Kbetween < 60" in str(refused.value)


def test_a_lattice_value_beside_the_material_that_disagrees_is_refused():
    with pytest.raises(ConfigError) as refused:
        load_experiment("cloth", ["lattice.thickness=0.02"])
    assert "lattice.thickness = 0.02" in str(refused.value)
    assert "lattice.material gives" in str(refused.value)
    cloth = load_experiment("cloth")
    same = lattice_values(cloth.lattice.material.model_dump(), 0.3, 0.3 / cloth.lattice.nx,
                          cloth.lattice.Kbetween)
    assert load_experiment("cloth", [f"lattice.thickness={same['thickness']!r}"])


def test_a_bad_material_value_names_its_field_and_range():
    with pytest.raises(ConfigError) as refused:
        load_experiment("silk", ["lattice.material.bending_stiffness=-1"])
    assert "lattice.material.bending_stiffness" in str(refused.value)


@pytest.fixture(scope="module")
def rows():
    """Every material scene measured (about half a minute): its tests are the slow tier's."""
    return {row["experiment"]: row for row in material_rows(MATERIAL_SCENES)}


@pytest.mark.slow
@pytest.mark.parametrize("name", MATERIAL_SCENES)
def test_peirce_bending_length_is_the_real_material_s(rows, name):
    """ASTM D1388: a strip of twice the real bending length, clamped, droops to Peirce's
    angle; its measured bending length is within 0.6-1.6x of the source's."""
    row = rows[name]
    low, high, _ = REAL_BENDING_LENGTH[name]
    assert 0.6 * low <= row["bending_length"] <= 1.6 * (high if math.isfinite(high) else low)
    assert row["inverted"] == 0  # no couple turned over, clamped, hung or corner-held


@pytest.mark.slow
def test_a_30_cm_cloth_hangs_from_its_clamp_and_card_stands_out(rows):
    assert rows["paper"]["tip_droop_share"] >= 0.6
    assert rows["cloth"]["tip_droop_share"] >= 0.8
    assert rows["silk"]["tip_droop_share"] >= 0.8
    # card (a bending length of ~21 cm) droops, but far less than paper
    assert 0.05 <= rows["hard-paper"]["tip_droop_share"] <= 0.6


@pytest.mark.slow
def test_corner_held_cloth_sags_and_silk_hardly_stretches(rows):
    # held by its corners (clips that let it pivot) the cotton sags 2.8 cm, as on a lattice
    # twice as fine (the next test)
    assert rows["cloth"]["corner_sag"] >= 0.02
    assert rows["silk"]["hung_stretch"] < 0.03


@pytest.mark.slow
def test_the_corner_held_drape_is_converged_at_twice_the_lattice(rows):
    _, finer, inverted, _ = held_sheet("cloth", ["corners"], 6.0, damping_rate=SETTLE_RATE,
                                       lattice_cells=32)
    sag = finer[0, 0, 2] - finer[finer.shape[0] // 2, finer.shape[1] // 2, 2]
    assert sag == pytest.approx(rows["cloth"]["corner_sag"], rel=0.1)
    assert inverted == 0


@pytest.mark.slow
def test_a_board_thicker_than_its_lattice_spacing_bends_as_its_material(rows):
    """The board's lattice thickness (23 mm) is larger than its spacing on 33^2 (13 mm on
    the Peirce strip): the midsurface scheme's bending is the sheet's own B, which the faces'
    distance does not enter, so its Peirce length holds on the finer lattice."""
    config, mid, inverted, _ = held_sheet("hard-paper", ["left"], 6.0,
                                          side=rows["hard-paper"]["strip"],
                                          damping_rate=SETTLE_RATE, lattice_cells=32)
    assert config.lattice.thickness > config.sheet.side / config.lattice.nx
    droop, reach = clamped_droop(mid)
    length = peirce_bending_length(rows["hard-paper"]["strip"], math.atan2(droop, reach))
    assert length == pytest.approx(rows["hard-paper"]["bending_length"], rel=0.02)
    assert inverted == 0


@pytest.mark.slow
@pytest.mark.parametrize("name", ["paper", "cloth", "silk"])
def test_the_scene_s_integrator_swings_the_sheet_as_the_reference_does(name):
    """Against its own scheme at 8 times the substeps. Silk flaps past the vertical by 1 s,
    and that flap is chaotic: references at 4, 8 and 16 times the substeps are 12-19% of
    the side apart there, so for silk the positions are compared at 0.5 s only."""
    scheme = load_experiment(name).integrator.scheme
    (row,) = swing_rows([name], schemes=(scheme,))
    assert row["error_0.5"] < 0.02
    if name != "silk":
        assert row["error_1"] < 0.02
    # no numerical damping on top of the material's
    assert row["energy_lost"] <= 1.02 * row["reference_energy_lost"]
