"""Geometry of an internal spur gear pair: an external pinion (the planet) in a ring gear.

Conventions (``docs/mesh_stiffness.md``, "Internal gears"): the pair is described by a
:class:`~exudyn_gearbox.parameters.core.GearParams` whose *pinion* is the external planet
(z1 = ``teeth_pinion``) and whose *gear* is the ring (z2 = ``teeth_gear`` > z1, internal
teeth); standard teeth, no profile shift, both cut to the same basic rack. SI units.

* Radii: r = m z / 2, r_b = r cos(alpha); planet tip r_a1 = r1 + h_a, root r_f1 = r1 - h_f;
  ring tip r_a2 = r2 - h_a (inside), root r_f2 = r2 + h_f (outside).
* Centre distance a = r2 - r1 = m (z2 - z1) / 2; operating pressure angle
  alpha' = arccos((r_b2 - r_b1) / a') at a' = a + Delta a (ISO 21771; a cos(alpha) = r_b2 - r_b1).
* Line of action: tangent to both base circles on the same side; its tangency points T1
  (planet) and T2 (ring) are a' sin(alpha') = sqrt(a'^2 - (r_b2 - r_b1)^2) apart, with T1
  between T2 and the contacts. A contact at roll angles rho_1 (planet flank) and rho_2 (ring
  flank) therefore has r_b2 rho_2 - r_b1 rho_1 = a' sin(alpha'): both rolls grow together,
  the planet from root to tip, the ring from its tip (inner) to its root (outer).
* Contact: rho_1 <= rho_1,max = tan(alpha_a1) (planet tip) and rho_2 >= rho_2,tip = tan(alpha_a2)
  (ring tip), i.e. rho_1 >= rho_1,min = (r_b2 rho_2,tip - a' sin alpha') / r_b1.
* Contact ratio eps = [sqrt(r_a1^2 - r_b1^2) - sqrt(r_a2^2 - r_b2^2) + a' sin(alpha')] / p_b
  (ISO 21771:2007 with z2 and the ring radii negative; Niemann & Winter).

This is the external pair's operating geometry with r_b1 replaced by -r_b1 (and the base
radius sum by r_b2 - r_b1): :func:`~exudyn_gearbox.physics.gear_geometry.operating_geometry`,
the compiled coding, is called so, and the mesh-stiffness table stores the signed radius
(:mod:`~exudyn_gearbox.physics.internal_mesh_table`).

The ring tooth is the tooth space of an external gear with z2 teeth: its half angle at
radius r is beta(r) = pi / (2 z2) - inv(alpha) + inv(alpha_r), alpha_r = arccos(r_b2 / r),
growing with r (thicker at the root).

References
----------
.. [1] ISO 21771:2007, Gears - Cylindrical involute gears and gear pairs - Concepts and geometry.
.. [2] Stock Drive Products / Sterling Instrument, Elements of Metric Gear Technology (D785),
   section 5.2, "Internal gears", Eq. 5-6 to 5-8 (trochoid interference).
.. [3] F. L. Litvin, A. Fuentes, Gear Geometry and Applied Theory, 2nd ed., 2004 (undercut,
   interference of internal gears).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from exudyn_gearbox.errors import ParameterError
from exudyn_gearbox.parameters.core import GearParams
from exudyn_gearbox.parameters.pitch_geometry import base_radius, pitch_radius
from exudyn_gearbox.physics.gear_geometry import PairDimensions, involute, operating_geometry

__all__ = ["InternalPairGeometry", "check_internal_pair", "internal_pair_limits"]


@dataclass(frozen=True)
class InternalPairGeometry(PairDimensions):
    """Geometry of a standard internal spur pair (planet = pinion, ring = gear), SI units.

    Attribute names follow :class:`~exudyn_gearbox.physics.gear_geometry.GearPairGeometry`;
    all radii are positive; ``addendum_radius_gear`` (r2 - h_a) < ``root_radius_gear``
    (r2 + h_f); ``center_distance`` a = r2 - r1.
    """

    @classmethod
    def from_params(cls, gear: GearParams) -> InternalPairGeometry:
        """Geometry of the planet (``teeth_pinion``) in the ring (``teeth_gear``).

        Raises
        ------
        ParameterError
            If ``teeth_gear`` <= ``teeth_pinion`` (no internal pair).
        """
        m, alpha = float(gear.module), float(gear.pressure_angle)
        z1, z2 = int(gear.teeth_pinion), int(gear.teeth_gear)
        if not z2 > z1:
            raise ParameterError(f"gear.teeth_gear = {z2}: the ring of an internal pair needs more "
                                 f"teeth than the planet (gear.teeth_pinion = {z1})")
        r1, r2 = pitch_radius(m, z1), pitch_radius(m, z2)
        ha, hf = gear.addendum_coefficient * m, gear.dedendum_coefficient * m
        return cls(module=m, teeth_pinion=z1, teeth_gear=z2, pressure_angle=alpha,
                   pitch_radius_pinion=r1, pitch_radius_gear=r2,
                   base_radius_pinion=base_radius(m, z1, alpha),
                   base_radius_gear=base_radius(m, z2, alpha),
                   addendum_radius_pinion=r1 + ha, addendum_radius_gear=r2 - ha,
                   root_radius_pinion=r1 - hf, root_radius_gear=r2 + hf,
                   center_distance=0.5 * m * (z2 - z1), base_pitch=math.pi * m * math.cos(alpha))

    # ------------------------------------------------------------------ radii and angles
    @property
    def table_base_radius_pinion(self) -> float:
        """-r_b1 [m]: the signed planet base radius of the table header and the compiled geometry."""
        return -self.base_radius_pinion

    @property
    def base_radius_difference(self) -> float:
        """r_b2 - r_b1 = a cos(alpha) [m] (the header's ``base_radius_sum`` of an internal pair)."""
        return self.base_radius_gear - self.base_radius_pinion

    def half_tooth_angle_base(self, member: str) -> float:
        """Half tooth angle at the base circle [rad]: planet pi/(2 z1) + inv(alpha); ring
        gamma = pi/(2 z2) - inv(alpha) (the ring's beta(r) extended to r = r_b2)."""
        if member == "pinion":
            return math.pi / (2.0 * self.teeth_pinion) + involute(self.pressure_angle)
        if member == "gear":
            return math.pi / (2.0 * self.teeth_gear) - involute(self.pressure_angle)
        raise ValueError(f"member = {member!r}: must be 'pinion' or 'gear'")

    def ring_half_angle(self, radius: float) -> float:
        """Half angle beta(r) of the ring tooth at radius r >= r_b2 [rad] (grows with r)."""
        return (self.half_tooth_angle_base("gear")
                + involute(math.acos(min(1.0, self.base_radius_gear / radius))))

    def tip_roll(self, member: str) -> float:
        """Roll angle at the tip circle tan(alpha_a) [rad]: planet r_a1, ring r_a2 (inner)."""
        ra = self._pick(member, self.addendum_radius_pinion, self.addendum_radius_gear)
        rb = self._pick(member, self.base_radius_pinion, self.base_radius_gear)
        return math.sqrt(max(ra * ra - rb * rb, 0.0)) / rb

    def root_roll_gear(self) -> float:
        """Roll angle of the ring's involute at its root circle r_f2 [rad]."""
        return math.sqrt((self.root_radius_gear / self.base_radius_gear) ** 2 - 1.0)

    # ------------------------------------------------------------------ operating geometry
    def _operating(self, delta_a: float) -> tuple[float, float, float]:
        """(a' sin alpha' [m], rho_1,min [rad], alpha' [rad]) by the compiled coding's plain
        function with the signed planet radius; NaN when a' <= 0."""
        if not self.center_distance + delta_a > 0.0:
            return math.nan, math.nan, math.nan
        return operating_geometry.py_func(self.center_distance, self.base_radius_difference,
                                          self.table_base_radius_pinion, self.base_radius_gear,
                                          self.tip_roll("gear"), delta_a)

    def line_of_action_length(self, delta_a: float = 0.0) -> float:
        """T1 T2 = a' sin(alpha') = sqrt(a'^2 - (r_b2 - r_b1)^2) [m]."""
        return self._operating(delta_a)[0]

    def operating_pressure_angle(self, delta_a: float = 0.0) -> float:
        """alpha' = arccos((r_b2 - r_b1) / (a + Delta a)) [rad]."""
        return self._operating(delta_a)[2]

    def start_roll_pinion(self, delta_a: float = 0.0) -> float:
        """Planet roll at the start of contact (ring tip), (r_b2 rho_2,tip - a' sin alpha') / r_b1 [rad]."""
        return self._operating(delta_a)[1]

    def gear_roll(self, roll_pinion: float, delta_a: float = 0.0) -> float:
        """Ring roll rho_2 = (a' sin alpha' + r_b1 rho_1) / r_b2 of the contact at planet roll rho_1 [rad]."""
        return ((self.line_of_action_length(delta_a) + self.base_radius_pinion * roll_pinion)
                / self.base_radius_gear)

    def contact_ratio(self, delta_a: float = 0.0) -> float:
        """eps = [sqrt(r_a1^2 - r_b1^2) - sqrt(r_a2^2 - r_b2^2) + a' sin(alpha')] / p_b [-]."""
        rb1, rb2 = self.base_radius_pinion, self.base_radius_gear
        return ((rb1 * self.tip_roll("pinion") - rb2 * self.tip_roll("gear")
                 + self.line_of_action_length(delta_a)) / self.base_pitch)

    def path_of_contact(self, delta_a: float = 0.0) -> float:
        """Length of the path of contact g_alpha = eps p_b [m]: from the ring tip's to the planet
        tip's intersection with the line of action."""
        return self.contact_ratio(delta_a) * self.base_pitch


def internal_pair_limits(gear: GearParams, geometry: InternalPairGeometry | None = None) -> dict:
    """The numbers behind :func:`check_internal_pair` (never raises for them).

    Returns
    -------
    dict
        ``ring_tip_over_base_m`` r_a2 - r_b2 [m]; ``ring_min_teeth`` 2 h_a*/(1 - cos alpha) [-];
        ``start_roll_length_m`` T1 A = r_b2 tan(alpha_a2) - a sin(alpha') (start of contact from
        the planet's tangency point; < 0: involute interference) [m]; ``involute_margin``
        z1/z2 - (1 - tan(alpha_a2)/tan(alpha')) [-] (same sign); ``trochoid_margin``
        theta_1 z1/z2 + inv(alpha') - inv(alpha_a2) - theta_2 [rad] (< 0: trochoid
        interference, SDP/SI D785 Eq. 5-6); ``ring_tip_thickness_m`` 2 r_a2 beta(r_a2),
        ``planet_tip_thickness_m`` [m]; ``ring_root_space_half_angle`` pi/(2 z2) + inv(alpha) -
        inv(alpha_f2) [rad] (the space of the ring at its root circle; <= 0: the involute
        flanks cross before the root circle); ``ring_end_roll`` and ``ring_root_roll``: the
        ring roll at the end of contact and at r_f2 [rad].
    """
    geom = InternalPairGeometry.from_params(gear) if geometry is None else geometry
    alpha, ha = geom.pressure_angle, gear.addendum_coefficient
    z1, z2 = geom.teeth_pinion, geom.teeth_gear
    a, ra1, ra2 = geom.center_distance, geom.addendum_radius_pinion, geom.addendum_radius_gear
    rb1, rb2 = geom.base_radius_pinion, geom.base_radius_gear
    alpha_w = geom.operating_pressure_angle()
    out = {"ring_tip_over_base_m": ra2 - rb2, "ring_min_teeth": 2.0 * ha / (1.0 - math.cos(alpha)),
           "planet_tip_thickness_m": 2.0 * ra1 * (geom.half_tooth_angle_base("pinion")
                                                  - involute(math.acos(rb1 / ra1)))}
    if ra2 <= rb2:   # the rest needs an involute at the ring tip
        return out
    alpha_a1, alpha_a2 = math.acos(rb1 / ra1), math.acos(rb2 / ra2)
    out["start_roll_length_m"] = rb2 * math.tan(alpha_a2) - geom.line_of_action_length()
    out["involute_margin"] = z1 / z2 - (1.0 - math.tan(alpha_a2) / math.tan(alpha_w))
    c1 = (ra2 * ra2 - ra1 * ra1 - a * a) / (2.0 * a * ra1)
    c2 = (a * a + ra2 * ra2 - ra1 * ra1) / (2.0 * a * ra2)
    if abs(c1) <= 1.0 and abs(c2) <= 1.0:   # the tip circles cross
        theta1 = math.acos(c1) + involute(alpha_a1) - involute(alpha_w)
        theta2 = math.acos(c2)
        out["trochoid_margin"] = theta1 * z1 / z2 + involute(alpha_w) - involute(alpha_a2) - theta2
    else:
        out["trochoid_margin"] = math.nan
    out["ring_tip_thickness_m"] = 2.0 * ra2 * geom.ring_half_angle(ra2)
    out["ring_root_space_half_angle"] = (math.pi / (2.0 * z2) + involute(alpha)
                                         - involute(math.acos(rb2 / geom.root_radius_gear)))
    out["ring_end_roll"] = geom.gear_roll(geom.tip_roll("pinion"))
    out["ring_root_roll"] = geom.root_roll_gear()
    return out


def check_internal_pair(gear: GearParams, geometry: InternalPairGeometry | None = None) -> list[str]:
    """Refuse internal pairs the involute formulas and the tooth model cannot represent.

    Refused (:class:`~exudyn_gearbox.errors.ParameterError`, one line naming the parameter,
    the bound and the value), in this order: the ring not larger than the planet; the ring's
    tip circle on or inside its base circle (no involute there: z2 > 2 h_a*/(1 - cos alpha));
    an undercut planet (z1 < 2 h_a*/sin^2 alpha, as for external gears); involute
    interference (contact would start below the planet's base circle:
    z1/z2 < 1 - tan(alpha_a2)/tan(alpha')); trochoid interference of the planet tip with the
    ring tooth when the tooth numbers are close (SDP/SI D785 Eq. 5-6); a pointed planet or
    ring tip; a ring whose tooth spaces close before the root circle; the planet bore outside
    the Sainsot fit (h_f in [1.4, 7]). Radial-assembly ("trimming") interference is not
    checked: planets are assembled axially.

    Returns
    -------
    list of str
        Warnings, one line each: the planet's theta_f outside [0.02, 0.18] rad (as
        :func:`~exudyn_gearbox.physics.validity.check_gear_pair` warns for external pinions).
    """
    from exudyn_gearbox.physics.validity import SAINSOT_HF_RANGE, undercut_min_teeth

    geom = InternalPairGeometry.from_params(gear) if geometry is None else geometry
    v = internal_pair_limits(gear, geom)
    z1, z2 = geom.teeth_pinion, geom.teeth_gear
    alpha_deg, ha = math.degrees(geom.pressure_angle), gear.addendum_coefficient
    where = f"(ring {z2}, planet {z1} teeth, pressure angle {alpha_deg:g} deg, addendum_coefficient {ha:g})"
    if not v["ring_tip_over_base_m"] > 0.0:
        raise ParameterError(
            f"gear.teeth_gear = {z2}: the ring's tip circle r_a2 = {geom.addendum_radius_gear * 1e3:.5g} mm "
            f"lies inside its base circle r_b2 = {geom.base_radius_gear * 1e3:.5g} mm, where it has no "
            f"involute; it needs z2 > 2 h_a*/(1 - cos alpha) = {v['ring_min_teeth']:.3f} {where}")
    z_min = undercut_min_teeth(ha, geom.pressure_angle)
    if z1 < z_min:
        raise ParameterError(
            f"gear.teeth_pinion = {z1}: the planet tooth is undercut by the generating rack; it needs "
            f"at least {math.ceil(z_min)} teeth (z_min = 2 h_a*/sin^2(alpha) = {z_min:.3f}) {where}")
    if v["start_roll_length_m"] < 0.0:
        raise ParameterError(
            f"gear.teeth_pinion = {z1}: involute interference: the ring tip meets the line of action "
            f"{-v['start_roll_length_m'] * 1e3:.4g} mm before the planet's base circle; needs "
            f"z1/z2 >= 1 - tan(alpha_a2)/tan(alpha') = {z1 / z2 - v['involute_margin']:.4f}, "
            f"z1/z2 = {z1 / z2:.4f} {where}")
    if not v["trochoid_margin"] >= 0.0:   # NaN (tip circles do not cross) is refused too
        raise ParameterError(
            f"gear.teeth_gear = {z2}: trochoid interference: the planet tip cuts the ring tooth "
            f"leaving the mesh (z2 - z1 = {z2 - z1} is too small; margin theta_1 z1/z2 + inv(alpha') "
            f"- inv(alpha_a2) - theta_2 = {v['trochoid_margin']:.4g} rad, must be >= 0; "
            f"SDP/SI D785 Eq. 5-6) {where}")
    for name, key in (("planet", "planet_tip_thickness_m"), ("ring", "ring_tip_thickness_m")):
        if not v[key] > 0.0:
            raise ParameterError(f"gear.addendum_coefficient = {ha:g}: the {name} tooth is pointed: tip "
                                 f"thickness {v[key] * 1e3:.4g} mm, must be > 0 {where}")
    if not v["ring_root_space_half_angle"] > 0.0:
        raise ParameterError(
            f"gear.dedendum_coefficient = {gear.dedendum_coefficient:g}: the ring's involute tooth "
            f"spaces close before its root circle r_f2 = {geom.root_radius_gear * 1e3:.5g} mm "
            f"(space half angle {v['ring_root_space_half_angle']:.4g} rad, must be > 0) {where}")
    if not v["ring_end_roll"] < v["ring_root_roll"]:
        raise ParameterError(
            f"gear.dedendum_coefficient = {gear.dedendum_coefficient:g}: contact reaches the ring's "
            f"root circle (end roll {v['ring_end_roll']:.4f} >= root roll {v['ring_root_roll']:.4f}) {where}")
    lo, hi = SAINSOT_HF_RANGE
    h_f = geom.root_radius_pinion / gear.bore_radius_pinion
    if not lo <= h_f <= hi:
        rf = geom.root_radius_pinion
        raise ParameterError(
            f"gear.bore_radius_pinion = {gear.bore_radius_pinion:g} m: the planet's h_f = r_f / r_int "
            f"= {h_f:.4g} is outside {lo:g} <= h_f <= {hi:g} (Sainsot fit); the planet bore radius must "
            f"lie in [{rf / hi * 1e3:.4g}, {rf / lo * 1e3:.4g}] mm")
    from exudyn_gearbox.physics.gear_geometry import root_half_angle
    from exudyn_gearbox.physics.validity import SAINSOT_THETA_F_RANGE

    theta_f = root_half_angle(gear, "pinion")
    t_lo, t_hi = SAINSOT_THETA_F_RANGE
    if not t_lo <= theta_f <= t_hi:
        return [f"gear.teeth_pinion = {z1}: the planet's theta_f = {theta_f:.4f} rad is outside "
                f"[{t_lo:g}, {t_hi:g}] rad, where the Sainsot fillet fit is used here (a project choice; "
                "docs/mesh_stiffness.md, section 10)"]
    return []
