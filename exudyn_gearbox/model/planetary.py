"""A train of planetary stages as linear components in the carrier frame (issue 26, docs/planetary.md).

Every body is planar: x, y and a rotation theta (counterclockwise, the train's frame seen from
+z, not mirrored: the parallel trains' mirrored frame is theirs alone). The translations of all
bodies are measured in the frame that turns with the stage's carrier at its nominal speed
Omega = 2 pi f_c (at standstill, ``carrier_speed_hz = 0``, the fixed frame); each rotation DOF
is the deviation of the body's angle from its nominal one (a scalar, the same in either frame).

* Each member (sun, ring, carrier shaft): one ``rigid2d`` body ``<shaft>`` (``x_<shaft>``,
  ``y_<shaft>``, ``theta_<shaft>``) carrying its gear and its own ``mass`` / ``inertia``; its
  ``model = "spring"`` bearings (links to ground on x and y), its torsional support (a link to
  ground on theta), the drive rotor on the input shaft and the load rotor on the load shaft
  (today's rotor components and torsion links).
* Each planet n (1-based) of stage s: a body ``<s>_p<n>`` at psi_n on the carrier, on its pin at
  the planet-centre radius R_c by its bearing: an :class:`ElementBlock` K = k B^T B, C = c B^T B
  over (x_n, y_n, x_c, y_c, theta_c), B the pin's relative displacement
  (x_n - x_c + R_c sin psi theta_c, y_n - y_c - R_c cos psi theta_c).
* Each mesh (sun-planet external, ring-planet internal): with ``mesh_model = "constant"`` a
  block K = k w w^T, C = c w w^T over the two bodies, w the gradient of the mesh deflection
  delta = d . (u_a - u_b) + theta_a (rho_a x d) - theta_b (rho_b x d), d the line of action
  (docs/planetary.md, "Meshes"), rho the vector from each centre to the pitch point; with
  ``"pem"`` the train's mesh term with signed levers and the internal table
  (:func:`~exudyn_gearbox.model.planetary_terms.stage_mesh`).
* Hertz bearings on members and planets: :mod:`~exudyn_gearbox.model.planetary_terms`.
* At speed (Omega != 0): per body of mass m, the Coriolis block 2 m Omega [[0, -1], [1, 0]] on
  its (x, y) (an ElementBlock's gyroscopic matrix at spin speed Omega), the centripetal
  stiffness -m Omega^2 I, the circulatory stiffness c Omega [[0, -1], [1, 0]] of each damper to
  ground on a translation (its force is -c times the absolute velocity), and the constant
  centrifugal load m Omega^2 R_c (cos psi_n, sin psi_n) on each planet, and the geometric
  stiffness R_c F_0 of that load's reaction F_0 on the pin on the carrier's rotation (the pin's
  force turns with the carrier; without it the free rotation of the carrier would come out
  unstable at speed: docs/planetary.md, "The carrier frame").

With constant meshes and spring bearings everything is linear: the system has no force term,
and its modes need no static equilibrium. Derived physics (tables, Hertz constants, the drive
trim): :mod:`~exudyn_gearbox.model.planetary_physics`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from functools import cached_property

import numpy as np

from exudyn_gearbox.errors import ParameterError
from exudyn_gearbox.model.components import Channel, Component, Dof, ElementBlock, LinearLink, Node, assemble
from exudyn_gearbox.model.gearbox import rotor_inertia
from exudyn_gearbox.model.system import GearboxSystem
from exudyn_gearbox.model.train_components import TrainSwitches
from exudyn_gearbox.model.planetary_physics import drive_trim, planetary_physics
from exudyn_gearbox.model.planetary_terms import frame_blocks, member_bearing, pin_block, planet_bearing, stage_mesh
from exudyn_gearbox.parameters.planetary import stage_gear
from exudyn_gearbox.parameters.planetary_kinematics import (
    mesh_phases,
    stage_geometry,
    stage_mesh_frequency,
    stage_speeds,
    stage_torques,
    sun_torque_sense,
)

__all__ = ["PlanetarySystem", "build_planetary_system", "planetary_components", "mesh_geometry"]

TIME_GRID = 1000
"""Points per mesh period on which :meth:`PlanetarySystem.equilibrium_time` looks [-]: 1e-3
of a mesh cycle, against contact zones of 0.3-0.7 cycles."""
TRANSLATION_TOLERANCE = 1e-6
"""A mode whose central members carry less than this share of its energy in translation is
rotational (or a planet mode), in rotation translational [-]: Lin & Parker's classes hold
exactly in the symmetric system, so the shares outside the class are round-off (1e-12 here)."""


def _body(label: str, name: str, mass: float, inertia: float) -> Component:
    th, x, y = f"theta_{label}", f"x_{label}", f"y_{label}"
    return Component(name=name, dofs=(Dof(x, "translation", f"{name} centre, x (carrier frame)"),
                                      Dof(y, "translation", f"{name} centre, y (carrier frame)"),
                                      Dof(th, "rotation", f"{name} rotation")),
                     nodes=(Node(name, "rigid2d", (x, y, th), mass, inertia),))


def mesh_geometry(kind: str, psi: float, geo, sense: float = 1.0) -> dict:
    """The line of action d, the pitch point P and the levers rho x d [m] of the member (body
    a) and the planet (body b, at R_c (cos psi, sin psi)) of a stage's ``"sun"`` or ``"ring"``
    mesh of the planet at ``psi`` [rad].

    ``sense`` +1: the external torque on the sun is counterclockwise (the sun drives
    counterclockwise, Lin & Parker's example): the tooth force on the planet from the sun is
    along d_s = cos(alpha) t + sin(alpha) e (e = (cos psi, sin psi), t = z x e), the force on
    the ring from the planet along d_r = -cos(alpha) t + sin(alpha) e (the planet's two
    tangential forces balance its moment, the internal mesh's radial force pushes the ring
    out): Lin & Parker's psi_sn = psi - alpha_s, psi_rn = psi + alpha_r. ``sense`` -1: the
    other flanks, the tangential parts reversed (docs/planetary.md, "Meshes")."""
    e = np.array([math.cos(psi), math.sin(psi)])
    t = np.array([-e[1], e[0]])
    c, s = sense * math.cos(geo.pressure_angle), math.sin(geo.pressure_angle)
    planet = geo.centre_radius * e
    if kind == "sun":
        d = c * t + s * e  # the force on the planet (the driven body) from the sun
        pitch = geo.sun_pitch_radius * e
    else:
        d = -c * t + s * e  # the force on the ring from the planet
        pitch = geo.ring_pitch_radius * e
    cross = lambda r: float(r[0] * d[1] - r[1] * d[0])  # noqa: E731 - (rho x d)_z
    return {"d": d, "pitch": pitch, "member_lever": cross(pitch), "planet_lever": cross(pitch - planet)}


def _mesh_block(name: str, member: str, planet: str, g: dict, k: float, c: float) -> ElementBlock:
    """K = k w w^T over (x_m, y_m, theta_m, x_p, y_p, theta_p): delta = d.(u_m - u_p) +
    lever_m theta_m - lever_p theta_p for the ring mesh (force on the ring along d), and the
    same with the roles of the sun and the planet as the sun drives (force on the planet along
    d: delta = d.(u_s - u_p) + ...). Both: the relative displacement of the contact points
    along d, so one expression."""
    d = g["d"]
    w = np.array([d[0], d[1], g["member_lever"], -d[0], -d[1], -g["planet_lever"]])
    dofs = tuple(f"{q}_{member}" for q in ("x", "y", "theta")) + tuple(f"{q}_{planet}" for q in ("x", "y", "theta"))
    outer = np.outer(w, w)
    return ElementBlock(name, dofs, stiffness=k * outer, damping=(c * outer) if c else None, group="mesh")


def _equivalent_inertia(j_a: float, r_a: float, j_b: float, r_b: float) -> float:
    """The pair's equivalent mass J_a J_b / (J_a r_b^2 + J_b r_a^2) [kg] (today's mesh damping)."""
    return j_a * j_b / (j_a * r_b ** 2 + j_b * r_a ** 2)


def _member_parts(train, stage, derived: dict, speeds: dict, torques: dict, omega: float):
    """(parts, links, blocks, inertias by shaft) of the stage's members: their bodies, bearings,
    torsional supports, drive and load rotors and carrier-frame terms (module docstring)."""
    from exudyn_gearbox.physics.bearing import cage_angular_speed

    op = train.operating
    parts: list[Component] = []
    links, blocks, inertias = [], [], {}
    for s in train.shafts:
        gears = train.gears_on(s.name)
        mass = (s.mass or 0.0) + sum(g.mass for g in gears)
        inertia = (s.inertia or 0.0) + sum(g.inertia for g in gears)
        if mass <= 0.0 or inertia <= 0.0:
            raise ParameterError(f"shafts.{s.name}: a planetary member needs a mass and an inertia (its gear's or "
                                 "the shaft's own mass and inertia)")
        inertias[s.name] = inertia
        parts.append(_body(s.name, f"body_{s.name}", mass, inertia))
        f_member = _speed(speeds, stage, s.name)
        c_ground = 0.0
        for b in train.bearings_on(s.name):
            if b.model == "spring":
                for q in ("x", "y"):
                    links.append(LinearLink(f"k_{q}{b.label}", f"{q}_{s.name}", None, b.stiffness, b.damping))
                c_ground += b.damping
            elif b.model == "hertz":
                parts.append(member_bearing(b.label, f"bearings.{b.label}", b.params, s.name,
                                            derived["hertz_constants"][b.label],
                                            cage_angular_speed(b.params, f_member), 2.0 * math.pi * f_member, omega,
                                            derived["duration_s"]))
            else:
                raise ParameterError(f"bearings.{b.label}.model = {b.model!r}: the members of a planetary stage are "
                                     "built on model = 'spring' or 'hertz' bearings")
        if s.torsional_support_stiffness is not None:
            links.append(LinearLink(f"k_t_{s.name}", f"theta_{s.name}", None, s.torsional_support_stiffness,
                                    s.torsional_support_damping or 0.0))
        blocks += frame_blocks(s.name, (f"x_{s.name}", f"y_{s.name}"), mass, omega, c_ground)
        for side, shaft in (("drive", op.input_shaft), ("load", op.load_shaft)):
            if s.name != shaft:
                continue
            rotor = s.rotor(side)
            label = f"{s.name}_{side}"
            torque = torques[shaft] if side == "drive" else -op.load_torque
            sense = math.copysign(1.0, _speed(speeds, stage, shaft))  # the torque drives / brakes the motion
            torque = torque * sense + (derived.get("drive_trim", 0.0) if side == "drive" else 0.0)
            parts.append(rotor_inertia(label, rotor["inertia"], torque, f"shaft {s.name}: {side} rotation"))
            links.append(LinearLink(f"k_{label}", f"theta_{label}", f"theta_{s.name}", rotor["torsional_stiffness"],
                                    rotor["torsional_damping"], "shaft"))
    return parts, links, blocks, inertias


def _mesh_values(train, stage, speeds: dict, geo) -> dict:
    """The header values every time-varying mesh of the stage shares (frequency, centre
    distance, the sun's teeth and base pitch, the feedback gain)."""
    z_s = stage_gear(train, stage, "sun").teeth
    return {"mesh_frequency": stage_mesh_frequency(train, stage, speeds), "center_distance": geo.centre_radius,
            "feedback_gain": float(train.feedback_gain), "backlash_slope": 2.0 * math.sin(geo.pressure_angle),
            "teeth_pinion": float(z_s), "teeth_gear": float(stage.planet.teeth),
            "base_pitch": 2.0 * math.pi * geo.sun_base_radius / z_s}


def planetary_components(train, carrier_speed_hz: float | None = None, derived: dict | None = None) -> list[Component]:
    """The component list of a train of planetary stages (module docstring) in the frame of
    its (first) stage's carrier turning at ``carrier_speed_hz`` [Hz] (None: the operating
    point's carrier speed; 0: standstill); ``derived`` its :func:`planetary_physics` (None:
    computed here)."""
    from exudyn_gearbox.physics.bearing import cage_angular_speed

    if len(train.planetary) != 1:
        raise ParameterError(f"planetary: a train of {len(train.planetary)} planetary stages is not built yet "
                             "(one stage)")
    stage = train.planetary[0]
    derived = planetary_physics(train) if derived is None else derived
    geo = stage_geometry(train, stage)
    speeds = stage_speeds(train, stage)
    torques = stage_torques(train)
    f_c = speeds["carrier"] if carrier_speed_hz is None else float(carrier_speed_hz)
    omega = 2.0 * math.pi * f_c
    parts, links, blocks, inertias = _member_parts(train, stage, derived, speeds, torques, omega)
    loads = []
    p = stage.planet
    bearing = stage.planet_bearing
    sun_gear, ring_gear = stage_gear(train, stage, "sun"), stage_gear(train, stage, "ring")
    gamma_s, gamma_r = mesh_phases(sun_gear.teeth, ring_gear.teeth, stage.angles)
    pem = derived["meshes"]
    k_of = {kind: (pem[kind]["k_mean"] if pem else stage.constant_mesh_stiffness) for kind in ("sun", "ring")}
    damping = {kind: 2.0 * stage.mesh_damping_ratio * math.sqrt(k_of[kind] * _equivalent_inertia(
        inertias[getattr(stage, kind)], getattr(geo, f"{kind}_base_radius"), p.inertia, geo.planet_base_radius))
        for kind in ("sun", "ring")}
    values = _mesh_values(train, stage, speeds, geo) if pem else {}
    carrier = stage.carrier
    sense = sun_torque_sense(train, stage)
    s_rel = math.copysign(1.0, speeds["sun"] - speeds["carrier"])  # the sun's sense relative to the carrier
    f_rel = speeds["planet"] - speeds["carrier"]  # the planets' speed relative to the carrier [Hz]
    orbiting = p.mass  # the mass on each pin's radius R_c: the planet, and a Hertz bearing's rings
    if bearing.model == "hertz":
        orbiting += bearing.params.mass_inner + bearing.params.mass_outer
    for n, psi in enumerate(stage.angles, start=1):
        label = f"{stage.name}_p{n}"
        parts.append(_body(label, f"planet_{label}", p.mass, p.inertia))
        if bearing.model == "spring":
            blocks.append(pin_block(f"bearing_{label}", (f"x_{label}", f"y_{label}"), carrier, geo.centre_radius, psi,
                                    bearing.stiffness, bearing.damping))
        else:
            bp = bearing.params if n == stage.defect_planet else replace(bearing.params, defect=None)
            w_o = 2.0 * math.pi * f_rel  # the outer ring (in the planet) relative to the pin
            parts.append(planet_bearing(f"{stage.name}_p{n}", f"planetary.{stage.name}.planet_bearing", bp, label,
                                        carrier, geo.centre_radius, psi, derived["hertz_constants"]["planet"],
                                        w_o - cage_angular_speed(bp, f_rel), w_o, omega, derived["duration_s"]))
            loads += _centrifugal((f"x_s_{label}", f"y_s_{label}"), bp.mass_inner, omega, geo.centre_radius, psi)
            loads += _centrifugal((f"x_p_{label}", f"y_p_{label}"), bp.mass_outer, omega, geo.centre_radius, psi)
        for kind, member in (("sun", stage.sun), ("ring", stage.ring)):
            g = mesh_geometry(kind, psi, geo, sense)
            name = f"mesh_{stage.name}_{kind}{n}"
            if not pem:
                blocks.append(_mesh_block(name, member, label, g, stage.constant_mesh_stiffness, damping[kind]))
                continue
            z = sun_gear.teeth if kind == "sun" else -ring_gear.teeth
            phase0 = -s_rel * z * (psi - stage.angles[0]) / (2.0 * math.pi)
            if kind == "ring":  # the ring mesh runs gamma_rs ahead of the planet's own sun mesh
                phase0 += derived.get("ring_sun_phase", 0.0)
            parts.append(stage_mesh(kind, name, member, label, g, psi, pem[kind]["table"], pem[kind]["k_mean"],
                                    damping[kind], values, phase0, stage.contact_loss, pem[kind]["crack"]))
        blocks += frame_blocks(label, (f"x_{label}", f"y_{label}"), p.mass, omega, 0.0)
        if omega:  # the pin's centrifugal preload turns with the carrier: its moment's tangent
            preload = _pin_preload(stage, bearing, orbiting, omega, geo.centre_radius, f_c)
            blocks.append(ElementBlock(f"preload_{label}", (f"theta_{carrier}",),
                                       stiffness=np.array([[geo.centre_radius * preload]]), group="frame"))
            loads += _centrifugal((f"x_{label}", f"y_{label}"), p.mass, omega, geo.centre_radius, psi)
    info = {"planetary": stage.name, "carrier_speed_hz": f_c, "sun_torque_sense": sense,
            "mesh_phases": {"sun": gamma_s, "ring": gamma_r}, "mesh_model": stage.mesh_model,
            "ring_sun_phase": derived.get("ring_sun_phase", 0.0),
            "members": (stage.sun, stage.ring, stage.carrier),
            "planets": tuple(f"{stage.name}_p{n}" for n in range(1, stage.planets + 1))}
    parts.append(Component(name=f"stage_{stage.name}", links=tuple(links), blocks=tuple(blocks),
                           loads=tuple(loads), info=info))
    return parts


def _centrifugal(dofs: tuple[str, str], mass: float, omega: float, radius: float, psi: float) -> list:
    """The constant centrifugal load m omega^2 R (cos psi, sin psi) [N] of a point orbiting at R."""
    if omega == 0.0:
        return []
    f = mass * omega ** 2 * radius
    return [(dofs[0], f * math.cos(psi)), (dofs[1], f * math.sin(psi))]


def _pin_preload(stage, bearing, mass: float, omega: float, radius: float, f_c: float) -> float:
    """The static force F_0 [N] of a pin holding the orbiting ``mass`` [kg] against its
    centrifugal force at ``radius`` [m]: k m omega^2 R / (k - m omega^2) on a spring bearing of
    stiffness k (refused if k <= m omega^2); m omega^2 R on a Hertz bearing (its stretch, of the
    order of micrometres, changes F_0 by that over R, 1e-5)."""
    if bearing.model == "hertz":
        return mass * omega ** 2 * radius
    k_p = bearing.stiffness
    if k_p <= mass * omega ** 2:
        raise ParameterError(f"planetary.{stage.name}.planet_bearing.stiffness = {k_p:g} N/m: at the carrier "
                             f"speed {f_c:.4g} Hz it cannot hold a planet against its centrifugal force "
                             f"(needs > m Omega^2 = {mass * omega ** 2:.4g} N/m)")
    return k_p * mass * omega ** 2 * radius / (k_p - mass * omega ** 2)


def _speed(speeds: dict, stage, shaft: str) -> float:
    role = stage.roles[shaft]
    return speeds[role]


NOT_BUILT = ("planetary.stage.mesh_model = 'constant': the stage's meshes have constant stiffness, no "
             "mesh-stiffness table (mesh_model = 'pem' has one per mesh)")


class _NoMeshTable:
    """The mesh table of a planetary system with constant-stiffness meshes (linear blocks): it
    has none. What reads one (``info --mesh-stiffness``, a case of the paper's one-pair format)
    gets :data:`NOT_BUILT`."""

    def __getattr__(self, name: str):
        if name.startswith("__"):
            raise AttributeError(name)
        raise ParameterError(NOT_BUILT)


@dataclass(frozen=True, eq=False)
class PlanetarySystem(TrainSwitches, GearboxSystem):
    """The :class:`GearboxSystem` of a train of planetary stages (linear with constant meshes
    and spring bearings; with potential-energy meshes ``geometry`` and ``mesh_table`` are the
    sun-planet pair's, ``meshes`` both pairs' derived physics). ``carrier_speed_hz`` is the
    speed of the frame the model is written in."""

    carrier_speed_hz: float = 0.0
    speeds: dict | None = None
    meshes: dict | None = None
    drive_trim: float = 0.0  # [N m] on the drive rotor (:func:`drive_trim`)

    @property
    def stage(self):
        return self.params.planetary[0]

    @property
    def input_speed(self) -> float:
        return float(self.params.operating.input_speed)

    @property
    def output_speed(self) -> float:
        return abs(_speed(self.speeds, self.stage, self.params.operating.load_shaft))

    @property
    def mesh_frequency(self) -> float:
        """f_m [Hz] (:func:`~exudyn_gearbox.parameters.planetary_kinematics.stage_mesh_frequency`)."""
        return stage_mesh_frequency(self.params, self.stage, self.speeds)

    @cached_property
    def channels(self):
        """The assembly's channels (carrier frame), then the fixed-frame ones (source
        ``"fixed"``, :meth:`fixed_frame_row`): each member's Hertz bearing's resonator
        acceleration ``a_r<j>`` along its ``resonator_direction`` as an accelerometer on the
        housing measures it, and ``sensor_<stage>`` (docs/planetary.md, "Fixed-frame signals")."""
        fixed = [Channel(f"a_r{j}", "m/s^2", f"acceleration of bearing {j}'s resonator along {d} in the fixed frame "
                         "(an accelerometer on the housing)", "fixed", f"a_r{j}", ("rms", "spectrum") if i == 0 else ())
                 for i, (j, d) in enumerate(self._resonators.items())]
        stage = self.stage
        if any(t.name.startswith(f"mesh_{stage.name}_ring") for t in self.terms):
            fixed.append(Channel(f"sensor_{stage.name}", "N", "the ring-planet mesh forces weighted by their transfer "
                                 f"path to an accelerometer on the ring at {math.degrees(stage.sensor_angle):g} deg "
                                 "(McFadden & Smith 1985: a Hann window of each planet's angle from it, "
                                 f"{math.degrees(stage.sensor_half_width):g} deg half-width)",
                                 "fixed", f"sensor_{stage.name}"))
        return tuple(self.assembly.channels) + tuple(fixed)

    @cached_property
    def _resonators(self) -> dict:
        """Label -> resonator direction ("x" or "y") of each member's Hertz bearing."""
        return {b.label: b.resonator_direction for b in self.params.bearings if b.model == "hertz"}

    def fixed_frame_inputs(self, name: str) -> list[str]:
        """The carrier-frame channels the fixed-frame channel ``name`` is computed from."""
        if name.startswith("a_r") and name[len("a_r"):] in self._resonators:
            j = name[len("a_r"):]
            return [f"x_r{j}", f"y_r{j}", f"v_x_r{j}", f"v_y_r{j}", f"a_x_r{j}", f"a_y_r{j}"]
        if name == f"sensor_{self.stage.name}":
            return [f"mesh_force_{self.stage.name}_ring{n}" for n in range(1, self.stage.planets + 1)]
        raise KeyError(f"no fixed-frame channel {name!r}")

    def fixed_frame_row(self, name: str, time, channels: dict) -> np.ndarray:
        """The fixed-frame channel ``name`` at ``time`` [s] from the carrier-frame ``channels``
        (name -> row). A point of the carrier-frame coordinates r has the absolute acceleration
        R(Omega t) (r'' + 2 Omega J r' - Omega^2 r) (J = z x, the carrier's nominal angle
        Omega t, Omega = 2 pi carrier_speed_hz); ``a_r<j>`` is its component along the
        resonator's direction. ``sensor_<stage>`` is sum_n w(psi_n + Omega t - phi_s) F_rn(t)
        (McFadden & Smith 1985), phi_s the stage's sensor angle, w the Hann window
        (1 + cos(pi phi / beta)) / 2 for |phi| < beta (phi wrapped to (-pi, pi]), 0 beyond,
        beta the sensor's half-width: a planet adds its mesh force to the signal as it passes
        the sensor, so the signal is modulated at the planet-pass frequency and its harmonics."""
        t = np.asarray(time, dtype=float)
        omega = 2.0 * math.pi * self.carrier_speed_hz
        c, s = np.cos(omega * t), np.sin(omega * t)
        x = [np.asarray(channels[k], dtype=float) for k in self.fixed_frame_inputs(name)]
        if name.startswith("a_r"):
            rx, ry, vx, vy, ax, ay = x
            bx = ax - 2.0 * omega * vy - omega ** 2 * rx
            by = ay + 2.0 * omega * vx - omega ** 2 * ry
            direction = self._resonators[name[len("a_r"):]]
            return c * bx - s * by if direction == "x" else s * bx + c * by
        stage = self.stage
        out = np.zeros_like(t)
        beta = stage.sensor_half_width
        for psi, force in zip(stage.angles, x):
            phi = np.angle(np.exp(1j * (psi + omega * t - stage.sensor_angle)))
            out += np.where(np.abs(phi) < beta, 0.5 * (1.0 + np.cos(math.pi * phi / beta)), 0.0) * force
        return out

    def at_rest(self) -> PlanetarySystem:
        """The same system in the fixed frame at standstill (no carrier-frame terms)."""
        return build_planetary_system(self.params, carrier_speed_hz=0.0)

    # --- modes: Lin & Parker's classes -----------------------------------------------------
    def mode_groups(self) -> list[tuple[str, np.ndarray]]:
        """(label, DOF indices) of the groups a mode is described by: each member's
        translation and rotation, the planets' translations and rotations, the drive and load
        rotors, the Hertz bearings' rings and resonators."""
        ix = self.dofs.index
        out = []
        for m in self.stage_info["members"]:
            out.append((f"{m} translation", np.array([ix(f"x_{m}"), ix(f"y_{m}")])))
            out.append((f"{m} rotation", np.array([ix(f"theta_{m}")])))
        planets = self.stage_info["planets"]
        out.append(("planets translation", np.array([ix(f"{q}_{p}") for p in planets for q in ("x", "y")])))
        out.append(("planets rotation", np.array([ix(f"theta_{p}") for p in planets])))
        used = {int(i) for _, idx in out for i in idx}
        rotors = [i for i in range(self.n_dof) if i not in used and self.dofs.is_rotation(self.dof_names[i])]
        rings = [i for i in range(self.n_dof) if i not in used and i not in rotors]
        if rotors:
            out.append(("drive and load rotors", np.array(rotors)))
        if rings:
            out.append(("bearing rings and resonators", np.array(rings)))
        return out

    def mode_kind(self, shares: dict) -> str:
        """Lin & Parker's class of a mode from its energy shares: ``rotational`` (the central
        members do not translate), ``translational`` (they do not rotate), ``planet mode``
        (they do not move), else ``mixed`` (:data:`TRANSLATION_TOLERANCE`); ``drive or load rotor``
        for the near-zero modes of the tiny rotors (more than half their energy there)."""
        if shares.get("drive and load rotors", 0.0) > 0.5:
            return "drive or load rotor"
        members = self.stage_info["members"]
        moving = sum(shares.get(f"{m} translation", 0.0) for m in members)
        turning = sum(shares.get(f"{m} rotation", 0.0) for m in members)
        if moving < TRANSLATION_TOLERANCE and turning < TRANSLATION_TOLERANCE:
            return "planet mode"
        if moving < TRANSLATION_TOLERANCE:
            return "rotational"
        if turning < TRANSLATION_TOLERANCE:
            return "translational"
        return "mixed"

    @property
    def mesh_phases(self) -> dict:
        """{"sun": (gamma_s1, ...), "ring": (gamma_r1, ...)}: each planet's mesh phases [mesh
        cycles] relative to planet 1's (Parker & Lin 2004; docs/planetary.md, "Mesh phases")."""
        return dict(self.stage_info["mesh_phases"])

    @property
    def rotation_frame(self):
        """A speed or load profile's frame (:func:`~exudyn_gearbox.model.profile.rotation_frame`):
        refused, the carrier frame turns at a constant speed."""
        raise ParameterError("operating.speed_profile / load_profile: not built for planetary stages yet (the model "
                             "is written in the frame of a carrier turning at constant speed; docs/planetary.md)")

    free_rotation = True
    """The drive train of a stage turns freely (the held member's torsional support aside); in
    the carrier frame the pins' preload and the planets' centripetal terms leave that rotation a
    stiffness of the order of m Omega^2 R_c^2 (m Omega^2 / k_p), which the static solve must not
    take for a support (:func:`~exudyn_gearbox.model.linearization.solve_static_equilibrium`)."""

    def equilibrium_time(self) -> float:
        """The time [s] in the first mesh period at which every time-varying mesh of the stage
        is farthest from a jump of its stiffness (the smallest distance in mesh cycles, over the
        meshes, largest on a grid of :data:`TIME_GRID` points), where the static equilibrium and
        the linearisation start (:func:`~exudyn_gearbox.model.linearization.reference_time`): at
        a jump of one planet's mesh the contact set changes with Delta a, and the residual of the
        static solve is not smooth. Constant meshes: half a mesh period."""
        period = 1.0 / self.mesh_frequency
        if not self.meshes:
            return 0.5 * period
        phases = np.arange(TIME_GRID) / TIME_GRID
        worst = np.full(TIME_GRID, np.inf)
        for term in self.terms:
            if not term.kernel.endswith(":mesh_term"):
                continue
            kind = "sun" if "_sun" in term.name else "ring"
            jumps = np.asarray(self.meshes[kind]["table"].nominal_jump_phases, dtype=float) % 1.0
            offset = term.data[term.layout.offset("phase0")]
            phase = (phases + offset) % 1.0
            gap = np.abs(phase[:, None] - jumps[None, :])
            worst = np.minimum(worst, np.min(np.minimum(gap, 1.0 - gap), axis=1))
        return float(phases[int(np.argmax(worst))] * period)

    @cached_property
    def stage_info(self) -> dict:
        return next(c.info for c in self.components if "planetary" in c.info)


def build_planetary_system(train, components=None, duration: float = 0.0,
                           carrier_speed_hz: float | None = None) -> PlanetarySystem:
    """Assemble the model of a train of planetary stages (module docstring): ``components`` a
    list or a function ``(train, derived) -> list`` (default: :func:`planetary_components`),
    ``carrier_speed_hz`` the frame's speed (None: the operating point's; 0: standstill)."""
    stage = train.planetary[0]
    speeds = stage_speeds(train, stage)
    f_c = speeds["carrier"] if carrier_speed_hz is None else float(carrier_speed_hz)
    derived = planetary_physics(train, duration)
    if components is None:
        parts = planetary_components(train, f_c, derived)
    elif callable(components):
        parts = components(train, {"carrier_speed_hz": f_c, "speeds": speeds, **derived})
    else:
        parts = list(components)
    assembly = assemble(parts)
    if components is None and assembly.terms and f_c != 0.0:  # the drive trim (docs/planetary.md)
        untrimmed = _planetary_system(train, assembly, derived, f_c, speeds)
        derived = dict(derived, drive_trim=drive_trim(untrimmed))
        assembly = assemble(planetary_components(train, f_c, derived))
    return _planetary_system(train, assembly, derived, f_c, speeds)


def _planetary_system(train, assembly, derived: dict, f_c: float, speeds: dict) -> PlanetarySystem:
    stage = train.planetary[0]
    sun = derived["meshes"].get("sun")
    mesh_damping = 0.0
    if sun is not None:
        mesh_damping = next(t.data[t.layout.offset("damping")] for t in assembly.terms
                            if t.name == f"mesh_{stage.name}_sun1")
    return PlanetarySystem(params=train, assembly=assembly,
                           geometry=_NoMeshTable() if sun is None else sun["geometry"],
                           mesh_table=_NoMeshTable() if sun is None else sun["table"],
                           hertz_constants=tuple(derived["hertz_constants"].values()), mesh_damping=float(mesh_damping),
                           carrier_speed_hz=f_c, speeds=speeds, meshes=derived["meshes"],
                           drive_trim=float(derived.get("drive_trim", 0.0)))


def standstill(system):
    """``system`` at standstill: a planetary system rebuilt in the fixed frame; any other with
    the gyroscopic part of its element blocks off (spin speed 0): ``modes --speed-hz 0``."""
    if isinstance(system, PlanetarySystem):
        return system.at_rest()
    components = [replace(c, blocks=tuple(replace(b, spin_speed=0.0) for b in c.blocks)) for c in system.components]
    return replace(system, assembly=assemble(components))
