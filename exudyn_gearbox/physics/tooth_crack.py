"""A root crack in one tooth: the reduced section of the potential-energy method.

Model (``docs/faults.md``, "Cracked tooth"): the crack runs through the face width from the
root point of the tooth (where the cantilever of :mod:`exudyn_gearbox.physics.mesh_stiffness`
is clamped: the base circle for ``tooth_model = "base"``, the root circle for ``"root"``) at
the angle nu to the tooth centre line, inwards and towards the rim, to the length q. Its tip
lies at the distance

    h_q = h_0 - q sin(nu)

from the centre line, h_0 being the half tooth thickness at the root point. Following Tian
(2004) and Wu, Zuo & Parey (2008), every section of the cantilever from the root point to the
load point whose half thickness h_x on the cracked side exceeds h_q carries load only up to
h_q on that side: its height is h_x + min(h_x, h_q) instead of 2 h_x, so

    A_x = (h_x + min(h_x, h_q)) W,        I_x = (h_x + min(h_x, h_q))^3 W / 12,

(on the few-um bulge just above the base circle where h_x > h_0, the cracked side loses
q sin(nu) instead: :func:`cracked_side_height`)

and the bending, shear and axial compliances (and the tooth-torsion one, with the same
height in its rectangular polar moment) of the cracked tooth grow by the ratios that
:func:`reduced_section_factors` returns. The moment arm stays measured from the centre line
(the shift of the neutral axis of the unsymmetric section is neglected, as in the sources).
The Hertz compliance and the fillet-foundation compliance of Sainsot et al. (2004) are kept
as for the healthy tooth; Sainsot's formula is derived for an uncracked tooth, so the
foundation's own loss of stiffness is not modelled.

Limits: the crack tip must not pass the centre line (h_q >= 0, i.e. q <= h_0 / sin(nu):
:func:`max_crack_depth`); beyond it the sources change the section model (Chen & Shao 2011;
Mohammed, Rantatalo & Aidanpää 2013), which is not implemented. The crack is uniform over the
face width (no propagation along it).

References
----------
.. [1] X. Tian, "Dynamic simulation for system response of gearbox including localized gear
   faults", M.Sc. thesis, University of Alberta, 2004.
.. [2] S. Wu, M. J. Zuo, A. Parey, "Simulation of spur gear dynamics and estimation of fault
   growth", J. Sound Vib. 317 (2008) 608-624.
.. [3] Z. Chen, Y. Shao, "Dynamic simulation of spur gear with tooth root crack propagating
   along tooth width and crack depth", Eng. Fail. Anal. 18 (2011) 2149-2164.
.. [4] O. D. Mohammed, M. Rantatalo, J.-O. Aidanpää, "Improving mesh stiffness calculation of
   cracked gears for the purpose of vibration-based fault analysis", Eng. Fail. Anal. 34
   (2013) 235-251.
"""

from __future__ import annotations

import math

import numpy as np

from exudyn_gearbox.errors import ParameterError
from exudyn_gearbox.physics.gear_geometry import GearPairGeometry, tooth_limits

__all__ = ["check_crack", "crack_tip_height", "cracked_side_height", "max_crack_depth", "reduced_section_factors",
           "root_half_thickness", "root_point_radius", "teeth_of"]


def cracked_side_height(h, h_q, h_0):
    """Height of the load-carrying section on the cracked side of the centre line [m].

    min(h_x, h_q) (Tian 2004; Wu et al. 2008) where h_x <= h_0. Just above the base circle
    the involute is slightly thicker than at the root point (h_x > h_0, by a few um); there
    the cracked side loses the crack's normal depth h_0 - h_q = q sin(nu) instead, so that the
    two rules meet at h_x = h_0 and q = 0 gives h_x exactly: max(min(h_x, h_q), h_x - (h_0 - h_q)).
    """
    h = np.asarray(h, dtype=float)
    return np.maximum(np.minimum(h, h_q), h - (h_0 - h_q))


def reduced_section_factors(h, h_q, h_0, width):
    """Compliance ratios cracked / healthy of a tooth section [-].

    Parameters
    ----------
    h : float or numpy.ndarray
        Half tooth thickness h_x of the healthy section [m].
    h_q : float
        Distance of the crack tip from the centre line [m], >= 0 (:func:`crack_tip_height`).
    h_0 : float
        Half tooth thickness at the root point [m] (:func:`root_half_thickness`).
    width : float
        Face width W [m].

    Returns
    -------
    (f_i, f_a, f_j)
        1/I, 1/A and 1/J of the reduced section over those of the healthy one: with the
        section height t = h + :func:`cracked_side_height` against 2 h, f_i = (2 h / t)^3,
        f_a = 2 h / t and, for the rectangular polar moment J ~ t W (t^2 + W^2) of the torsion
        term, f_j = 2 h (4 h^2 + W^2) / (t (t^2 + W^2)). All exactly 1 where the section is
        not reduced (and everywhere for h_q = h_0, q = 0).
    """
    h = np.asarray(h, dtype=float)
    t = h + cracked_side_height(h, h_q, h_0)
    ratio = 2.0 * h / t
    f_j = 2.0 * h * (4.0 * h * h + width * width) / (t * (t * t + width * width))
    return ratio**3, ratio, f_j


def teeth_of(gear, member: str) -> int:
    """Tooth count of ``member`` ("pinion" or "gear") [-]."""
    return gear.teeth_pinion if member == "pinion" else gear.teeth_gear


def root_half_thickness(gear, member: str, tooth_model: str) -> float:
    """Half tooth thickness h_0 at the root point, where the cantilever is clamped [m].

    ``"base"``: r_b sin(alpha_2) at the base circle; ``"root"``: at the root circle (the
    involute's half thickness there if r_f > r_b, else that of the uniform segment below the
    base circle, r_b sin(alpha_2)); :func:`~exudyn_gearbox.physics.gear_geometry.tooth_limits`.
    """
    rb, a2, a_top, _ = tooth_limits(GearPairGeometry.from_params(gear), member, tooth_model)
    return rb * (math.sin(a_top) + (a2 - a_top) * math.cos(a_top))


def max_crack_depth(gear, member: str, angle: float, tooth_model: str) -> float:
    """Largest crack length the model represents: the tip on the centre line, h_0 / sin(nu) [m]."""
    return root_half_thickness(gear, member, tooth_model) / math.sin(angle)


def crack_tip_height(gear, crack, tooth_model: str) -> float:
    """h_q = h_0 - q sin(nu): distance of the crack tip from the tooth centre line [m]."""
    return root_half_thickness(gear, crack.member, tooth_model) - crack.depth * math.sin(crack.angle)


def check_crack(gear, crack, tooth_model: str, label: str = "gear.crack") -> None:
    """Refuse a crack the model cannot represent (one-line :class:`ParameterError`).

    The tooth index must be below the member's tooth count, the crack tip must not pass
    the tooth centre line (depth <= :func:`max_crack_depth`), and its radial reach q cos(nu)
    must stay within the rim, short of the bore (:func:`root_point_radius` - bore radius): at a
    small angle a long crack would otherwise run through the gear body.
    """
    z = teeth_of(gear, crack.member)
    if crack.tooth >= z:
        raise ParameterError(f"{label}.tooth = {crack.tooth!r}: must be in 0 ... {z - 1} "
                             f"(the {crack.member} has {z} teeth)")
    q_max = max_crack_depth(gear, crack.member, crack.angle, tooth_model)
    if crack.depth > q_max:
        raise ParameterError(
            f"{label}.depth = {crack.depth!r} m: must be <= {q_max:.6g} m at "
            f"angle_deg = {math.degrees(crack.angle):.6g} (crack tip on the tooth centre line, "
            f"h_0 / sin(nu), h_0 = {root_half_thickness(gear, crack.member, tooth_model):.6g} m; "
            "deeper cracks are not modelled)")
    rim = root_point_radius(gear, crack.member, tooth_model) - getattr(gear, f"bore_radius_{crack.member}")
    if crack.depth * math.cos(crack.angle) >= rim:
        raise ParameterError(
            f"{label}.depth = {crack.depth!r} m at angle_deg = {math.degrees(crack.angle):.6g}: the crack "
            f"reaches q cos(nu) = {crack.depth * math.cos(crack.angle) * 1e3:.4g} mm towards the centre, "
            f"through the {crack.member}'s rim ({rim * 1e3:.4g} mm from the root point to the bore): the "
            f"gear body would be cut; must be < {rim / math.cos(crack.angle):.6g} m at this angle")


def root_point_radius(gear, member: str, tooth_model: str) -> float:
    """Radius of the root point where the crack starts [m]: the base circle for ``"base"``, the
    root circle for ``"root"`` (:mod:`exudyn_gearbox.physics.mesh_stiffness`'s cantilevers)."""
    geom = GearPairGeometry.from_params(gear)
    pick = GearPairGeometry._pick
    if tooth_model == "base":
        return pick(member, geom.base_radius_pinion, geom.base_radius_gear)
    return pick(member, geom.root_radius_pinion, geom.root_radius_gear)
