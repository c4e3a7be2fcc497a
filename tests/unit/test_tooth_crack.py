"""Cracked tooth (issue 13, docs/faults.md "Cracked tooth"): the reduced section by hand, zero
depth equal to the healthy tooth, refused inputs, the pair that holds the cracked tooth, the
kernel against the plain-numpy reference (rigid and beam shafts), and the healthy model to the
bit with a crack of depth 0."""

from __future__ import annotations

import math

import numpy as np
import pytest

from exudyn_gearbox.backends import numpy_backend
from exudyn_gearbox.errors import ParameterError
from exudyn_gearbox.model.equations import acceleration, acceleration_reference, auxiliary_outputs
from exudyn_gearbox.model.linearization import static_equilibrium
from exudyn_gearbox.model.system import build_system
from exudyn_gearbox.parameters import load_parameters, load_run, override_parameters
from exudyn_gearbox.parameters.core import ToothCrack
from exudyn_gearbox.physics import tooth_crack as tc
from exudyn_gearbox.physics.gear_geometry import GearPairGeometry
from exudyn_gearbox.physics.mesh_stiffness import gauss_components, tooth_compliances
from exudyn_gearbox.physics.mesh_table_build import build_mesh_stiffness_table, compute_mesh_stiffness_table
from exudyn_gearbox.simulation import with_overrides

BASE = load_parameters("default")
TM = BASE.options.tooth_model


def crack_settings(depth, member="pinion", tooth=3, angle_deg=45.0):
    return {"gear.crack.member": member, "gear.crack.tooth": tooth, "gear.crack.depth": depth,
            "gear.crack.angle_deg": angle_deg}


def q_max(member="pinion", angle_deg=45.0):
    return tc.max_crack_depth(BASE.gear, member, math.radians(angle_deg), TM)


def test_reduced_rectangular_section_by_hand():
    """A section of half thickness h = 2 mm cut to h_q = 0.5 mm on one side is a rectangle of
    height 2.5 mm: I = W t^3 / 12 and A = W t against W (2h)^3 / 12 and 2 h W; sections thinner
    than h_q are untouched (factor exactly 1)."""
    w, h, h_q = 0.026, 2e-3, 0.5e-3
    f_i, f_a, f_j = (float(x) for x in tc.reduced_section_factors(h, h_q, 2.2e-3, w))
    t = 2.5e-3
    assert f_i == pytest.approx((w * (2 * h) ** 3 / 12) / (w * t**3 / 12), rel=1e-15)
    assert f_a == pytest.approx((2 * h * w) / (t * w), rel=1e-15)
    # rectangular polar moment of the torsion term, J ~ t W (t^2 + W^2) / 12
    assert f_j == pytest.approx((2 * h * w * (4 * h * h + w * w)) / (t * w * (t * t + w * w)), rel=1e-14)
    assert tuple(float(x) for x in tc.reduced_section_factors(0.4e-3, h_q, 2.2e-3, w)) == (1.0, 1.0, 1.0)
    # the bulge above the root point (h_x > h_0) loses the crack's normal depth h_0 - h_q
    assert float(tc.cracked_side_height(2.3e-3, h_q, 2.2e-3)) == pytest.approx(2.3e-3 - 1.7e-3, rel=1e-12)


def test_zero_depth_gives_the_healthy_integrals_exactly():
    crack = ToothCrack(member="gear", tooth=0, depth=0.0, angle=math.radians(45))
    healthy = compute_mesh_stiffness_table(BASE.gear, tooth_model=TM, tooth_torsion=True)
    zero = compute_mesh_stiffness_table(BASE.gear, tooth_model=TM, tooth_torsion=True, crack=crack)
    assert np.array_equal(healthy.kernel_data(), zero.kernel_data())
    roll = float(healthy.roll_pinion[120])
    h0 = tc.root_half_thickness(BASE.gear, "pinion", TM)
    assert tooth_compliances(BASE.gear, "pinion", roll, tooth_model=TM, crack_heights=(h0, h0)) == \
        tooth_compliances(BASE.gear, "pinion", roll, tooth_model=TM)


@pytest.mark.parametrize("tooth_model", ["base", "root"])
def test_table_against_direct_integration_and_monotone_in_depth(tooth_model):
    """Gauss-Legendre (64 nodes) against scipy quad with the crack (the reduced section has a
    kink where h_x = h_q, so the tolerance is 1e-7 instead of 1e-12); the compliance grows with
    the depth; bending, shear and axial grow, the fillet term does not change."""
    g = BASE.gear
    geom = GearPairGeometry.from_params(g)
    roll = 0.5 * (geom.start_roll_pinion() + geom.tip_roll("pinion"))
    h0 = tc.root_half_thickness(g, "pinion", tooth_model)
    previous = None
    nu = math.radians(60)
    for fraction in (0.0, 0.3, 0.6, 1.0):
        h_q = h0 - fraction * tc.max_crack_depth(g, "pinion", nu, tooth_model) * math.sin(nu)
        d = tooth_compliances(g, "pinion", roll, tooth_model=tooth_model, crack_heights=(h_q, h0))
        gc = gauss_components(g, geom, "pinion", np.array([roll]), tooth_model, crack_heights=(h_q, h0))[:, 0]
        total_gauss = gc[0] + gc[3] + gc[4] + gc[6]
        total = d["bending"] + d["shear"] + d["axial"] + d["fillet"]
        assert total_gauss == pytest.approx(total, rel=1e-7)
        if previous is not None:
            assert d["bending"] > previous["bending"] and d["shear"] > previous["shear"]
            assert d["fillet"] == previous["fillet"]
        previous = d


def test_single_pair_reduction_at_the_deepest_crack():
    """The pair with the cracked pinion tooth (tip on the centre line, 45 deg) keeps between 40
    and 95 % of its stiffness over the contact (measured 0.56 ... 0.88: bending dominates near
    the tip, the Hertz and gear-tooth compliances do not change), and the table with the crack
    equals the healthy one on the gear rows."""
    crack = ToothCrack(member="pinion", tooth=0, depth=q_max(), angle=math.radians(45))
    healthy = build_mesh_stiffness_table(BASE.gear, tooth_model=TM, tooth_torsion=True)
    cracked = build_mesh_stiffness_table(BASE.gear, tooth_model=TM, tooth_torsion=True, crack=crack)
    np.testing.assert_array_equal(healthy.components_gear, cracked.components_gear)
    for phase in np.linspace(0.0, 0.99, 12):
        ns, k_h = healthy.pairs(phase)
        nc, k_c = cracked.pairs(phase)
        assert np.array_equal(ns, nc)
        assert np.all((k_c / k_h > 0.4) & (k_c / k_h < 0.95))


@pytest.mark.parametrize("settings, message", [
    (crack_settings(1e-3, tooth=23), r"gear.crack.tooth = 23: must be in 0 ... 22 \(the pinion has 23 teeth\)"),
    (crack_settings(1e-3, member="gear", tooth=81), r"gear.crack.tooth = 81: must be in 0 ... 80"),
    (crack_settings(5e-3), r"gear.crack.depth = 0.005 m: must be <= 0.00317"),
    (crack_settings(-1e-4), r"gear.crack.depth = -0.0001: must be a finite number >= 0"),
    (crack_settings(1e-3, angle_deg=0.0), r"gear.crack.angle_deg = 0: must be in \(0, 90\] deg"),
    (crack_settings(1e-3, angle_deg=95.0), r"gear.crack.angle_deg = 95: must be in \(0, 90\] deg"),
    (crack_settings(1e-3, member="wheel"), r"gear.crack.member = 'wheel': must be one of 'pinion', 'gear'"),
])
def test_bad_cracks_are_refused_in_one_line(settings, message):
    with pytest.raises(ParameterError, match=message) as err:
        build_system(override_parameters(BASE, settings))
    assert "\n" not in str(err.value)


def test_constant_mesh_refuses_a_crack():
    with pytest.raises(ParameterError, match=r"takes no \[gear.crack\] table"):
        build_system(override_parameters(BASE, dict(crack_settings(1e-3), **{"gear.mesh_model": "constant",
                                                                         "gear.constant_mesh_stiffness": 4e8})))


def test_only_the_pair_with_the_cracked_tooth_changes():
    """At static equilibrium, over the mesh cycles of one pinion revolution: k_t differs from the
    healthy one exactly in the cycles in which pair number k with k mod 23 = 3 is in contact
    (the pair that enters in cycle k is in contact for the cycles k ... k + 1 at contact ratio
    1.71: cycles 3 and 4 of each revolution, for the part of cycle 4 before it leaves)."""
    healthy = build_system(BASE)
    cracked = build_system(override_parameters(BASE, crack_settings(0.6 * q_max(), tooth=3)))
    t0, q = static_equilibrium(healthy)
    v = np.zeros_like(q)
    f_m = healthy.mesh_frequency
    changed = set()
    for cycle in range(23):
        for frac in (0.1, 0.5, 0.9):
            t = (cycle + frac) / f_m
            k_h = auxiliary_outputs(healthy, t, q, v)["mesh_stiffness"]
            k_c = auxiliary_outputs(cracked, t, q, v)["mesh_stiffness"]
            assert k_c <= k_h
            if k_c < k_h:
                changed.add(cycle)
    assert changed == {3, 4}


@pytest.mark.parametrize("shafts", ["rigid", "beam"])
def test_kernel_against_reference_with_a_crack(shafts):
    """The compiled mesh term with the cracked-tooth table against the plain-numpy reference
    (which numbers the pairs again from docs/model.md), at states around the static
    equilibrium and times over the cracked pair's cycles."""
    base = BASE if shafts == "rigid" else load_parameters("flexible")
    system = build_system(override_parameters(base, crack_settings(0.8 * tc.max_crack_depth(
        base.gear, "gear", math.radians(45), base.options.tooth_model), member="gear", tooth=5)))
    t0, q0 = static_equilibrium(system)
    rng = np.random.default_rng(3)
    for t in (np.arange(4.0, 7.0, 0.25) / system.mesh_frequency):
        q = q0 + rng.normal(0.0, 1e-8, q0.size)
        v = rng.normal(0.0, 1e-4, q0.size)
        a = acceleration(system, t, q, v)
        ref = acceleration_reference(system, t, q, v)
        np.testing.assert_allclose(a, ref, rtol=1e-9, atol=1e-9 * np.max(np.abs(ref)))


def test_crack_of_depth_zero_equals_healthy_bit_for_bit():
    settings = with_overrides(load_run("default"), t_end=0.01).solver
    healthy = numpy_backend.simulate(build_system(BASE), settings)
    system = build_system(override_parameters(BASE, crack_settings(0.0)))
    zero = numpy_backend.simulate(system, settings)
    for name in healthy.channels:
        assert np.array_equal(healthy[name], zero[name]), name
    assert system.force_data.size == build_system(BASE).force_data.size  # no crack block


def test_crack_table_from_toml_round_trip(tmp_path):
    """A ``[gear.crack]`` table in a user's file: read with the angle in degrees, written back
    by ``to_toml_dict`` with the same degrees."""
    from exudyn_gearbox.parameters.document import to_toml_dict

    path = tmp_path / "crack.toml"
    path.write_text('[gear.crack]\nmember = "gear"\ntooth = 7\ndepth = 1.2e-3\nangle_deg = 60.0\n')
    params = load_parameters(str(path))
    assert params.gear.crack == ToothCrack(member="gear", tooth=7, depth=1.2e-3, angle=math.radians(60.0))
    assert to_toml_dict(params)["gear"]["crack"] == {"member": "gear", "tooth": 7, "depth": 1.2e-3,
                                                     "angle_deg": 60.0}
