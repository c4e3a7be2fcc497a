"""Kinematics of a planetary stage (``docs/planetary.md``): speeds, radii, assembly, mesh phases.

Conventions: the stage's plane seen from +z, angles from +x towards +y, speeds signed (> 0
counterclockwise), the sun at the origin. Willis' equation of a stage with ring gear:
``(f_s - f_c) / (f_r - f_c) = -z_r / z_s`` (all speeds absolute, [Hz]); the planet turns
relative to the carrier at ``f_p - f_c = -(z_s / z_p) (f_s - f_c)``.

Assembly and phases follow Parker & Lin, "Mesh phasing relationships in planetary and
epicyclic gears", J. Mech. Des. 126 (2004) 365-370: planets at the angles psi_n (from planet 1)
can be assembled between a sun of z_s and a ring of z_r teeth iff ``(z_s + z_r) psi_n / 2 pi``
is an integer for every n (equally spaced: ``(z_s + z_r) / N`` an integer); the sun-planet
mesh of planet n then runs ``gamma_sn = z_s psi_n / 2 pi`` (mod 1) mesh cycles after planet
1's, the ring-planet mesh ``gamma_rn = -z_r psi_n / 2 pi`` (mod 1), and the two are equal
(mod 1) exactly when the planets assemble.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from fractions import Fraction

from exudyn_gearbox.parameters.pitch_geometry import base_radius, centre_distance, pitch_radius

#: |n - round(n)| below this counts as an integer in the assembly condition [-]: angles given
#: in decimal degrees (360/7 deg to 1e-12) leave 1e-12 of a tooth, far below any assembly error.
INTEGER_TOLERANCE = 1e-6


def assembly_refusal(z_sun: int, z_ring: int, angles: tuple[float, ...], equally_spaced: bool) -> str:
    """Why planets at ``angles`` [rad] cannot be assembled ("" if they can; Parker & Lin 2004)."""
    total = z_sun + z_ring
    n = len(angles)
    if equally_spaced:
        if total % n:
            return (f"{n} equally spaced planets cannot be assembled: (z_s + z_r) / N = ({z_sun} + {z_ring}) / {n} = "
                    f"{total / n:.6g} is not an integer (Parker & Lin 2004); choose teeth or angles_deg that assemble")
        return ""
    for i, psi in enumerate(angles[1:], start=2):
        count = total * (psi - angles[0]) / (2.0 * math.pi)
        if abs(count - round(count)) > INTEGER_TOLERANCE:
            return (f"planet {i} at {math.degrees(psi):.6g} deg cannot be assembled: (z_s + z_r) psi / 360 deg = "
                    f"{total} x {math.degrees(psi - angles[0]):.6g} / 360 = {count:.6g} is not an integer (Parker & "
                    f"Lin 2004); the positions that assemble are multiples of 360 / {total} = {360.0 / total:.6g} deg")
    return ""


def overlap_refusal(stage, sun) -> str:
    """Why neighbouring planets of ``stage`` collide ("" if their tip circles stay apart): the
    distance 2 R_c sin(dpsi / 2) of two neighbours' centres against twice the tip radius."""
    r_c = planet_centre_radius(stage, sun)
    p = stage.planet
    r_tip = pitch_radius(p.module, p.teeth) + p.addendum_coefficient * p.module
    angles = list(stage.angles)
    for i, a in enumerate(angles):
        b = angles[(i + 1) % len(angles)] + (2.0 * math.pi if i + 1 == len(angles) else 0.0)
        gap = 2.0 * r_c * math.sin(0.5 * (b - a))
        if gap <= 2.0 * r_tip:
            return (f"planets {i + 1} and {(i + 1) % len(angles) + 1} overlap: their centres are {gap * 1e3:.4g} mm "
                    f"apart, their tip circles {2e3 * r_tip:.4g} mm across (fewer planets or other angles)")
    return ""


def planet_centre_radius(stage, sun) -> float:
    """R_c [m]: the sun-planet operating centre distance m (z_s + z_p) / 2 (no profile shift)."""
    return centre_distance(stage.planet.module, sun.teeth, stage.planet.teeth)


@dataclass(frozen=True)
class StageGeometry:
    """The radii [m] and pressure angle [rad] of a stage (gears without profile shift)."""

    sun_base_radius: float
    ring_base_radius: float
    planet_base_radius: float
    sun_pitch_radius: float
    ring_pitch_radius: float
    planet_pitch_radius: float
    centre_radius: float
    pressure_angle: float


def stage_geometry(train, stage) -> StageGeometry:
    """The :class:`StageGeometry` of ``stage``."""
    from exudyn_gearbox.parameters.planetary import stage_gear

    sun, ring, p = stage_gear(train, stage, "sun"), stage_gear(train, stage, "ring"), stage.planet
    m, alpha = p.module, p.pressure_angle
    return StageGeometry(base_radius(m, sun.teeth, alpha), base_radius(m, ring.teeth, alpha),
                         base_radius(m, p.teeth, alpha), pitch_radius(m, sun.teeth), pitch_radius(m, ring.teeth),
                         pitch_radius(m, p.teeth), planet_centre_radius(stage, sun), alpha)


def member_speeds(z_sun: int, z_ring: int, input_member: str, input_speed: float, held: str) -> dict[str, float]:
    """Signed speeds [Hz] of ``"sun"``, ``"ring"``, ``"carrier"`` with ``held`` at rest and
    ``input_member`` at ``input_speed`` (Willis' equation, module docstring); a
    :class:`fractions.Fraction` ``input_speed`` gives exact ratios."""
    ratio = Fraction(-z_ring, z_sun)  # (f_s - f_c) = ratio (f_r - f_c); exact for a Fraction input_speed
    # unknowns f_s, f_r, f_c with one fixed to 0 and one given: solve the one left
    known = {held: 0 * input_speed, input_member: input_speed}
    if "carrier" not in known:
        f_s, f_r = known["sun"], known["ring"]
        f_c = (f_s - ratio * f_r) / (1.0 - ratio)
        return {"sun": f_s, "ring": f_r, "carrier": f_c}
    f_c = known["carrier"]
    if "sun" in known:
        return {"sun": known["sun"], "ring": f_c + (known["sun"] - f_c) / ratio, "carrier": f_c}
    return {"sun": f_c + ratio * (known["ring"] - f_c), "ring": known["ring"], "carrier": f_c}


def planet_speed(z_sun: int, z_planet: int, speeds: dict[str, float]) -> float:
    """Absolute signed planet speed f_p [Hz]: f_c - (z_s / z_p) (f_s - f_c)."""
    return speeds["carrier"] - z_sun / z_planet * (speeds["sun"] - speeds["carrier"])


def mesh_phases(z_sun: int, z_ring: int, angles: tuple[float, ...]) -> tuple[tuple[float, ...], tuple[float, ...]]:
    """(gamma_s, gamma_r): each planet's sun-planet and ring-planet mesh phase [mesh cycles, in
    [0, 1)] relative to planet 1's (Parker & Lin 2004; module docstring), psi from planet 1."""
    rel = [a - angles[0] for a in angles]
    gamma_s = tuple(_cycle_fraction(z_sun * psi / (2.0 * math.pi)) for psi in rel)
    gamma_r = tuple(_cycle_fraction(-z_ring * psi / (2.0 * math.pi)) for psi in rel)
    return gamma_s, gamma_r


def _cycle_fraction(cycles: float) -> float:
    """``cycles`` mod 1 in [0, 1), a value within :data:`INTEGER_TOLERANCE` of a whole number
    exactly 0 (z psi / 2 pi of angles in degrees lands 1e-15 below an integer)."""
    nearest = round(cycles)
    if abs(cycles - nearest) < INTEGER_TOLERANCE:
        return 0.0
    return cycles % 1.0


def stage_speeds(train, stage) -> dict[str, float]:
    """Signed speeds [Hz] of the stage's ``sun``, ``ring``, ``carrier`` and ``planet`` at the
    train's operating point (the member neither input nor load held; :func:`member_speeds`)."""
    from exudyn_gearbox.parameters.planetary import stage_gear

    op = train.operating
    role = stage.roles
    held = next(role[s] for s in role if s not in (op.input_shaft, op.load_shaft))
    z_s, z_r = stage_gear(train, stage, "sun").teeth, stage_gear(train, stage, "ring").teeth
    speeds = {k: float(v) for k, v in member_speeds(z_s, z_r, role[op.input_shaft], float(op.input_speed),
                                                    held).items()}
    return {**speeds, "planet": planet_speed(z_s, stage.planet.teeth, speeds)}


def stage_mesh_frequency(train, stage, speeds: dict | None = None) -> float:
    """f_m = z_r |f_r - f_c| [Hz] (the carrier relative to the ring, Parker & Lin; = z_s |f_s -
    f_c| by Willis' equation), of ``speeds`` (default :func:`stage_speeds`): the rate of every
    mesh of the stage in the carrier frame."""
    from exudyn_gearbox.parameters.planetary import stage_gear

    f = stage_speeds(train, stage) if speeds is None else speeds
    return stage_gear(train, stage, "ring").teeth * abs(f["ring"] - f["carrier"])


def stage_layout(train):
    """The :class:`~exudyn_gearbox.parameters.train_kinematics.ShaftLayout` of a train of one
    planetary stage: its members concentric at the origin, their speeds (Willis) and exact
    ratios to the input speed; the input shaft first, then the load shaft, then the held one."""
    from exudyn_gearbox.parameters.planetary import stage_gear
    from exudyn_gearbox.parameters.train_kinematics import ShaftLayout

    stage = train.planetary[0]
    op = train.operating
    role = stage.roles
    held = next(s for s in role if s not in (op.input_shaft, op.load_shaft))
    z_s, z_r = stage_gear(train, stage, "sun").teeth, stage_gear(train, stage, "ring").teeth
    ratios = member_speeds(z_s, z_r, role[op.input_shaft], Fraction(1), role[held])
    speeds = stage_speeds(train, stage)
    order = (op.input_shaft, op.load_shaft, held)
    return ShaftLayout(speeds={s: speeds[role[s]] for s in order}, ratios={s: ratios[role[s]] for s in order},
                       positions={s: (0.0, 0.0) for s in order}, incoming={}, order=order, loops=())


def stage_torques(train, load_torque: float | None = None) -> dict[str, float]:
    """Member shaft -> its mean external torque [N m] in a lossless stage: the load shaft
    ``load_torque`` (default the operating point's), the input shaft the one that balances it
    by power, T_load |f_load / f_in| (``operating.input_torque`` if given), the held member
    the reaction |T_in +- T_load| that makes the three torques sum to zero (signed)."""
    stage = train.planetary[0]
    op = train.operating
    t_load = float(op.load_torque if load_torque is None else load_torque)
    speeds = stage_speeds(train, stage)
    role = stage.roles
    f_in, f_load = speeds[role[op.input_shaft]], speeds[role[op.load_shaft]]
    t_in = float(op.input_torque) if op.input_torque is not None else t_load * abs(f_load / f_in)
    held = next(s for s in role if s not in (op.input_shaft, op.load_shaft))
    signed = t_in * math.copysign(1.0, f_in) - t_load * math.copysign(1.0, f_load)
    return {op.input_shaft: t_in, op.load_shaft: t_load, held: abs(signed)}


def sun_torque_sense(train, stage) -> float:
    """+1 when the external torque on the sun turns it counterclockwise, -1 clockwise: the
    flanks that the transmitted torque loads (docs/planetary.md, "Meshes"). The input member
    is driven in its sense of rotation, the load member braked against it, the held member
    carries the reaction (the three sum to zero); no load: the input's sense."""
    op = train.operating
    role = stage.roles
    speeds = stage_speeds(train, stage)
    torques = stage_torques(train)
    sense = {op.input_shaft: math.copysign(1.0, speeds[role[op.input_shaft]]),
             op.load_shaft: -math.copysign(1.0, speeds[role[op.load_shaft]])}
    held = next(s for s in role if s not in sense)
    signed = {s: torques[s] * sense[s] for s in sense}
    signed[held] = -sum(signed.values())
    value = signed[stage.sun]
    if value == 0.0:
        return sense[op.input_shaft] if op.input_shaft == stage.sun else 1.0
    return math.copysign(1.0, value)
