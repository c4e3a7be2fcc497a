"""Gear pair geometry against hand calculations (paper Table 1: m = 2.5 mm, z = 23 / 81)."""

from __future__ import annotations

import itertools
import math
from dataclasses import replace

import pytest

from exudyn_gearbox.parameters import GearboxParameters, load_parameters
from exudyn_gearbox.physics.gear_geometry import GearPairGeometry, involute

GEAR = load_parameters("default").gear
GEO = GearPairGeometry.from_params(GEAR)


def test_radii_and_pitch_by_hand():
    # a = m (z1 + z2) / 2 = 2.5 * 104 / 2 = 130 mm
    assert GEO.center_distance == pytest.approx(0.130, abs=1e-15)
    assert GEO.pitch_radius_pinion == pytest.approx(28.75e-3)
    assert GEO.pitch_radius_gear == pytest.approx(101.25e-3)
    # r_b = r cos 20 deg: 28.75 * 0.9396926 = 27.0162 mm, 101.25 * 0.9396926 = 95.1439 mm
    assert GEO.base_radius_pinion == pytest.approx(27.0162e-3, abs=1e-7)
    assert GEO.base_radius_gear == pytest.approx(95.1439e-3, abs=1e-7)
    assert GEO.addendum_radius_pinion == pytest.approx(31.25e-3)
    assert GEO.addendum_radius_gear == pytest.approx(103.75e-3)
    assert GEO.root_radius_pinion == pytest.approx(25.625e-3)
    assert GEO.root_radius_gear == pytest.approx(98.125e-3)
    # p_b = pi m cos(alpha) = 7.3803 mm
    assert GEO.base_pitch == pytest.approx(7.3803e-3, abs=1e-7)


def test_contact_ratio_by_hand():
    # eps = [sqrt(31.25^2 - 27.0162^2) + sqrt(103.75^2 - 95.1439^2) - 130 sin 20] / 7.3803
    #     = [15.7064 + 41.3717 - 44.4626] / 7.3803 = 12.6155 / 7.3803 = 1.7094
    ga1 = math.sqrt(31.25**2 - 27.01616**2)
    ga2 = math.sqrt(103.75**2 - 95.14388**2)
    eps_hand = (ga1 + ga2 - 130.0 * math.sin(math.radians(20.0))) / 7.380329
    assert eps_hand == pytest.approx(1.7095, abs=2e-4)
    assert GEO.contact_ratio() == pytest.approx(eps_hand, rel=1e-5)
    assert isinstance(GEO.contact_ratio(), float)


def test_operating_pressure_angle_eq21():
    assert GEO.operating_pressure_angle(0.0) == pytest.approx(GEAR.pressure_angle, abs=1e-15)
    da = 50e-6
    expected = math.acos(0.130 * math.cos(math.radians(20.0)) / (0.130 + da))
    assert GEO.operating_pressure_angle(da) == pytest.approx(expected, rel=1e-14)
    assert GEO.operating_pressure_angle(da) > GEAR.pressure_angle
    # a' sin(alpha') two ways
    ap = 0.130 + da
    assert GEO.line_of_action_length(da) == pytest.approx(
        ap * math.sin(GEO.operating_pressure_angle(da)), rel=1e-12)


def test_contact_ratio_falls_with_centre_distance():
    eps = [GEO.contact_ratio(da) for da in (-1e-4, -5e-5, 0.0, 5e-5, 1e-4)]
    assert all(a > b for a, b in itertools.pairwise(eps))
    # d eps / d(Delta a) = -1 / (p_b sin alpha') (d(a' sin alpha')/da' = 1/sin alpha')
    slope = (GEO.contact_ratio(1e-7) - GEO.contact_ratio(-1e-7)) / 2e-7
    assert slope == pytest.approx(-1.0 / (GEO.base_pitch * math.sin(GEAR.pressure_angle)),
                                  rel=1e-5)


def test_speeds():
    assert GEO.mesh_frequency(30.0) == pytest.approx(690.0)
    assert GEO.output_speed(30.0) == pytest.approx(30.0 * 23.0 / 81.0)
    assert GEO.mesh_frequency(60.0) == pytest.approx(GEO.output_speed(60.0) * 81)   # Eq. 24


def test_half_tooth_angle_and_pitch_point():
    # alpha_2 = pi/(2 z) + inv(alpha); at the pitch point (roll tan alpha) Tian's alpha_1 is
    # alpha_1 = tan(alpha) - alpha_2 = alpha - pi/(2 z): 20 - 90/23 = 16.087 deg for z1 = 23
    a2 = GEO.half_tooth_angle_base("pinion")
    assert a2 == pytest.approx(math.pi / 46 + involute(math.radians(20.0)), rel=1e-14)
    a1 = math.tan(GEAR.pressure_angle) - a2
    assert math.degrees(a1) == pytest.approx(20.0 - 90.0 / 23.0, abs=1e-12)
    assert math.degrees(a1) == pytest.approx(16.087, abs=1e-3)


def test_contact_path_rolls():
    # rho_1 from the gear tip (start) to the pinion tip (end) spans eps mesh periods
    span = GEO.tip_roll("pinion") - GEO.start_roll_pinion(0.0)
    assert span / GEO.angular_pitch_pinion == pytest.approx(GEO.contact_ratio(), rel=1e-12)
    # the gear roll at the start of contact is the gear's tip roll
    assert GEO.gear_roll(GEO.start_roll_pinion(0.0)) == pytest.approx(GEO.tip_roll("gear"))
    # the pitch point (rho_1 = tan alpha) maps to rho_2 = tan alpha
    assert GEO.gear_roll(math.tan(GEAR.pressure_angle)) == pytest.approx(
        math.tan(GEAR.pressure_angle), rel=1e-12)


@pytest.mark.parametrize("changes", [
    {"addendum_coefficient": 0.2},                       # tips hardly overlap: eps < 1
    {"addendum_coefficient": 0.5, "pressure_angle": math.radians(44.0)},
    {"teeth_pinion": 12, "teeth_gear": 200, "module": 1e-3, "bore_radius_pinion": 1e-3,
     "bore_radius_gear": 1e-3},
    {"addendum_coefficient": 3.0, "dedendum_coefficient": 3.2, "teeth_pinion": 40,
     "teeth_gear": 40},
])
def test_contact_ratio_never_raises(changes):
    gear = replace(GEAR, **changes)
    eps = GearPairGeometry.from_params(gear).contact_ratio()
    assert isinstance(eps, float) and math.isfinite(eps) and eps > 0.0


def test_small_contact_ratio_is_reported_not_raised():
    eps = GearPairGeometry.from_params(replace(GEAR, addendum_coefficient=0.2)).contact_ratio()
    assert eps < 1.0


def test_gearbox_parameters_accept_the_paper_pair():
    d = load_parameters("default")
    params = GearboxParameters(gear=d.gear, bearings=(d.bearings[0],) * 4, shafts=d.shafts,
                               operating=d.operating, options=d.options)
    assert GearPairGeometry.from_params(params.gear).contact_ratio() >= 1.0
