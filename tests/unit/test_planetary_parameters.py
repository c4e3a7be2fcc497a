"""The planetary stage's parameter layer (issue 26): the example file, refusals, --set, kinematics, phases."""

from __future__ import annotations

import math
from pathlib import Path

import pytest

import exudyn_gearbox
from exudyn_gearbox.errors import ParameterError
from exudyn_gearbox.parameters.loading import load_run
from exudyn_gearbox.parameters.planetary_kinematics import (
    assembly_refusal,
    member_speeds,
    mesh_phases,
    stage_geometry,
    stage_speeds,
)
from exudyn_gearbox.parameters.train_loading import train_from_toml
from exudyn_gearbox.parameters.train_overrides import override_train, train_document, train_paths

SHIPPED = Path(exudyn_gearbox.__file__).parent / "parameters" / "sets" / "lin_parker_1999.toml"


@pytest.fixture(scope="module")
def lp():
    return load_run("lin_parker_1999").params


def test_the_issue_example_loads_as_written(lp):
    """The shipped file is the issue's example (by name and as a file), read into one stage."""
    assert load_run(str(SHIPPED)).params == lp
    stage = lp.stage("stage")
    assert (stage.sun, stage.ring, stage.carrier, stage.planets) == ("sun", "ring", "carrier", 3)
    assert stage.planet.teeth == 39 and stage.planet.mass == 0.66
    assert stage.planet.module == 2e-3  # from [defaults.gear]
    assert stage.constant_mesh_stiffness == 5e8 and stage.mesh_model == "constant"
    assert [b.model for b in lp.bearings] == ["spring"] * 3
    assert lp.shaft("ring").torsional_support_stiffness == 9.6427e6
    assert lp.shaft("carrier").mass == 5.43 and lp.gear("ring").internal
    # equally spaced when angles_deg is absent
    assert stage.angles == pytest.approx((0.0, 2 * math.pi / 3, 4 * math.pi / 3), abs=1e-15)


def test_geometry_and_the_issue_inertias(lp):
    """The inertias of the issue are Lin & Parker's J / r^2 times r_b^2 (carrier: R_c^2), with
    r_b = m z cos(alpha) / 2 and R_c = m (z_s + z_p) / 2 (their Table 1: 0.39, 3.0, 0.61, 6.29 kg);
    the file's 5 digits: 5e-5."""
    geo = stage_geometry(lp, lp.stage("stage"))
    c = math.cos(math.radians(24.6))
    assert geo.sun_base_radius == pytest.approx(1e-3 * 30 * c, rel=1e-14)
    assert geo.centre_radius == pytest.approx(0.069, rel=1e-14)
    for inertia, j_r2, r in ((lp.gear("sun").inertia, 0.39, 0.030 * c), (lp.gear("ring").inertia, 3.0, 0.108 * c),
                             (lp.stage("stage").planet.inertia, 0.61, 0.039 * c),
                             (lp.shaft("carrier").inertia, 6.29, 0.069)):
        assert inertia == pytest.approx(j_r2 * r * r, rel=5e-5)


def test_speeds_by_willis(lp):
    """Ring fixed, sun input: f_c = f_s z_s / (z_s + z_r), planet f_c - (z_s / z_p)(f_s - f_c)."""
    speeds = stage_speeds(lp, lp.stage("stage"))
    f_c = 10.0 * 30 / 138
    assert speeds["carrier"] == pytest.approx(f_c, rel=1e-14) and speeds["ring"] == 0.0
    assert speeds["planet"] == pytest.approx(f_c - 30 / 39 * (10.0 - f_c), rel=1e-14)
    # carrier held (a star gear): the ring turns back at -z_s / z_r of the sun
    assert member_speeds(30, 108, "sun", 10.0, "carrier")["ring"] == pytest.approx(-10.0 * 30 / 108, rel=1e-14)
    # sun held, carrier input: the ring runs faster, f_r = f_c (1 + z_s / z_r)
    assert member_speeds(30, 108, "carrier", 2.0, "sun")["ring"] == pytest.approx(2.0 * (1 + 30 / 108), rel=1e-14)


def test_mesh_phases_follow_parker_and_lin():
    """Parker & Lin (2004): gamma_sn = z_s psi_n / 2 pi, gamma_rn = -z_r psi_n / 2 pi (mod 1);
    equal where the planets assemble; in phase for equally spaced planets with z_s / N an
    integer; sequentially phased by 1/N otherwise (here z_s / N = 10 + 2/3: gamma = 2/3, 1/3)."""
    angles = tuple(2 * math.pi * n / 3 for n in range(3))
    gs, gr = mesh_phases(30, 108, angles)
    assert gs == pytest.approx((0.0, 0.0, 0.0), abs=1e-12) and gr == pytest.approx((0.0, 0.0, 0.0), abs=1e-12)
    gs, gr = mesh_phases(32, 112, angles)  # (32 + 112) / 3 = 48 assembles; 32 / 3 = 10.667
    assert gs == pytest.approx((0.0, 2 / 3, 1 / 3), abs=1e-12)
    assert gr == pytest.approx(gs, abs=1e-12)
    # general angles that assemble: multiples of 360 / (z_s + z_r) deg
    angles = tuple(math.radians(360.0 * k / 138) for k in (0, 46, 93))
    assert assembly_refusal(30, 108, angles, False) == ""
    gs, gr = mesh_phases(30, 108, angles)
    assert [(a - b + 0.5) % 1 - 0.5 for a, b in zip(gs, gr)] == pytest.approx([0, 0, 0], abs=1e-9)
    assert gs[1] == pytest.approx((30 * 46 / 138) % 1, abs=1e-12)
    assert "planet 3" in assembly_refusal(30, 108, angles[:2] + (math.radians(241.0),), False)


REFUSALS = [
    ({"planetary.stage.planet.teeth": 40}, "planetary.stage: ring teeth 108 != sun 30 + 2 x planet 40 = 110"),
    ({"planetary.stage.planets": 4}, "(z_s + z_r) / N = (30 + 108) / 4 = 34.5 is not an integer"),
    ({"planetary.stage.angles_deg": [0.0, 100.0, 240.0]}, "planet 2 at 100 deg cannot be assembled"),
    ({"planetary.stage.ring": "hub"}, "planetary.stage.ring = 'hub': no such shaft of the train"),
    ({"planetary.stage.carrier": "sun"}, "planetary.stage: sun, ring and carrier must be three different shafts"),
    ({"gears.sun.internal": True}, "gears.sun.internal = true: the sun of planetary.stage is an external gear"),
    ({"gears.ring.internal": False}, "gears.ring: the ring of planetary.stage needs internal = true"),
    ({"planetary.stage.planets": 6}, "planets 1 and 2 overlap: their centres are 69 mm apart"),
    ({"shafts.ring.torsional_support_stiffness": 0.0}, "shafts.ring: the member of planetary.stage that is neither"),
    ({"planetary.stage.mesh_model": "potential"}, "planetary.stage.mesh_model = 'potential': must be one of "
                                                 "'constant', 'pem'"),
    ({"planetary.stage.planet_bearing.model": "hertz"}, "planetary.stage.planet_bearing.stiffness: a key of model = "
                                                       "'spring'"),
    ({"planetary.stage.planet_bearing.model": "ball"}, "planetary.stage.planet_bearing.model = 'ball': must be "
                                                      "'spring'"),
    ({"planetary.stage.planet.module": 2.5e-3}, "planetary.stage: sun, ring and planets differ in module"),
    ({"bearings.1.stiffness": -1.0}, "bearings.1.stiffness = -1.0: must be a finite number > 0"),
]


@pytest.mark.parametrize("overrides, message", REFUSALS, ids=[next(iter(o)) + "=" + repr(next(iter(o.values())))
                                                              for o, _ in REFUSALS])
def test_refusals_one_line(lp, overrides, message):
    with pytest.raises(ParameterError) as err:
        override_train(lp, overrides)
    text = str(err.value)
    assert message in text and "\n" not in text


def test_internal_gear_outside_a_ring_and_a_planetary_default_not_built():
    raw = train_document(load_run("lin_parker_1999").params)
    raw["defaults"] = {"mesh": {"te_amplitude": 1e-6}}
    with pytest.raises(ParameterError, match=r"defaults.mesh.te_amplitude: not built for the meshes of planetary"):
        train_from_toml(raw, "x")
    two = train_document(load_run("two_stage").params)
    two["gears"][1]["internal"] = True
    with pytest.raises(ParameterError, match="is internal: internal meshes are not built yet"):
        train_from_toml(two, "x")


def test_overrides_by_name_and_the_document_round_trip(lp):
    assert "planetary.stage.planet.teeth" in train_paths(lp)
    assert "planetary.stage.planet_bearing.stiffness" in train_paths(lp)
    changed = override_train(lp, {"planetary.stage.planet.mass": 0.7, "bearings.2.stiffness": 2e8,
                                  "planetary.stage.angles_deg": [0.0, 120.0, 240.0]})
    assert changed.stage("stage").planet.mass == 0.7 and changed.bearing("2").stiffness == 2e8
    assert changed.stage("stage").angles == pytest.approx(lp.stage("stage").angles, abs=1e-15)
    assert train_from_toml(train_document(lp), "doc") == lp
    with pytest.raises(ParameterError, match="did you mean 'planetary.stage.planet.teeth'"):
        override_train(lp, {"planetary.stage.planet.teth": 3})
    with pytest.raises(ParameterError, match="a model = 'spring' bearing has the keys"):
        override_train(lp, {"bearings.1.radial_clearance": 1e-5})


def test_spring_bearing_and_shaft_support_refused_in_a_parallel_train():
    from exudyn_gearbox.model.system import build_system

    two = load_run("two_stage").params
    with pytest.raises(ParameterError, match="shafts.middle.mass: a shaft's own mass and torsional support"):
        override_train(two, {"shafts.middle.mass": 1.0})
    raw = train_document(two)
    raw["bearings"][2] = {"shaft": raw["bearings"][2]["shaft"], "model": "spring", "stiffness": 1e8, "damping": 0.0}
    with pytest.raises(ParameterError, match="bearings.3.model = 'spring': built for the members of planetary"):
        build_system(train_from_toml(raw, "x"))
