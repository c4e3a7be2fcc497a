"""Mesh stiffness by the potential-energy method: hand checks, energy integrals, table, kernel."""

from __future__ import annotations

import math
import time
from dataclasses import replace

import numba
import numpy as np
import pytest
from scipy import integrate, optimize

from exudyn_gearbox.parameters import load_parameters
from exudyn_gearbox.physics import mesh_stiffness as ms
from exudyn_gearbox.physics import mesh_table as mt
from exudyn_gearbox.physics import mesh_table_build as mtb
from exudyn_gearbox.physics.gear_geometry import GearPairGeometry

# the figures below are for the printed (base-circle) tooth
GEAR = load_parameters("default").gear
MODEL = {"tooth_model": "base", "tooth_torsion": load_parameters("default").options.tooth_torsion}
GEO = GearPairGeometry.from_params(GEAR)
E, W, NU = GEAR.young_modulus, GEAR.face_width, GEAR.poisson_ratio
G_SHEAR = E / (2.0 * (1.0 + NU))
THETA_P = 2.0 * math.pi / GEAR.teeth_pinion


@pytest.fixture(scope="module")
def table():
    return mtb.build_mesh_stiffness_table(GEAR, **MODEL)


def _member(member):
    rb = GEO.base_radius_pinion if member == "pinion" else GEO.base_radius_gear
    return rb, GEO.half_tooth_angle_base(member)


# ------------------------------------------------------------------ hand calculations
def test_hertz_by_hand():
    # pi * 206e9 * 0.026 / (4 * (1 - 0.09)) = 4.6226e9 N/m
    assert ms.hertz_stiffness(GEAR) == pytest.approx(4.6226e9, rel=1e-4)


def test_root_half_angle_by_hand():
    # [pi/2 + 2 * 1.25 * tan 20 + 2 * 0.25 / cos 20] / z = 3.012810 / z
    assert ms.root_half_angle(GEAR, "pinion") == pytest.approx(3.012810 / 23, rel=1e-6)
    assert ms.root_half_angle(GEAR, "gear") == pytest.approx(3.012810 / 81, rel=1e-6)


def test_fillet_foundation_by_hand():
    # Sainsot et al. (2004) at the pinion pitch point, coefficients typed in again here
    table_1 = {"L": (-5.574e-5, -1.9986e-3, -2.3015e-4, 4.7702e-3, 0.0271, 6.8045),
               "M": (60.111e-5, 28.100e-3, -83.431e-4, -9.9256e-3, 0.1624, 0.9086),
               "P": (-50.952e-5, 185.50e-3, 0.0538e-4, 53.300e-3, 0.2895, 0.9236),
               "Q": (-6.2042e-5, 9.0889e-3, -4.0964e-4, 7.8297e-3, -0.1472, 0.6904)}
    assert ms.SAINSOT_COEFFICIENTS == table_1
    theta_f, rf, rint = 3.012810 / 23, 25.625e-3, 10e-3
    hf = rf / rint
    x = {k: a / theta_f**2 + b * hf**2 + c * hf / theta_f + d / theta_f + e * hf + f
         for k, (a, b, c, d, e, f) in table_1.items()}
    a1 = math.radians(20.0 - 90.0 / 23.0)             # pitch point of the pinion
    uf = 27.016163e-3 / math.cos(a1) - rf
    sf = 2.0 * rf * theta_f
    hand = (math.cos(a1) ** 2 / (E * W)
            * (x["L"] * (uf / sf) ** 2 + x["M"] * uf / sf + x["P"] * (1 + x["Q"] * math.tan(a1) ** 2)))
    got = ms.fillet_compliance(GEAR, "pinion", math.tan(GEAR.pressure_angle))
    assert got == pytest.approx(hand, rel=1e-6)
    assert 1e8 < 1.0 / got < 1e10


# ------------------------------------------------------------------ theta = 0: Tian's integrals
@pytest.mark.parametrize("member,roll", [("pinion", 0.15), ("pinion", math.tan(0.349)),
                                         ("pinion", 0.55), ("gear", 0.32), ("gear", 0.42)])
def test_theta_zero_is_tian(member, roll):
    _, a2 = _member(member)
    a1 = roll - a2

    def hx(a):
        return math.sin(a) + (a2 - a) * math.cos(a)

    def tian_bending(a):   # Tian (2004): 3 {1 + cos a1 [(a2 - a) sin a - cos a]}^2 ... / (2 E W ...)
        return (3.0 * (1.0 + math.cos(a1) * ((a2 - a) * math.sin(a) - math.cos(a))) ** 2
                * (a2 - a) * math.cos(a) / (2.0 * E * W * hx(a) ** 3))

    def tian_shear(a):
        return 1.2 * (1 + NU) * (a2 - a) * math.cos(a) * math.cos(a1) ** 2 / (E * W * hx(a))

    def tian_axial(a):
        return (a2 - a) * math.cos(a) * math.sin(a1) ** 2 / (2.0 * E * W * hx(a))

    got = ms.tooth_compliances(GEAR, member, roll, 0.0, tooth_model="base")
    for name, fun in (("bending", tian_bending), ("shear", tian_shear), ("axial", tian_axial)):
        ref = integrate.quad(fun, -a1, a2, epsabs=0, epsrel=1e-12)[0]
        assert got[name] == pytest.approx(ref, rel=1e-10), name


# ------------------------------------------------------------------ Eq. 11-14 in x
def _flank(member, u):
    """Involute flank point at roll u in the tooth frame: (X along the centre line, h)."""
    rb, a2 = _member(member)
    r = rb * math.sqrt(1.0 + u * u)
    phi = a2 - (u - math.atan(u))          # polar angle from the tooth centre line
    dr = rb * u / math.sqrt(1.0 + u * u)
    dphi = -u * u / (1.0 + u * u)
    x, h = r * math.cos(phi), r * math.sin(phi)
    dx = dr * math.cos(phi) - r * math.sin(phi) * dphi
    dh = dr * math.sin(phi) + r * math.cos(phi) * dphi
    return x, h, dx, dh


@pytest.mark.parametrize("member,roll", [("pinion", 0.2), ("pinion", 0.5), ("gear", 0.35)])
def test_energy_integrals_with_correct_sections(member, roll):
    """Eq. 11-14 integrated along the tooth axis with A = 2 h W, I = W (2h)^3 / 12,
    I_px = (2 h W / 12)(4 h^2 + W^2), shear factor 1.2, lever arm t = W / 8, and the load
    angle taken from the flank normal: reproduces Eq. 17-20 (with L read as W)."""
    _, a2 = _member(member)
    xc, hc, dxc, dhc = _flank(member, roll)
    # load line = flank normal; its angle with the normal to the centre line
    alpha1 = math.atan2(abs(dhc), abs(dxc))
    assert alpha1 == pytest.approx(roll - a2, abs=1e-12)
    fb, fa = math.cos(alpha1), math.sin(alpha1)      # unit load, Eq. 16 at theta = 0

    def integrand(u, kind):
        x, h, dx, _ = _flank(member, u)
        area = 2.0 * h * W
        inertia = W * (2.0 * h) ** 3 / 12.0
        polar = 2.0 * h * W / 12.0 * (4.0 * h * h + W * W)
        if kind == "bending":
            val = (fb * (xc - x) - fa * hc) ** 2 / (E * inertia)
        elif kind == "shear":
            val = 1.2 * fb**2 / (G_SHEAR * area)
        elif kind == "axial":
            val = fa**2 / (E * area)
        else:
            val = (fb * W / 8.0) ** 2 / (G_SHEAR * polar)
        return val * dx

    got = ms.tooth_compliances(GEAR, member, roll, 0.0, tooth_model="base")
    for kind in ("bending", "shear", "axial", "torsion"):
        ref = integrate.quad(integrand, 0.0, roll, args=(kind,), epsabs=0, epsrel=1e-11)[0]
        assert got[kind] == pytest.approx(ref, rel=1e-8), kind


def test_printed_section_inertia_is_a_typo():
    # I = (2 h W)^3 / 12 differs from W (2 h)^3 / 12 by W^2: a factor 1/676 mm^2 here,
    # and it would make 1/k_b carry units of 1/(N m) instead of m/N.
    h = 1e-3
    assert (2 * h * W) ** 3 / 12 / (W * (2 * h) ** 3 / 12) == pytest.approx(W**2)


# ------------------------------------------------------------------ misalignment terms
@pytest.mark.parametrize("theta", [1e-3, 0.05, 0.3])
def test_misalignment_terms_as_printed(theta):
    member, roll = "pinion", 0.4
    _, a2 = _member(member)
    a1 = roll - a2

    def eq17(a):
        br = (1.0 + math.cos(a1) * ((a2 - a) * math.sin(a) - math.cos(a))
              - 2.0 * math.cos(a1) * math.sin(theta / 2) ** 2
              * (-(math.cos(a) - (a2 - a) * math.sin(a) - math.cos(a2))))
        hx = math.sin(a) + (a2 - a) * math.cos(a)
        return 12.0 * br**2 * (a2 - a) * math.cos(a) / (8.0 * E * W * hx**3)

    got = ms.tooth_compliances(GEAR, member, roll, theta, tooth_model="base")
    ref = ms.tooth_compliances(GEAR, member, roll, 0.0, tooth_model="base")
    assert got["bending"] == pytest.approx(
        integrate.quad(eq17, -a1, a2, epsabs=0, epsrel=1e-12)[0], rel=1e-10)
    for name in ("shear", "axial", "torsion"):
        assert got[name] == pytest.approx(ref[name] * math.cos(theta) ** 2, rel=1e-12)
    assert got["fillet"] == ref["fillet"]
    assert got["bending"] > ref["bending"]            # the extra term adds compliance


def test_tooth_torsion_share(table):
    """k_tau does not vanish at theta = 0; it lowers the nominal mean k by about 3 %."""
    c = ms.tooth_compliances(GEAR, "pinion", 0.4, 0.0, tooth_model="base")
    assert c["torsion"] > 0
    without = mtb.build_mesh_stiffness_table(GEAR, tooth_model="base", tooth_torsion=False)
    ratio = table.nominal_summary()["mean_n_per_m"] / without.nominal_summary()["mean_n_per_m"]
    assert 0.95 < ratio < 0.99


def test_root_model_moves_the_clamp():
    # gear (r_f > r_b): cutting the involute at the root stiffens; pinion (r_f < r_b): the
    # added root segment softens
    assert GEO.root_radius_gear > GEO.base_radius_gear
    assert GEO.root_radius_pinion < GEO.base_radius_pinion
    for member, roll, stiffer in (("gear", 0.36, True), ("pinion", 0.36, False)):
        base = ms.tooth_compliances(GEAR, member, roll, tooth_model="base")["bending"]
        root = ms.tooth_compliances(GEAR, member, roll, tooth_model="root")["bending"]
        assert (root < base) == stiffer
    t_root = mtb.build_mesh_stiffness_table(GEAR, tooth_model="root", tooth_torsion=MODEL["tooth_torsion"])
    k_dir = ms.mesh_stiffness_direct(GEAR, 0.37, 3e-5, 1e-3, tooth_model="root", tooth_torsion=MODEL["tooth_torsion"])
    assert t_root.stiffness(0.37, 3e-5, 1e-3) == pytest.approx(k_dir, rel=1e-7)


# ------------------------------------------------------------------ contact geometry
@pytest.mark.parametrize("delta_a", [-1e-4, -3e-5, 2e-5, 1e-4])
def test_contact_roll_shift_by_intersection(delta_a):
    """Independent check of rho_1 = rho_1,nominal + (alpha' - alpha) for a fixed pinion
    rotation: intersect the pinion flank involute with the line of action of the moved
    gear (tangent to both base circles) numerically."""
    rb1 = GEO.base_radius_pinion
    a = GEO.center_distance
    alpha = GEO.operating_pressure_angle(0.0)
    rho_nominal = 0.3
    # pinion centre at the origin, gear centre on +y; line of action tangent at T1 = rb1
    # (-sin a', cos a'); the flank with roll rho at T1 starts at polar angle
    # pi/2 + alpha - rho (fixed with the pinion rotation)
    start = 0.5 * math.pi + alpha - rho_nominal

    def flank(u):   # involute unwound from the start point, string leaving in -theta
        t = start + u
        return rb1 * np.array([math.cos(t) + u * math.sin(t), math.sin(t) - u * math.cos(t)])

    ap = a + delta_a
    alpha_p = math.acos(GEO.base_radius_pinion * (1 + GEO.base_radius_gear / rb1) / ap)
    normal = np.array([-math.sin(alpha_p), math.cos(alpha_p)])   # unit vector O1 -> T1

    def on_line(u):
        return float(flank(u) @ normal) - rb1

    u = optimize.brentq(on_line, 0.05, 0.8, xtol=1e-15)
    t1 = rb1 * normal
    roll = float(np.linalg.norm(flank(u) - t1)) / rb1     # distance from T1 / r_b1
    assert roll == pytest.approx(rho_nominal + alpha_p - alpha, abs=1e-12)
    assert alpha_p == pytest.approx(GEO.operating_pressure_angle(delta_a), abs=1e-13)


@pytest.mark.parametrize("delta_a", [-1e-4, -3e-5, 0.0, 2e-5, 1e-4])
def test_compiled_contact_geometry_matches_reference(table, delta_a):
    """The kernels' compiled contact geometry against GearPairGeometry (the reference)."""
    loa, lo, shift = mt._operating(table.kernel_data(), delta_a)
    assert loa == pytest.approx(GEO.line_of_action_length(delta_a), rel=1e-14)
    assert lo == pytest.approx(GEO.start_roll_pinion(delta_a), rel=1e-13)
    ref_shift = GEO.operating_pressure_angle(delta_a) - GEO.operating_pressure_angle()
    assert shift == pytest.approx(ref_shift, abs=1e-14)
    assert (shift == 0.0) == (delta_a == 0.0)


def test_contact_pairs_count_the_kernel_mask(table):
    data = table.kernel_data()
    phase, da, _ = _random_points(500, 11)
    bits = [bin(mt.contact_mask_kernel(p, d, data) & ((1 << 28) - 1)).count("1")
            for p, d in zip(phase, da)]
    np.testing.assert_array_equal(table.contact_pairs(phase, da), bits)


def test_phase_convention(table):
    eps = GEO.contact_ratio()
    assert table.nominal_jump_phases == pytest.approx([0.0, eps - 1.0], abs=1e-12)
    assert int(table.contact_pairs(0.0)) == 2                    # a new pair just entered
    assert int(table.contact_pairs(0.5 * (eps - 1.0))) == 2
    assert int(table.contact_pairs(eps - 1.0 + 1e-9)) == 1
    assert int(table.contact_pairs(0.999)) == 1
    assert int(table.contact_pairs(1.0 - 1e-12)) == 1
    # the pair entering at phase 0 sits at the gear tip: rho_2 = rho_2,max
    assert GEO.gear_roll(GEO.start_roll_pinion()) == pytest.approx(GEO.tip_roll("gear"))


@pytest.mark.parametrize("delta_a", [-1e-4, -4e-5, 0.0, 5e-5, 1e-4])
def test_mean_pairs_in_contact_is_contact_ratio(table, delta_a):
    phase = (np.arange(400_000) + 0.5) / 400_000
    mean_pairs = table.contact_pairs(phase, delta_a).mean()
    assert mean_pairs == pytest.approx(GEO.contact_ratio(delta_a), abs=1e-5)


def test_contact_start_moves_with_delta_a(table):
    # Delta a > 0: the gear tip circle moves away, contact starts later (single contact
    # just after phase 0). Delta a < 0: contact starts earlier (by about 0.016 period for
    # -50 um) and the leaving pair stays longer, by (alpha - alpha') / (2 pi / z1) = 0.0039
    # period only (the pinion tip is fixed on the pinion; the line of action turns)
    assert int(table.contact_pairs(0.001, 5e-5)) == 1
    assert int(table.contact_pairs(0.001, 0.0)) == 2
    assert int(table.contact_pairs(0.99, -5e-5)) == 2
    assert int(table.contact_pairs(0.98, -5e-5)) == 1
    eps = GEO.contact_ratio()
    shift = (GEO.operating_pressure_angle(-5e-5) - GEO.operating_pressure_angle()) / THETA_P
    assert shift == pytest.approx(-0.0039, abs=1e-4)
    assert int(table.contact_pairs(eps - 1.0 - 0.99 * shift, -5e-5)) == 2
    assert int(table.contact_pairs(eps - 1.0 - 1.01 * shift, -5e-5)) == 1


# ------------------------------------------------------------------ magnitudes
def test_single_and_double_contact(table):
    summary = table.nominal_summary()
    assert 1e8 < summary["min_n_per_m"] < summary["mean_n_per_m"] < summary["max_n_per_m"] < 1e9
    phase = np.linspace(0, 1, 20001, endpoint=False)
    k = table.stiffness(phase)
    pairs = table.contact_pairs(phase)
    assert k[pairs == 2].min() > 1.5 * k[pairs == 1].max()   # Eq. 25 as printed: the opposite
    # double contact = sum of the two pair stiffnesses (parallel springs)
    p = 0.3
    rho = GEO.start_roll_pinion() + np.array([p, p + 1.0]) * THETA_P
    k_pairs = sum(ms.pair_stiffness_direct(GEAR, r, **MODEL) for r in rho)
    assert float(table.stiffness(p)) == pytest.approx(k_pairs, rel=1e-7)
    assert ms.mesh_stiffness_direct(GEAR, p, **MODEL) == pytest.approx(k_pairs, rel=1e-12)


def test_nominal_summary_values(table):
    s = table.nominal_summary()
    assert s["mean_n_per_m"] == pytest.approx(3.861e8, rel=2e-3)
    assert s["min_n_per_m"] == pytest.approx(2.352e8, rel=2e-3)
    assert s["max_n_per_m"] == pytest.approx(4.560e8, rel=2e-3)


# ------------------------------------------------------------------ table vs direct
def _random_points(n, seed):
    rng = np.random.default_rng(seed)
    return (rng.random(n), rng.uniform(-1e-4, 1e-4, n), rng.uniform(-0.1, 0.1, n))


@pytest.fixture(scope="module")
def direct_reference():
    phase, da, theta = _random_points(40, 7)
    ref = np.array([ms.mesh_stiffness_direct(GEAR, p, d, t, **MODEL) for p, d, t in zip(phase, da, theta)])
    return phase, da, theta, ref


def test_table_interpolation_error(table, direct_reference):
    """Measured max relative error of the default table (257 points per gear, cubic) against
    direct integration at random (phase, Delta a, theta): about 3e-9; it must stay below the
    table's a-priori bound from the fourth differences (about 6e-8) and below 1e-7."""
    phase, da, theta, ref = direct_reference
    err = np.max(np.abs(table.stiffness(phase, da, theta) / ref - 1.0))
    assert err < table.interpolation_error_bound < 1e-7


def test_table_refinement_is_fourth_order(direct_reference):
    phase, da, theta, ref = direct_reference
    errs = []
    for n in (65, 129):
        t = mtb.build_mesh_stiffness_table(GEAR, n_grid=n, **MODEL)
        err = np.max(np.abs(t.stiffness(phase, da, theta) / ref - 1.0))
        assert err < t.interpolation_error_bound
        errs.append(err)
    assert errs[0] / errs[1] > 8.0        # h^4: 16 in theory


def test_table_nan_outside_range(table):
    k = table.stiffness([0.2, 0.2, 0.2], [0.0, 1.01e-4, -2e-4])
    assert np.isfinite(k[0]) and np.isnan(k[1]) and np.isnan(k[2])
    assert list(table.contact_pairs([0.2, 0.2], [0.0, 2e-4])) == [2, -1]


def test_broadcasting(table):
    phase = np.linspace(0, 1, 7)
    k = table.stiffness(phase[:, None], np.array([0.0, 5e-5])[None, :], 1e-3)
    assert k.shape == (7, 2)
    assert k[3, 1] == pytest.approx(float(table.stiffness(phase[3], 5e-5, 1e-3)), rel=1e-15)


def test_decoupled_baseline_is_the_same_function(table):
    phase = np.linspace(0, 1, 101)
    np.testing.assert_array_equal(table.stiffness(phase), table.stiffness(phase, 0.0, 0.0))


def test_build_is_fast_and_cached():
    gear = replace(GEAR, face_width=25e-3)
    t0 = time.perf_counter()
    t1 = mtb.build_mesh_stiffness_table(gear, **MODEL)
    assert time.perf_counter() - t0 < 2.0
    assert mtb.build_mesh_stiffness_table(gear, **MODEL) is t1
    with pytest.raises(ValueError):
        t1.roll_pinion[0] = 0.0                  # cached arrays are read-only


# ------------------------------------------------------------------ numba kernels
def test_vectorised_table_evaluation_and_frozen_mask(table):
    """``table.stiffness`` over arrays (a loop over the scalar kernel, broadcast) gives the
    scalar kernel's value at every point; a frozen contact set equal to the geometry's gives
    the same value. The table itself is checked against the direct quadrature elsewhere."""
    data = table.kernel_data()
    assert data.dtype == np.float64 and data.ndim == 1 and data.flags.c_contiguous
    phase, da, theta = _random_points(5000, 3)
    ref = table.stiffness(phase, da, theta)
    got = np.array([mt.mesh_stiffness_kernel(p, d, t, data, -1) for p, d, t in zip(phase, da, theta)])
    np.testing.assert_allclose(got, ref, rtol=1e-13, atol=0)
    # a mask taken at the same point gives the same value
    for p, d, t in zip(phase[:200], da[:200], theta[:200]):
        m = mt.contact_mask_kernel(p, d, data)
        assert mt.mesh_stiffness_kernel(p, d, t, data, m) == pytest.approx(
            mt.mesh_stiffness_kernel(p, d, t, data, -1), rel=1e-15)


def test_kernel_nan_outside_range(table):
    data = table.kernel_data()
    for da in (1.0001e-4, -1.5e-4, math.nan, math.inf):
        assert math.isnan(mt.mesh_stiffness_kernel(0.3, da, 0.0, data, -1))
        assert math.isnan(mt.mesh_stiffness_kernel(0.3, da, 0.0, data, 3))
        assert mt.contact_mask_kernel(0.3, da, data) == -1
    assert math.isfinite(mt.mesh_stiffness_kernel(0.3, 1e-4, 0.0, data, -1))


def test_mask_bits(table):
    data = table.kernel_data()
    n_lo = table.pair_index_min
    pair_bits = (1 << 28) - 1
    # phase 0.3: pairs n = 0 and n = 1 in contact; phase 0.9: only n = 0
    assert mt.contact_mask_kernel(0.3, 0.0, data) & pair_bits == (1 << -n_lo) | (1 << (1 - n_lo))
    assert mt.contact_mask_kernel(0.9, 0.0, data) & pair_bits == 1 << -n_lo
    assert mt.contact_mask_kernel(0.1, 0.0, data) & mt.MASK_FLAG_FIRST_QUARTER
    assert mt.contact_mask_kernel(0.9, 0.0, data) & mt.MASK_FLAG_LAST_QUARTER
    # a mask without flags selects pairs at the wrapped phase exactly
    only_n1 = 1 << (1 - n_lo)
    k1 = mt.mesh_stiffness_kernel(0.3, 0.0, 0.0, data, only_n1)
    rho = GEO.start_roll_pinion() + 1.3 * THETA_P
    assert k1 == pytest.approx(ms.pair_stiffness_direct(GEAR, rho, **MODEL), rel=1e-7)


def test_frozen_mask_across_period_boundary(table):
    """Mask taken at phase 0.99 (single contact), stage at 1.004 passed wrapped as 0.004:
    the kernel unwraps it and keeps the old pair only (the new pair is not added)."""
    data = table.kernel_data()
    start = GEO.start_roll_pinion()
    mask = mt.contact_mask_kernel(0.99, 0.0, data)
    got = mt.mesh_stiffness_kernel(0.004, 0.0, 0.0, data, mask)
    assert got == pytest.approx(ms.pair_stiffness_direct(GEAR, start + 1.004 * THETA_P, **MODEL), rel=1e-7)
    # unwrapped phase gives the same
    assert mt.mesh_stiffness_kernel(1.004, 0.0, 0.0, data, mask) == pytest.approx(got, rel=1e-14)
    # frozen beyond the end of contact: a pair past the pinion tip is still summed
    eps = GEO.contact_ratio()
    mask = mt.contact_mask_kernel(eps - 1.0 - 0.01, 0.0, data)
    p = eps - 1.0 + 0.01
    got = mt.mesh_stiffness_kernel(p, 0.0, 0.0, data, mask)
    ref = sum(ms.pair_stiffness_direct(GEAR, start + (p + n) * THETA_P, **MODEL) for n in (0, 1))
    assert got == pytest.approx(ref, rel=1e-7)
    assert mt.mesh_stiffness_kernel(p, 0.0, 0.0, data, -1) < 0.6 * got


@numba.njit
def _kernel_loop(n, data):
    s = 0.0
    for i in range(n):
        p = (i * 0.000123) % 1.0
        m = mt.contact_mask_kernel(p, 0.0, data)
        s += mt.mesh_stiffness_kernel(p, 1e-5 * math.sin(i * 0.01), 1e-4, data, m)
    return s


def test_kernel_speed(table):
    data = table.kernel_data()
    _kernel_loop(10, data)
    n = 200_000
    t0 = time.perf_counter()
    _kernel_loop(n, data)
    per_call = (time.perf_counter() - t0) / n
    assert per_call < 2e-6          # measured about 0.14 us for mask + stiffness
