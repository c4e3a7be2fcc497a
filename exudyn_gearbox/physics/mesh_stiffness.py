"""Time-varying mesh stiffness of the spur gear pair by the potential-energy method.

Model (derivations and every deviation from the printed paper in ``docs/mesh_stiffness.md``):

* Each tooth is a non-uniform cantilever on the base circle (Yang & Lin 1987, Tian 2004,
  Chaari et al. 2009): bending, shear and axial compression compliances are integrals over
  the involute parameter alpha in [-alpha_1, alpha_2] (paper Eq. 17-19), with the section
  properties A = 2 h_x W and I = W (2 h_x)^3 / 12 (Eq. 15 prints (2 h_x W)^3 / 12).
  ``tooth_model="root"`` clamps the tooth at the root circle instead (Wan et al. 2014,
  Ma et al. 2014), which matters here because r_f > r_b on the 81-tooth gear.
* Misalignment theta enters as printed: a cos^2(theta) factor on shear, axial and torsion,
  and the extra 2 cos(alpha_1) sin^2(theta/2) term inside the bending bracket (Eq. 17).
* Tooth torsion (Eq. 20 with the shaft length L read as the face width W), switched by
  the model option ``gear.tooth_torsion``; it equals a torque F cos(theta) cos(alpha_1) t with a fixed
  lever arm t = W / 8 and does not vanish at theta = 0.
* Fillet foundation: Sainsot, Velex & Duverger (2004). Hertz: k_h = pi E W / (4 (1 - nu^2)).
* One pair: 1/k_pair = 1/k_h + sum over pinion and gear tooth of
  (1/k_b + 1/k_s + 1/k_a + 1/k_f + 1/k_tau); pairs in contact act in parallel,
  k = sum of k_pair (the printed Eq. 25 sums compliances and repeats 1/k_h).
* Contact positions with a centre-distance error Delta a: the pinion roll angle of pair n
  is rho_1 = rho_1,min(0) + (phase + n) 2 pi / z1 + (alpha' - alpha), the gear roll angle
  rho_2 = (a' sin alpha' - r_b1 rho_1) / r_b2, and the pair is in contact iff
  rho_1,min(Delta a) <= rho_1 < rho_1,max.

Two evaluations are provided: a reference by direct integration (``scipy.integrate.quad``)
and a table (:class:`MeshStiffnessTable`) of the per-tooth compliance components over the
roll angle of each gear, with the (Delta a, theta) dependence exact: Delta a only moves the
contact points (exact geometry), theta factors out of the integrals. A numba kernel
(:func:`mesh_stiffness_kernel`) evaluates the table in about 0.1 us; the vectorised
:meth:`MeshStiffnessTable.stiffness` and :meth:`MeshStiffnessTable.contact_pairs` are compiled
loops over the scalar kernels, not a second implementation. The contact geometry exists
twice: compiled (``_operating_geometry``, read by the kernels and the table build) and as the
reference methods of :class:`GearPairGeometry` (read by the direct integration).

References
----------
.. [1] D. C. H. Yang, J. Y. Lin, "Hertzian damping, tooth friction and bending elasticity in
   gear impact dynamics", J. Mech. Trans. Autom. Des. 109 (1987) 189-196.
.. [2] X. Tian, "Dynamic simulation for system response of gearbox including localized gear
   faults", M.Sc. thesis, University of Alberta, 2004.
.. [3] F. Chaari, T. Fakhfakh, M. Haddar, "Analytical modelling of spur gear tooth crack and
   influence on gearmesh stiffness", Eur. J. Mech. A/Solids 28 (2009) 461-468.
.. [4] P. Sainsot, P. Velex, O. Duverger, "Contribution of gear body to tooth deflections - a
   new bidimensional analytical formula", J. Mech. Des. 126 (2004) 748-752.
.. [5] Z. Wan et al., "An improved time-varying mesh stiffness algorithm and dynamic
   modeling of gear-rotor system with tooth root crack", Eng. Fail. Anal. 42 (2014)
   157-177; H. Ma et al., "Time-varying mesh stiffness calculation of cracked spur gears",
   Eng. Fail. Anal. 44 (2014) 179-194.
.. [6] The paper: "Dynamic Model Used for Describing the Coupled Vibration of Gear Pair and
   Bearing in the Gearbox", Section 2.5, Eq. 11-25.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass, field

from exudyn_gearbox._compiled import njit
import numpy as np

from exudyn_gearbox.layout import PackedLayout
from exudyn_gearbox.parameters.core import GearParams
from exudyn_gearbox.physics.gear_geometry import GearPairGeometry, root_half_angle
from exudyn_gearbox.physics.tooth_crack import crack_tip_height, reduced_section_factors, root_half_thickness

__all__ = [
    "COMPONENTS",
    "MASK_FLAG_FIRST_QUARTER",
    "MASK_FLAG_LAST_QUARTER",
    "SAINSOT_COEFFICIENTS",
    "TOOTH_MODELS",
    "MeshStiffnessTable",
    "build_mesh_stiffness_table",
    "contact_mask_kernel",
    "fillet_compliance",
    "hertz_stiffness",
    "mesh_stiffness_direct",
    "mesh_stiffness_kernel",
    "pair_geometry",
    "pair_in_set",
    "pair_index_range",
    "pair_stiffness",
    "pair_stiffness_direct",
    "table_covers",
    "root_half_angle",
    "tooth_compliances",
    "unwrapped_phase",
]

#: Sainsot et al. (2004), Table 1: X* = A/theta_f^2 + B h_f^2 + C h_f/theta_f + D/theta_f
#: + E h_f + F for X* in (L*, M*, P*, Q*). D of L* is 4.7702e-3 (a copy in circulation
#: has 4.7702e-4).
SAINSOT_COEFFICIENTS = {
    "L": (-5.574e-5, -1.9986e-3, -2.3015e-4, 4.7702e-3, 0.0271, 6.8045),
    "M": (60.111e-5, 28.100e-3, -83.431e-4, -9.9256e-3, 0.1624, 0.9086),
    "P": (-50.952e-5, 185.50e-3, 0.0538e-4, 53.300e-3, 0.2895, 0.9236),
    "Q": (-6.2042e-5, 9.0889e-3, -4.0964e-4, 7.8297e-3, -0.1472, 0.6904),
}

#: Names of the per-tooth compliance components stored in the table (rows) [m/N]:
#: bending at theta = 0, the coefficients of sigma and sigma^2 in the bending compliance
#: (sigma = 2 sin^2(theta/2)), shear, axial, torsion (all three at theta = 0) and fillet.
COMPONENTS = ("bending", "bending_sigma1", "bending_sigma2", "shear", "axial", "torsion",
              "fillet")

#: Flags of a mask from :func:`contact_mask_kernel`: the phase the mask was taken at lies in
#: [0, 1/4) or [3/4, 1). They let the kernel unwrap a stage phase that crossed a period
#: boundary within a frozen sub-step (see :func:`mesh_stiffness_kernel`).
MASK_FLAG_FIRST_QUARTER = 1 << 29
MASK_FLAG_LAST_QUARTER = 1 << 30
_MAX_PAIR_BITS = 28

_SHEAR_COEFFICIENT = 1.2   # energy shear factor of a rectangular section (Eq. 12, 18)
_GAUSS_NODES = 64          # Gauss-Legendre nodes of the table integrals


# ---------------------------------------------------------------------------------------
# Per-tooth compliances
# ---------------------------------------------------------------------------------------
def hertz_stiffness(gear: GearParams) -> float:
    """Hertz contact stiffness of a tooth pair k_h = pi E W / (4 (1 - nu^2)) [N/m].

    Independent of the contact position (Yang & Lin 1987; same material on both gears).

    Parameters
    ----------
    gear : GearParams

    Returns
    -------
    float
        k_h [N/m].
    """
    nu = gear.poisson_ratio
    return math.pi * gear.young_modulus * gear.face_width / (4.0 * (1.0 - nu * nu))


def fillet_compliance(gear: GearParams, member: str, roll: float) -> float:
    """Fillet-foundation compliance 1/k_f of one tooth (Sainsot et al. 2004) [m/N].

    1/k_f = cos^2(alpha_m) / (E W) [L* (u_f/S_f)^2 + M* (u_f/S_f) + P* (1 + Q* tan^2 alpha_m)]
    with alpha_m = alpha_1 (angle of the load with the normal to the tooth centre line),
    u_f = r_b / cos(alpha_1) - r_f (distance from the root circle to the point where the load
    line crosses the tooth centre line), S_f = 2 r_f theta_f (tooth thickness at the root
    circle), h_f = r_f / r_int and theta_f from :func:`root_half_angle`.

    Parameters
    ----------
    gear : GearParams
    member : {"pinion", "gear"}
    roll : float
        Roll angle rho of the contact point on this tooth's flank [rad].

    Returns
    -------
    float
        1/k_f [m/N].
    """
    geom = GearPairGeometry.from_params(gear)
    a1 = roll - geom.half_tooth_angle_base(member)
    return float(_fillet_from_alpha1(gear, geom, member, a1))


def _fillet_from_alpha1(gear, geom, member, a1):
    rb = geom._pick(member, geom.base_radius_pinion, geom.base_radius_gear)
    rf = geom._pick(member, geom.root_radius_pinion, geom.root_radius_gear)
    rint = gear.bore_radius_pinion if member == "pinion" else gear.bore_radius_gear
    theta_f = root_half_angle(gear, member)
    hf = rf / rint
    coef = {}
    for name, (ca, cb, cc, cd, ce, cf) in SAINSOT_COEFFICIENTS.items():
        coef[name] = (ca / theta_f**2 + cb * hf**2 + cc * hf / theta_f + cd / theta_f
                      + ce * hf + cf)
    uf = rb / np.cos(a1) - rf
    sf = 2.0 * rf * theta_f
    ratio = uf / sf
    return (np.cos(a1) ** 2 / (gear.young_modulus * gear.face_width)
            * (coef["L"] * ratio**2 + coef["M"] * ratio
               + coef["P"] * (1.0 + coef["Q"] * np.tan(a1) ** 2)))


def _integrands(a, a1, a2, rb, width, e_mod, nu, crack_heights=None):
    """Integrands over the involute parameter alpha of the components at theta = 0 [m/N].

    ``crack_heights``: (h_q, h_0) [m] of a cracked tooth (:mod:`exudyn_gearbox.physics.tooth_crack`),
    whose reduced sections scale the bending, shear, axial and torsion integrands; None: healthy.
    """
    u = a2 - a
    ca = np.cos(a)
    sa = np.sin(a)
    hx = sa + u * ca                      # half tooth thickness / r_b
    w = u * ca                            # d x / (r_b d alpha)
    ca1 = np.cos(a1)
    b0 = 1.0 + ca1 * (u * sa - ca)        # bending moment / (F r_b), Tian's bracket
    xt = ca - u * sa - np.cos(a2)         # distance from the base section / r_b
    kb = 3.0 / (2.0 * e_mod * width) * w / hx**3
    kq = w / (e_mod * width * hx)
    f_j = 1.0
    if crack_heights is not None:
        f_i, f_a, f_j = reduced_section_factors(rb * hx, *crack_heights, width)
        kb, kq = kb * f_i, kq * f_a
    return {
        "bending": kb * b0 * b0,
        "bending_sigma1": kb * 2.0 * ca1 * b0 * xt,
        "bending_sigma2": kb * (ca1 * xt) ** 2,
        "shear": _SHEAR_COEFFICIENT * (1.0 + nu) * ca1**2 * kq,
        "axial": 0.5 * np.sin(a1) ** 2 * kq,
        "torsion": (3.0 * width * (1.0 + nu) * ca1**2 / (16.0 * e_mod)
                    * w / (hx * (4.0 * rb * rb * hx * hx + width * width))) * f_j,
    }


TOOTH_MODELS = ("base", "root")


def _tooth_limits(geom: GearPairGeometry, member: str, tooth_model: str):
    """(r_b, alpha_2, alpha_top, root segment) of a tooth for the chosen cantilever model.

    ``"base"``: the involute cantilever from the base circle (Eq. 17-20 as printed; Tian).
    ``"root"``: clamped at the root circle: if r_f > r_b the involute is cut at the root
    circle (alpha_top = alpha_2 - sqrt((r_f/r_b)^2 - 1)); if r_f < r_b a segment of constant
    half thickness r_b sin(alpha_2) is added between the root and the base circle
    (Wan et al. 2014; Ma et al. 2014; ``docs/mesh_stiffness.md``). The root segment is
    returned as (X_0, X_b, h_b) or None.
    """
    if tooth_model not in TOOTH_MODELS:
        raise ValueError(f"tooth_model = {tooth_model!r}: must be one of {TOOTH_MODELS}")
    rb = geom._pick(member, geom.base_radius_pinion, geom.base_radius_gear)
    rf = geom._pick(member, geom.root_radius_pinion, geom.root_radius_gear)
    a2 = geom.half_tooth_angle_base(member)
    if tooth_model == "base":
        return rb, a2, a2, None
    if rf > rb:
        return rb, a2, a2 - math.sqrt((rf / rb) ** 2 - 1.0), None
    hb = rb * math.sin(a2)
    return rb, a2, a2, (math.sqrt(max(rf * rf - hb * hb, 0.0)), rb * math.cos(a2), hb)


def _segment_densities(x, a1, a2, rb, hb, width, e_mod, nu, crack_heights=None):
    """Compliance densities per unit length of the uniform root segment at X = x [1/N]
    (``crack_heights`` as :func:`_integrands`)."""
    ca1, sa1 = np.cos(a1), np.sin(a1)
    xc = rb * (ca1 + (a1 + a2) * sa1)            # contact point on the centre line
    hc = rb * ((a1 + a2) * ca1 - sa1)            # half thickness at the contact
    b0 = (ca1 * (xc - x) - sa1 * hc) / rb         # moment / (F r_b)
    xt = (x - rb * np.cos(a2)) / rb              # distance from the base section / r_b
    kb = 3.0 * rb * rb / (2.0 * e_mod * width * hb**3)
    kq = 1.0 / (e_mod * width * hb)
    f_j = 1.0
    if crack_heights is not None:
        f_i, f_a, f_j = (float(f) for f in reduced_section_factors(hb, *crack_heights, width))
        kb, kq = kb * f_i, kq * f_a
    ones = np.ones_like(x)
    return {
        "bending": kb * b0 * b0,
        "bending_sigma1": kb * 2.0 * ca1 * b0 * xt,
        "bending_sigma2": kb * (ca1 * xt) ** 2,
        "shear": _SHEAR_COEFFICIENT * (1.0 + nu) * ca1**2 * kq * ones,
        "axial": 0.5 * sa1**2 * kq * ones,
        "torsion": (3.0 * width * (1.0 + nu) * ca1**2
                    / (16.0 * e_mod * hb * (4.0 * hb * hb + width * width))) * f_j * ones,
    }


def tooth_compliances(gear: GearParams, member: str, roll: float, theta: float = 0.0,
                      *, tooth_model: str, crack_heights: tuple | None = None) -> dict[str, float]:
    """Compliance components of one tooth at one contact, by direct integration (reference).

    Each integral of Eq. 17-20 (with the corrections of ``docs/mesh_stiffness.md``) is
    evaluated with ``scipy.integrate.quad`` over alpha in [-alpha_1, alpha_2], alpha_1 =
    rho - alpha_2, alpha_2 = pi / (2 z) + inv(alpha_0). The bending bracket is integrated
    with theta inside (not expanded), as a check of the table's factorisation.

    Parameters
    ----------
    gear : GearParams
    member : {"pinion", "gear"}
    roll : float
        Roll angle rho = tan(alpha_r) of the contact point on this tooth's flank [rad].
    theta : float
        Misalignment angle [rad].
    tooth_model : {"base", "root"}
        Cantilever clamped at the base circle (as Eq. 17-20 integrate) or at the root
        circle (see ``docs/mesh_stiffness.md``, "Where the tooth starts"); the model option
        ``gear.tooth_model``.
    crack_heights : (float, float) or None
        (h_q, h_0) [m] of a cracked tooth (reduced sections, :mod:`exudyn_gearbox.physics.tooth_crack`);
        None: healthy.

    Returns
    -------
    dict
        ``bending``, ``shear``, ``axial``, ``fillet``, ``torsion`` compliances [m/N] at
        (roll, theta). ``torsion`` is always returned; the pair functions add it only when
        their ``tooth_torsion`` is true.

    References
    ----------
    Tian (2004); Chaari et al. (2009); Sainsot et al. (2004); the paper, Eq. 17-20.
    """
    geom = GearPairGeometry.from_params(gear)
    rb, a2, a_top, seg = _tooth_limits(geom, member, tooth_model)
    a1 = roll - a2
    width, e_mod, nu = gear.face_width, gear.young_modulus, gear.poisson_ratio
    sigma = 2.0 * math.sin(0.5 * theta) ** 2
    cos2 = math.cos(theta) ** 2
    opts = {"epsabs": 0.0, "epsrel": 1e-12, "limit": 200}
    from scipy import integrate  # the reference only: the table uses Gauss-Legendre

    def quad_sum(fun):
        total = integrate.quad(
            lambda a: fun(_integrands(a, a1, a2, rb, width, e_mod, nu, crack_heights)),
            -a1, a_top, **opts)[0]
        if seg is not None:
            total += integrate.quad(
                lambda x: fun(_segment_densities(x, a1, a2, rb, seg[2], width, e_mod, nu,
                                                 crack_heights)),
                seg[0], seg[1], **opts)[0]
        return total

    # full bracket of Eq. 17: (b0 + sigma cos(alpha_1) x~)^2 = the sum of the three terms
    out = {"bending": quad_sum(lambda c: c["bending"] + sigma * c["bending_sigma1"]
                               + sigma**2 * c["bending_sigma2"])}
    for name in ("shear", "axial", "torsion"):
        out[name] = cos2 * quad_sum(lambda c, name=name: c[name])
    out["fillet"] = float(_fillet_from_alpha1(gear, geom, member, a1))
    return out


def _pair_compliance_direct(gear, roll_pinion, roll_gear, theta, tooth_model, tooth_torsion):
    total = 1.0 / hertz_stiffness(gear)
    for member, roll in (("pinion", roll_pinion), ("gear", roll_gear)):
        c = tooth_compliances(gear, member, roll, theta, tooth_model=tooth_model)
        total += c["bending"] + c["shear"] + c["axial"] + c["fillet"]
        if tooth_torsion:
            total += c["torsion"]
    return total


def pair_stiffness_direct(gear: GearParams, roll_pinion: float, delta_a: float = 0.0,
                          theta: float = 0.0, *, tooth_model: str, tooth_torsion: bool) -> float:
    """Stiffness of one tooth pair, by direct integration [N/m].

    Parameters
    ----------
    gear : GearParams
    roll_pinion : float
        Roll angle rho_1 of the contact on the pinion flank [rad]; the gear flank's
        rho_2 = (a' sin alpha' - r_b1 rho_1) / r_b2 follows from the operating geometry.
    delta_a : float
        Centre-distance error [m].
    theta : float
        Misalignment angle [rad].
    tooth_model : {"base", "root"}
        See :func:`tooth_compliances`.
    tooth_torsion : bool
        Add the tooth-torsion compliance (Eq. 20); the model option ``gear.tooth_torsion``.

    Returns
    -------
    float
        k_pair = 1 / (1/k_h + sum over both teeth of the compliances) [N/m]. No check is
        made that the contact lies within the active flanks.
    """
    geom = GearPairGeometry.from_params(gear)
    roll_gear = geom.gear_roll(roll_pinion, delta_a)
    return 1.0 / _pair_compliance_direct(gear, roll_pinion, roll_gear, theta, tooth_model, tooth_torsion)


# ---------------------------------------------------------------------------------------
# Contact geometry: two codings only
# ---------------------------------------------------------------------------------------
# * Reference (plain Python): the methods of GearPairGeometry (line_of_action_length,
#   start_roll_pinion, gear_roll, operating_pressure_angle, tip_roll), used by
#   mesh_stiffness_direct and pair_stiffness_direct below.
# * Compiled: _operating_geometry / _operating / _pair_roll (numba, further down), used by
#   the kernels, by MeshStiffnessTable.stiffness / contact_pairs (loops over the kernels)
#   and by build_mesh_stiffness_table for the table's roll ranges and pair indices.


def mesh_stiffness_direct(gear: GearParams, phase: float, delta_a: float = 0.0,
                          theta: float = 0.0, *, tooth_model: str, tooth_torsion: bool) -> float:
    """Mesh stiffness by direct integration: sum of k_pair over the pairs in contact [N/m].

    Parameters
    ----------
    gear : GearParams
    phase : float
        Mesh-cycle position as a fraction of one mesh period [-] (wrapped into [0, 1)).
        Phase 0: a new pair enters contact at nominal geometry.
    delta_a : float
        Centre-distance error [m].
    theta : float
        Misalignment angle [rad].
    tooth_model, tooth_torsion
        See :func:`pair_stiffness_direct`.

    Returns
    -------
    float
        k [N/m].
    """
    # independent of the compiled geometry: GearPairGeometry's reference methods, and the
    # roll shift alpha' - alpha from Eq. 21 (a cos(alpha) / a', not (r_b1 + r_b2) / a')
    geom = GearPairGeometry.from_params(gear)
    p = phase - math.floor(phase)
    start = geom.start_roll_pinion()
    lo, hi = geom.start_roll_pinion(delta_a), geom.tip_roll("pinion")
    shift = geom.operating_pressure_angle(delta_a) - geom.operating_pressure_angle()
    pitch = geom.angular_pitch_pinion
    k = 0.0
    for n in range(math.floor((lo - start - shift) / pitch - p) - 1,
                   math.ceil((hi - start - shift) / pitch - p) + 2):
        rho1 = start + (p + n) * pitch + shift
        if lo <= rho1 < hi:
            rho2 = geom.gear_roll(rho1, delta_a)
            k += 1.0 / _pair_compliance_direct(gear, rho1, rho2, theta, tooth_model, tooth_torsion)
    return k


# ---------------------------------------------------------------------------------------
# Table and numba kernels
# ---------------------------------------------------------------------------------------
# header of MeshStiffnessTable.kernel_data(), then the pinion's and the gear's tables
TABLE_HEADER = PackedLayout(tuple((name, 1) for name in (
    "magic", "n_lo", "n_hi", "center_distance", "base_radius_sum", "pressure_angle",
    "base_radius_pinion", "base_radius_gear", "rho1_max", "rho2_max", "rho1_start",
    "pitch_angle", "hertz_compliance", "delta_a_max",
    "n_pinion", "roll_min_pinion", "inv_step_pinion", "offset_pinion",
    "n_gear", "roll_min_gear", "inv_step_gear", "offset_gear",
)) + (("reserved", 2),))
"""Header of the kernel data (offsets computed; the kernels read these constants)."""
_H = {name: TABLE_HEADER.offset(name) for name in TABLE_HEADER.names}
_H_MAGIC, _H_NLO, _H_NHI, _H_A = _H["magic"], _H["n_lo"], _H["n_hi"], _H["center_distance"]
_H_RBS, _H_ALPHA, _H_RB1, _H_RB2 = (_H["base_radius_sum"], _H["pressure_angle"],
                                    _H["base_radius_pinion"], _H["base_radius_gear"])
_H_RHO1MAX, _H_RHO2MAX, _H_RHO1START = _H["rho1_max"], _H["rho2_max"], _H["rho1_start"]
_H_THETAP, _H_INVKH, _H_DAMAX = _H["pitch_angle"], _H["hertz_compliance"], _H["delta_a_max"]
_H_NP, _H_LOP, _H_IHP, _H_OFFP = (_H["n_pinion"], _H["roll_min_pinion"], _H["inv_step_pinion"],
                                  _H["offset_pinion"])
_H_NG, _H_LOG, _H_IHG, _H_OFFG = (_H["n_gear"], _H["roll_min_gear"], _H["inv_step_gear"],
                                  _H["offset_gear"])
_HEADER_SIZE = TABLE_HEADER.size
_MAGIC = 6336.0


@njit
def _member_compliance(data, off, n, lo, inv_h, x, sigma, cos2):
    t = (x - lo) * inv_h
    i = math.floor(t)
    if i < 1:
        i = 1
    elif i > n - 3:
        i = n - 3
    u = t - i
    w0 = -u * (u - 1.0) * (u - 2.0) / 6.0
    w1 = (u + 1.0) * (u - 1.0) * (u - 2.0) / 2.0
    w2 = -(u + 1.0) * u * (u - 2.0) / 2.0
    w3 = (u + 1.0) * u * (u - 1.0) / 6.0
    j = off + i - 1
    c0 = w0 * data[j] + w1 * data[j + 1] + w2 * data[j + 2] + w3 * data[j + 3]
    j += n
    c1 = w0 * data[j] + w1 * data[j + 1] + w2 * data[j + 2] + w3 * data[j + 3]
    j += n
    c2 = w0 * data[j] + w1 * data[j + 1] + w2 * data[j + 2] + w3 * data[j + 3]
    j += n
    c3 = w0 * data[j] + w1 * data[j + 1] + w2 * data[j + 2] + w3 * data[j + 3]
    return c0 + sigma * (c1 + sigma * c2) + cos2 * c3


@njit
def _operating_geometry(center_distance, base_radius_sum, rb1, rb2, rho2_max, delta_a):
    """The compiled coding of the operating contact geometry (the reference coding is
    :class:`GearPairGeometry`): at a' = a + Delta a, (a' sin alpha', rho_1,min, alpha').

    The table build calls it too (from Python), for the header constants at Delta a = 0
    and the roll ranges, so that those agree with the kernels to the last bit.
    """
    ap = center_distance + delta_a
    loa = math.sqrt(max(ap * ap - base_radius_sum * base_radius_sum, 0.0))
    lo = (loa - rb2 * rho2_max) / rb1
    return loa, lo, math.acos(min(1.0, base_radius_sum / ap))


@njit
def _operating(data, delta_a):
    """(a' sin alpha', rho_1,min(Delta a), alpha' - alpha) from the table header."""
    loa, lo, alpha_op = _operating_geometry(data[_H_A], data[_H_RBS], data[_H_RB1],
                                            data[_H_RB2], data[_H_RHO2MAX], delta_a)
    return loa, lo, alpha_op - data[_H_ALPHA]


@njit
def _pair_roll(data, p, n, shift):
    """Pinion roll angle of pair n at the wrapped phase p: rho_1,min(0) + (p + n) 2 pi/z1 + shift."""
    return data[_H_RHO1START] + (p + n) * data[_H_THETAP] + shift


@njit
def unwrapped_phase(phase, mask):
    """(p, cycle offset): the phase wrapped into [0, 1), unwrapped against a frozen mask.

    A mask that carries the quarter flags of :func:`contact_mask_kernel` was taken before the
    phase crossed a period boundary when it says "last quarter" and p < 1/4 (p += 1, the
    mesh cycle is one less than floor(phase)) or "first quarter" and p >= 3/4 (p -= 1, one
    more). The cycle offset (-1, 0, +1) lets a caller count teeth in the mask's own cycle.
    """
    p = phase - math.floor(phase)
    offset = 0
    if mask >= 0:
        if (mask & MASK_FLAG_LAST_QUARTER) != 0 and p < 0.25:
            p += 1.0
            offset = -1
        elif (mask & MASK_FLAG_FIRST_QUARTER) != 0 and p >= 0.75:
            p -= 1.0
            offset = 1
    return p, offset


@njit
def table_covers(delta_a, data):
    """Whether the table covers |Delta a| (False also for a non-finite Delta a)."""
    return abs(delta_a) <= data[_H_DAMAX]


@njit
def pair_index_range(data):
    """(n_lo, n_hi): the pair indices that can be in contact (bit i of a mask: n_lo + i)."""
    return int(data[_H_NLO]), int(data[_H_NHI])


@njit
def pair_geometry(delta_a, theta, data):
    """(a' sin alpha', rho_1,min(Delta a), alpha' - alpha, sigma, cos^2 theta) of the pairs."""
    loa, lo, shift = _operating(data, delta_a)
    s = math.sin(0.5 * theta)
    sigma = 2.0 * s * s
    ct = math.cos(theta)
    return loa, lo, shift, sigma, ct * ct


@njit
def pair_in_set(data, p, n, shift, lo, mask):
    """Whether pair n is summed: within its contact interval (mask < 0), or its bit is set."""
    if mask < 0:
        rho1 = _pair_roll(data, p, n, shift)
        return rho1 >= lo and rho1 < data[_H_RHO1MAX]
    return (mask >> (n - int(data[_H_NLO]))) & 1 != 0


@njit
def pair_stiffness(data, p, n, shift, loa, sigma, cos2):
    """Stiffness k_pair of pair n at the (unwrapped) phase p [N/m] (from the table):
    1 / (1/k_h + pinion tooth + gear tooth compliances) at the pair's contact roll angles."""
    rho1 = _pair_roll(data, p, n, shift)
    rho2 = (loa - data[_H_RB1] * rho1) / data[_H_RB2]
    comp = (data[_H_INVKH]
            + _member_compliance(data, int(data[_H_OFFP]), int(data[_H_NP]), data[_H_LOP],
                                 data[_H_IHP], rho1, sigma, cos2)
            + _member_compliance(data, int(data[_H_OFFG]), int(data[_H_NG]), data[_H_LOG],
                                 data[_H_IHG], rho2, sigma, cos2))
    return 1.0 / comp


@njit
def contact_mask_kernel(phase: float, delta_a: float, data: np.ndarray) -> int:
    """Bit mask of the tooth pairs in contact at (phase, Delta a) (numba).

    Parameters
    ----------
    phase : float
        Mesh-cycle position [-]; wrapped into [0, 1).
    delta_a : float
        Centre-distance error [m].
    data : numpy.ndarray
        :meth:`MeshStiffnessTable.kernel_data`.

    Returns
    -------
    int
        Bit i set: pair n = n_lo + i in contact at the wrapped phase
        (``MeshStiffnessTable.pair_index_min`` is n_lo). Also sets
        ``MASK_FLAG_FIRST_QUARTER`` or ``MASK_FLAG_LAST_QUARTER`` when the wrapped phase is in
        [0, 1/4) or [3/4, 1). -1 if |Delta a| exceeds the table's range or is not finite.
    """
    if not abs(delta_a) <= data[_H_DAMAX]:
        return -1
    p = phase - math.floor(phase)
    _, lo, shift = _operating(data, delta_a)
    n_lo, n_hi = pair_index_range(data)
    mask = 0
    for n in range(n_lo, n_hi + 1):
        if pair_in_set(data, p, n, shift, lo, -1):
            mask |= 1 << (n - n_lo)
    if p < 0.25:
        mask |= MASK_FLAG_FIRST_QUARTER
    elif p >= 0.75:
        mask |= MASK_FLAG_LAST_QUARTER
    return mask


@njit
def mesh_stiffness_kernel(phase: float, delta_a: float, theta: float, data: np.ndarray,
                          mask: int) -> float:
    """Mesh stiffness from the table (numba) [N/m].

    Parameters
    ----------
    phase : float
        Mesh-cycle position frac(f_m t + mesh_phase) [-] (any real is wrapped into [0, 1)).
    delta_a : float
        Centre-distance error [m].
    theta : float
        Misalignment angle [rad].
    data : numpy.ndarray
        :meth:`MeshStiffnessTable.kernel_data`.
    mask : int
        -1: the pairs in contact follow from the exact geometry at (phase, Delta a).
        >= 0: exactly the pairs whose bit is set are summed (bit i = pair n_lo + i at the
        wrapped phase), in or out of their contact interval (the table extends beyond the
        active flanks for that), to freeze the contact set over an RK4 step. If the mask
        carries the quarter flags of :func:`contact_mask_kernel`, a phase that crossed a
        period boundary since the mask was taken is unwrapped (the step must span less
        than a quarter of a mesh period), so wrapped stage phases may be passed.

    Returns
    -------
    float
        k [N/m]; NaN if |Delta a| > the table's ``delta_a_max`` or is not finite.
    """
    if not table_covers(delta_a, data):
        return np.nan
    p, _ = unwrapped_phase(phase, mask)
    loa, lo, shift, sigma, cos2 = pair_geometry(delta_a, theta, data)
    n_lo, n_hi = pair_index_range(data)
    k = 0.0
    for n in range(n_lo, n_hi + 1):
        if pair_in_set(data, p, n, shift, lo, mask):
            k += pair_stiffness(data, p, n, shift, loa, sigma, cos2)
    return k


@njit
def _stiffness_many(phase, delta_a, theta, data):
    """:func:`mesh_stiffness_kernel` (mask -1) at each point of three equal-length 1-D arrays."""
    out = np.empty(phase.size)
    for i in range(phase.size):
        out[i] = mesh_stiffness_kernel(phase[i], delta_a[i], theta[i], data, -1)
    return out


@njit
def _pairs_many(phase, delta_a, data):
    """Number of set pair bits of :func:`contact_mask_kernel` at each point (-1 stays -1)."""
    out = np.empty(phase.size, dtype=np.int64)
    for i in range(phase.size):
        mask = contact_mask_kernel(phase[i], delta_a[i], data)
        if mask < 0:
            out[i] = -1
            continue
        mask &= (1 << _MAX_PAIR_BITS) - 1
        count = 0
        while mask:
            count += mask & 1
            mask >>= 1
        out[i] = count
    return out


@njit
def _pairs_at(phase, delta_a, theta, data):
    """(pair indices n, k_pair [N/m]) of the pairs in contact at one point (mask -1)."""
    n_lo, n_hi = pair_index_range(data)
    ns = np.zeros(n_hi - n_lo + 1, dtype=np.int64)
    ks = np.zeros(n_hi - n_lo + 1)
    count = 0
    if not table_covers(delta_a, data):
        return ns[:0], ks[:0]
    p, _ = unwrapped_phase(phase, -1)
    loa, lo, shift, sigma, cos2 = pair_geometry(delta_a, theta, data)
    for n in range(n_lo, n_hi + 1):
        if pair_in_set(data, p, n, shift, lo, -1):
            ns[count] = n
            ks[count] = pair_stiffness(data, p, n, shift, loa, sigma, cos2)
            count += 1
    return ns[:count], ks[:count]


def _flat_broadcast(*args):
    """The arguments broadcast against each other, as contiguous 1-D float arrays, and the shape."""
    arrays = np.broadcast_arrays(*(np.asarray(a, dtype=float) for a in args))
    return [np.ascontiguousarray(a).ravel() for a in arrays], arrays[0].shape


@dataclass(frozen=True, eq=False)
class MeshStiffnessTable:
    """Tabulated per-tooth compliances and the exact contact geometry of a gear pair.

    The compliance of a tooth depends on its own contact roll angle only; a table over the
    roll angle of each gear (cubic Lagrange interpolation on a uniform grid) therefore
    covers every (phase, Delta a): Delta a moves the contact points (exact), theta factors
    out (sigma = 2 sin^2(theta/2) multiplies the bending rows ``bending_sigma1`` and
    ``bending_sigma2``, cos^2(theta) the shear, axial and torsion rows).

    Attributes
    ----------
    gear : GearParams
        The parameters the table was built from.
    geometry : GearPairGeometry
    delta_a_max : float
        Largest |Delta a| covered [m]; beyond it the evaluations return NaN.
    tooth_model : str
        ``"base"`` or ``"root"`` (:func:`tooth_compliances`).
    tooth_torsion : bool
        Whether the tooth-torsion compliance is included.
    hertz_compliance : float
        1 / k_h [m/N].
    roll_pinion, roll_gear : numpy.ndarray
        Uniform grids of the contact roll angle on the pinion and gear flanks [rad]; they
        cover the active flanks for all |Delta a| <= delta_a_max plus ``margin`` mesh
        periods of roll on either side.
    components_pinion, components_gear : numpy.ndarray
        Shape (7, n): the rows of :data:`COMPONENTS` [m/N] on the grids.
    pair_index_min, pair_index_max : int
        Range of the pair index n (bit i of a mask is pair n = pair_index_min + i).
    nominal_jump_phases : numpy.ndarray
        Sorted phases in [0, 1) where the number of pairs in contact changes at Delta a = 0.
    interpolation_error_bound : float
        A-priori bound on the relative interpolation error of k for |theta| <= 0.1 rad,
        from the fourth differences of the tables (``docs/mesh_stiffness.md``) [-].
    """

    gear: GearParams
    geometry: GearPairGeometry
    delta_a_max: float
    tooth_model: str
    tooth_torsion: bool
    hertz_compliance: float
    roll_pinion: np.ndarray
    roll_gear: np.ndarray
    components_pinion: np.ndarray
    components_gear: np.ndarray
    pair_index_min: int
    pair_index_max: int
    nominal_jump_phases: np.ndarray
    interpolation_error_bound: float
    _data: np.ndarray = field(repr=False)
    _nominal: tuple = field(default=(), repr=False)

    # ----------------------------------------------------------------- evaluation
    # Both evaluations loop over the compiled scalar kernels (one implementation of the
    # interpolation and contact geometry); mesh_stiffness_direct is the reference.
    def stiffness(self, phase, delta_a=0.0, theta=0.0) -> np.ndarray:
        """Mesh stiffness k(phase, Delta a, theta) [N/m], vectorised with broadcasting.

        Parameters
        ----------
        phase : float or array_like
            Mesh-cycle position [-] (wrapped into [0, 1)).
        delta_a : float or array_like
            Centre-distance error [m].
        theta : float or array_like
            Misalignment angle [rad].

        Returns
        -------
        numpy.ndarray
            k [N/m], NaN where |Delta a| > ``delta_a_max``: :func:`mesh_stiffness_kernel`
            with mask = -1 at every point.
        """
        (p, da, th), shape = _flat_broadcast(phase, delta_a, theta)
        return _stiffness_many(p, da, th, self._data).reshape(shape)

    def contact_pairs(self, phase, delta_a=0.0) -> np.ndarray:
        """Number of tooth pairs in contact at (phase, Delta a) [-], vectorised.

        Returns
        -------
        numpy.ndarray of int
            The pair bits of :func:`contact_mask_kernel` counted; -1 where
            |Delta a| > ``delta_a_max``.
        """
        (p, da), shape = _flat_broadcast(phase, delta_a)
        return _pairs_many(p, da, self._data).reshape(shape)

    def pairs(self, phase: float, delta_a: float = 0.0, theta: float = 0.0):
        """The tooth pairs in contact at one point and their stiffnesses.

        Returns
        -------
        (numpy.ndarray of int, numpy.ndarray)
            Pair indices n (pair n at phase p rolls at rho_1,min(0) + (p + n) 2 pi / z1) and
            k_pair [N/m]; their sum is :meth:`stiffness`. Empty beyond ``delta_a_max``.
        """
        return _pairs_at(float(phase), float(delta_a), float(theta), self._data)

    def kernel_data(self) -> np.ndarray:
        """Everything :func:`mesh_stiffness_kernel` needs, as one contiguous float64 array.

        Returns
        -------
        numpy.ndarray
            A fresh, writable copy: header (geometry, grids, offsets) followed by the
            combined tables of the pinion and the gear (rows: bending + fillet,
            bending_sigma1, bending_sigma2, shear + axial [+ torsion]).
        """
        return np.array(self._data, dtype=np.float64, copy=True, order="C")

    def nominal_summary_tuple(self) -> tuple[float, float, float]:
        """(mean, min, max) of :meth:`nominal_summary` [N/m]."""
        return self._nominal or _nominal_summary(self._data)

    def nominal_summary(self) -> dict:
        """Mean, minimum and maximum of k over one mesh period at Delta a = theta = 0.

        Returns
        -------
        dict
            ``mean_n_per_m``, ``min_n_per_m``, ``max_n_per_m`` [N/m], from 200000 uniform
            samples of the period (the jumps sit exactly on samples at phase 0).
        """
        mean, low, high = self.nominal_summary_tuple()
        return {"mean_n_per_m": mean, "min_n_per_m": low, "max_n_per_m": high}


def _nominal_summary(data) -> tuple[float, float, float]:
    """(mean, min, max) of k [N/m] over 200000 uniform samples of a period at Delta a = theta = 0."""
    phase = np.arange(200_000) / 200_000.0
    k = _stiffness_many(phase, np.zeros_like(phase), np.zeros_like(phase), data)
    return float(k.mean()), float(k.min()), float(k.max())


def _gauss_components(gear, geom, member, rolls, tooth_model="base", nodes=_GAUSS_NODES,
                      crack_heights=None):
    """All COMPONENTS at theta = 0 for an array of roll angles (Gauss-Legendre) [m/N]
    (``crack_heights``: (h_q, h_0) [m] of a cracked tooth, :func:`_integrands`)."""
    rb, a2, a_top, seg = _tooth_limits(geom, member, tooth_model)
    width, e_mod, nu = gear.face_width, gear.young_modulus, gear.poisson_ratio
    a1 = np.asarray(rolls, dtype=float) - a2
    x, w = np.polynomial.legendre.leggauss(nodes)
    lo = -a1[:, None]
    half = 0.5 * (a_top - lo)
    a = lo + half * (x[None, :] + 1.0)
    comp = _integrands(a, a1[:, None], a2, rb, width, e_mod, nu, crack_heights)
    rows = [np.sum(comp[name] * w[None, :], axis=1) * half[:, 0] for name in COMPONENTS[:-1]]
    if seg is not None:
        xs = seg[0] + 0.5 * (seg[1] - seg[0]) * (x + 1.0)
        dens = _segment_densities(xs[None, :], a1[:, None], a2, rb, seg[2], width, e_mod, nu,
                                  crack_heights)
        for i, name in enumerate(COMPONENTS[:-1]):
            rows[i] = rows[i] + 0.5 * (seg[1] - seg[0]) * np.sum(dens[name] * w[None, :], axis=1)
    rows.append(_fillet_from_alpha1(gear, geom, member, a1))
    return np.array(rows)


_TABLE_ARRAYS = ("roll_pinion", "roll_gear", "components_pinion", "components_gear",
                 "nominal_jump_phases", "_data")
_TABLE_SCALARS = ("delta_a_max", "hertz_compliance", "pair_index_min", "pair_index_max",
                  "interpolation_error_bound")


@functools.lru_cache(maxsize=16)
def build_mesh_stiffness_table(gear: GearParams, delta_a_max: float = 1e-4,
                               n_grid: int = 257, margin: float = 0.1, *,
                               tooth_model: str, tooth_torsion: bool,
                               crack=None) -> MeshStiffnessTable:
    """Tabulate the per-tooth compliances of the pair (cached on the frozen ``gear``, and on
    disk by :mod:`exudyn_gearbox.derived_cache`; arguments and result as
    :func:`compute_mesh_stiffness_table`, bit for bit)."""
    from exudyn_gearbox import derived_cache

    def compute():
        table = compute_mesh_stiffness_table(gear, delta_a_max, n_grid, margin,
                                             tooth_model=tooth_model, tooth_torsion=tooth_torsion,
                                             crack=crack)
        arrays = {name: getattr(table, name) for name in _TABLE_ARRAYS + _TABLE_SCALARS}
        arrays["nominal"] = np.array(table.nominal_summary_tuple())
        return arrays

    key = (gear, float(delta_a_max), int(n_grid), float(margin), str(tooth_model), bool(tooth_torsion))
    stored = derived_cache.cached("mesh-table", key if crack is None else key + (crack,), compute,
                                   code=derived_cache.PHYSICS_CODE)
    arrays = {name: stored[name] for name in _TABLE_ARRAYS}
    for arr in arrays.values():
        arr.setflags(write=False)
    return MeshStiffnessTable(
        gear=gear, geometry=GearPairGeometry.from_params(gear), tooth_model=tooth_model,
        tooth_torsion=bool(tooth_torsion),
        delta_a_max=float(stored["delta_a_max"]), hertz_compliance=float(stored["hertz_compliance"]),
        pair_index_min=int(stored["pair_index_min"]), pair_index_max=int(stored["pair_index_max"]),
        interpolation_error_bound=float(stored["interpolation_error_bound"]),
        _nominal=tuple(float(x) for x in stored["nominal"]), **arrays)


def compute_mesh_stiffness_table(gear: GearParams, delta_a_max: float = 1e-4,
                                 n_grid: int = 257, margin: float = 0.1, *,
                                 tooth_model: str, tooth_torsion: bool,
                                 crack=None) -> MeshStiffnessTable:
    """Tabulate the per-tooth compliances of the pair (no caching).

    Parameters
    ----------
    gear : GearParams
    delta_a_max : float
        Largest |Delta a| the table must cover [m].
    n_grid : int
        Grid points per gear over its roll-angle range (uniform; cubic interpolation).
    margin : float
        Extra roll range on both ends, in mesh periods of pinion roll (2 pi / z1), for
        contact sets frozen beyond the end of a contact interval [-].
    tooth_model, tooth_torsion
        The model options ``gear.tooth_model`` and ``gear.tooth_torsion``
        (:func:`pair_stiffness_direct`).
    crack : ToothCrack or None
        If given, the rows of ``crack.member`` are those of a tooth with this crack
        (:mod:`exudyn_gearbox.physics.tooth_crack`; ``crack.tooth`` is not used): the table
        then gives the stiffness of every pair as if it held the cracked tooth, and the
        mesh term uses it for the one pair that does. Grids and header are the healthy
        table's, bit for bit.

    Returns
    -------
    MeshStiffnessTable

    Notes
    -----
    The components are integrated with 64-point Gauss-Legendre quadrature (agrees with
    ``scipy.integrate.quad`` to about 1e-14). The table's ``interpolation_error_bound`` is
    derived from the grid (fourth differences); with the default 257 points it is about
    1e-8 and the measured error against direct integration is about 3e-9
    (``docs/mesh_stiffness.md``). Takes about 5 ms.
    """
    if not (delta_a_max > 0 and math.isfinite(delta_a_max)):
        raise ValueError(f"delta_a_max = {delta_a_max!r}: must be a finite number > 0")
    if n_grid < 8:
        raise ValueError(f"n_grid = {n_grid!r}: must be at least 8")
    geom = GearPairGeometry.from_params(gear)
    # header constants, and the operating geometry at +-delta_a_max, from the compiled coding
    a, rb1, rb2 = geom.center_distance, geom.base_radius_pinion, geom.base_radius_gear
    rbs = rb1 + rb2
    rho1_max, rho2_max = geom.tip_roll("pinion"), geom.tip_roll("gear")
    theta_p = geom.angular_pitch_pinion
    _, rho1_start0, alpha_ref = _operating_geometry(a, rbs, rb1, rb2, rho2_max, 0.0)
    if not delta_a_max < 0.5 * (a - rbs):
        raise ValueError(f"delta_a_max = {delta_a_max!r} m: too large for this geometry")
    operating = {}
    for da in (-delta_a_max, 0.0, delta_a_max):
        loa, lo, alpha_op = _operating_geometry(a, rbs, rb1, rb2, rho2_max, da)
        operating[da] = (loa, lo, alpha_op - alpha_ref)

    # pair indices n that can be in contact for phase in [-0.5, 1.5]
    s_lo = min((lo - rho1_start0 - shift) / theta_p for _, lo, shift in operating.values())
    s_hi = max((rho1_max - rho1_start0 - shift) / theta_p for _, _, shift in operating.values())
    n_lo, n_hi = math.floor(s_lo - 1.5), math.ceil(s_hi + 0.5)
    if n_hi - n_lo + 1 > _MAX_PAIR_BITS:
        raise ValueError("contact ratio too large for the pair bit mask")

    # roll ranges of the pinion and gear flanks over |delta_a| <= delta_a_max
    d_roll = margin * theta_p
    rho1_lo, rho1_hi = math.inf, -math.inf
    rho2_lo, rho2_hi = math.inf, -math.inf
    for loa, lo, _ in operating.values():
        a_lo, a_hi = lo - d_roll, rho1_max + d_roll
        rho1_lo, rho1_hi = min(rho1_lo, a_lo), max(rho1_hi, a_hi)
        rho2_lo = min(rho2_lo, (loa - rb1 * a_hi) / rb2)
        rho2_hi = max(rho2_hi, (loa - rb1 * a_lo) / rb2)
    rho1_lo, rho2_lo = max(rho1_lo, 1e-6), max(rho2_lo, 1e-6)
    grid_p = np.linspace(rho1_lo, rho1_hi, n_grid)
    grid_g = np.linspace(rho2_lo, rho2_hi, n_grid)
    h_q = None if crack is None else (crack_tip_height(gear, crack, tooth_model),
                                      root_half_thickness(gear, crack.member, tooth_model))
    comp_p = _gauss_components(gear, geom, "pinion", grid_p, tooth_model,
                               crack_heights=h_q if crack is not None and crack.member == "pinion" else None)
    comp_g = _gauss_components(gear, geom, "gear", grid_g, tooth_model,
                               crack_heights=h_q if crack is not None and crack.member == "gear" else None)

    def combined(comp):
        idx = {name: i for i, name in enumerate(COMPONENTS)}
        cos2_row = comp[idx["shear"]] + comp[idx["axial"]]
        if tooth_torsion:
            cos2_row = cos2_row + comp[idx["torsion"]]
        return np.array([comp[idx["bending"]] + comp[idx["fillet"]],
                         comp[idx["bending_sigma1"]], comp[idx["bending_sigma2"]], cos2_row])

    header = TABLE_HEADER.pack(
        magic=_MAGIC, n_lo=n_lo, n_hi=n_hi, center_distance=a, base_radius_sum=rbs,
        pressure_angle=alpha_ref, base_radius_pinion=rb1, base_radius_gear=rb2,
        rho1_max=rho1_max, rho2_max=rho2_max, rho1_start=rho1_start0,
        pitch_angle=theta_p, hertz_compliance=1.0 / hertz_stiffness(gear),
        delta_a_max=delta_a_max,
        n_pinion=n_grid, roll_min_pinion=grid_p[0],
        inv_step_pinion=(n_grid - 1) / (grid_p[-1] - grid_p[0]), offset_pinion=_HEADER_SIZE,
        n_gear=n_grid, roll_min_gear=grid_g[0],
        inv_step_gear=(n_grid - 1) / (grid_g[-1] - grid_g[0]),
        offset_gear=_HEADER_SIZE + 4 * n_grid, reserved=(0.0, 0.0),
    )
    data = np.concatenate([header, combined(comp_p).ravel(), combined(comp_g).ravel()])

    eps = (rho1_max - rho1_start0) / theta_p
    jumps = np.unique(np.array([0.0, eps - math.floor(eps)]))
    for arr in (grid_p, grid_g, comp_p, comp_g, jumps, data):
        arr.setflags(write=False)
    return MeshStiffnessTable(
        gear=gear, geometry=geom, delta_a_max=float(delta_a_max), tooth_model=tooth_model,
        tooth_torsion=bool(tooth_torsion),
        hertz_compliance=float(header[_H_INVKH]), roll_pinion=grid_p, roll_gear=grid_g,
        components_pinion=comp_p, components_gear=comp_g, pair_index_min=n_lo,
        pair_index_max=n_hi, nominal_jump_phases=jumps,
        interpolation_error_bound=_interpolation_error_bound(
            combined(comp_p), combined(comp_g), float(header[_H_INVKH])),
        _data=data)


def _interpolation_error_bound(tab_p, tab_g, inv_kh, theta_max=0.1):
    """A-priori bound on the relative interpolation error of k from the grid [-].

    The error of 4-point Lagrange interpolation on a uniform grid is
    |f^(4)| h^4 |(u+1) u (u-1) (u-2)| / 24 <= |f^(4)| h^4 / 24 on every interval (including
    the off-centre end intervals), and h^4 f^(4) is estimated by the fourth differences of
    the tabulated rows. The rows are weighted as in the kernel for |theta| <= theta_max
    (sigma <= 2 sin^2(theta_max / 2)); the compliance errors of both teeth are added and
    divided by the smallest pair compliance, which bounds the relative error of every
    k_pair and hence of their sum k.
    """
    sigma = 2.0 * math.sin(0.5 * theta_max) ** 2
    weights = np.array([1.0, sigma, sigma * sigma, 1.0])

    def member_error(tab):
        d4 = np.abs(np.diff(tab, n=4, axis=1)).max(axis=1)
        return float(np.dot(weights, d4)) / 24.0

    smallest = (inv_kh + float(np.min(tab_p[0] + (1.0 - sigma) ** 2 * tab_p[3]))
                + float(np.min(tab_g[0] + (1.0 - sigma) ** 2 * tab_g[3])))
    return (member_error(tab_p) + member_error(tab_g)) / smallest
