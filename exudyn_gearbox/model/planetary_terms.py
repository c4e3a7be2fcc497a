"""The nonlinear parts of a planetary stage in the carrier frame (issue 26, docs/planetary.md,
"Time-varying meshes" and "Hertz bearings"): potential-energy meshes and ball bearings, built
from the kernels every other model uses (:mod:`exudyn_gearbox.model.forces`,
:mod:`exudyn_gearbox.model.defect_forces`); nothing here is compiled.

* **Meshes** (``mesh_model = "pem"``): each sun-planet and ring-planet mesh is the train's mesh
  term (:func:`~exudyn_gearbox.model.gearbox.gear_mesh`) with its own data. The kernel's
  deflection ``R_pin th_pin - R_ge th_ge - d . u_pin + d . u_ge - e_t`` takes the physical
  deflection of the stage's mesh (the tooth compression, > 0 loaded) with signed levers: for
  the sun mesh the sun as the "pinion", d = -d_s (the force on the sun), R_pin = lever of the
  sun, R_ge = -(lever of the planet) as :func:`~exudyn_gearbox.model.planetary.mesh_geometry`
  gives them; for the ring mesh the ring as the "pinion", d = d_r (the force on the ring),
  R_pin = -(lever of the ring), R_ge = -(lever of the planet). Delta a comes from the two
  centres through the coupling kernel with the line of centres at psi_n (each body's centre as
  both its support points: the bodies are planar, so the misalignment is 0), the stiffness
  from the external table (sun, planet) or the internal one (planet, ring) at that Delta a.
* **Mesh phases**: planet n's sun mesh runs -s z_s psi_n / 2 pi mesh cycles from planet 1's,
  its ring mesh +s z_r psi_n / 2 pi (s the sense of the sun's rotation relative to the carrier;
  Parker & Lin 2004): not reduced mod 1, so that the pair numbering of each mesh counts the
  same sun teeth (a cracked sun tooth meets each planet in turn). Each ring mesh runs
  gamma_rs ahead of its planet's sun mesh
  (:func:`~exudyn_gearbox.model.planetary_physics.ring_sun_phase`).
* **Hertz bearings**: a member's bearing is today's bearing seen from the carrier frame: inner
  ring on the member, outer ring on the housing, its resonator on the outer ring, each a point
  mass with x and y (the resonator too: a housing direction turns in the carrier frame, so a
  resonator on one direction would be time-varying); every support isotropic (refused
  otherwise). The balls turn at the cage speed relative to the carrier, w_cage - Omega. A
  planet's bearing: inner ring on the pin (a point of the carrier body, ElementBlock links),
  outer ring in the planet's bore; its balls turn at the cage speed of an outer ring turning at
  the planet's speed relative to the carrier (the pin at rest), w_o (1 + d cos a / D) / 2.
  Spalls: a race turning at w relative to the carrier frame is the kernel's race turning with
  ``ring_speed`` w (the housing's at -Omega, the pin's at 0).
"""

from __future__ import annotations

import math

import numpy as np

from exudyn_gearbox.errors import ParameterError
from exudyn_gearbox.model.components import Channel, Component, Dof, ElementBlock, ForceTerm, LinearLink, Node
from exudyn_gearbox.model.defect_forces import defect_data
from exudyn_gearbox.model.forces import BEARING_AUX, BEARING_LAYOUT, bearing_data
from exudyn_gearbox.model.gearbox import gear_mesh
from exudyn_gearbox.physics.bearing_defects import LOCATION_CODE

__all__ = ["ROTATING", "frame_blocks", "member_bearing", "pin_block", "planet_bearing", "stage_mesh",
           "stationary_damper"]

ROTATING = np.array([[0.0, -1.0], [1.0, 0.0]])
"""z x (.) in the plane: the matrix of the Coriolis and circulatory terms."""
MESH_SPAN = 1.0
"""[m] The span the coupling kernel divides support differences by: any positive value (each
body's two support points coincide, the misalignment is 0)."""


def frame_blocks(label: str, dofs: tuple[str, str], mass: float, omega: float,
                 damping_to_ground: float) -> list[ElementBlock]:
    """The carrier-frame terms of a point of ``mass`` [kg] on the DOFs ``dofs`` (x, y) at frame
    speed ``omega`` [rad/s]: Coriolis (gyroscopic 2 m ROTATING at spin omega), centripetal
    -m omega^2 I and the circulatory c omega ROTATING of its dampers to ground (c [N s/m],
    their force -c times the absolute velocity). None at standstill."""
    if omega == 0.0:
        return []
    k = -mass * omega ** 2 * np.eye(2) + damping_to_ground * omega * ROTATING
    return [ElementBlock(f"frame_{label}", tuple(dofs), stiffness=k, gyroscopic=2.0 * mass * ROTATING,
                         spin_speed=omega, group="frame")]


def stationary_damper(label: str, dofs_a: tuple[str, str], dofs_b: tuple[str, str], damping: float,
                      omega: float) -> list[ElementBlock]:
    """The circulatory stiffness c omega [[J, -J], [-J, J]] (J = :data:`ROTATING`) of an isotropic
    damper c [N s/m] that does not turn with the carrier, between two points measured in the
    carrier frame (DOFs ``dofs_a``, ``dofs_b``): its force -c times the absolute rate of their
    relative displacement r, -c (r' + omega J r). The paper's dampers of a member's bearing (to
    the member's body, the resonator's) are of this kind; a damper that turns with the carrier
    (a planet's bearing) acts on r' alone. None at standstill or without damping."""
    if omega == 0.0 or damping == 0.0:
        return []
    k = damping * omega * np.block([[ROTATING, -ROTATING], [-ROTATING, ROTATING]])
    return [ElementBlock(f"circulatory_{label}", tuple(dofs_a) + tuple(dofs_b), stiffness=k, group="frame")]


def stage_mesh(kind: str, name: str, member: str, planet: str, geo: dict, psi: float, table,
               k_mean: float, damping: float, values: dict, phase0: float, contact_loss: bool,
               crack: dict | None = None) -> Component:
    """The mesh term of the ``kind`` ("sun" or "ring") mesh ``name`` between the member body
    ``member`` and the planet body ``planet`` (DOF labels) at the angle ``psi`` [rad]: ``geo``
    the mesh's line of action and levers (:func:`~exudyn_gearbox.model.planetary.mesh_geometry`),
    ``table`` its stiffness table, ``k_mean`` [N/m] its mean stiffness (the static start's
    stand-in), ``damping`` c_t [N s/m], ``values`` the header values the meshes of a stage
    share (frequency, centre distance, teeth, base pitch), ``phase0`` [mesh cycles] (module
    docstring); ``crack`` the blocks of a cracked sun tooth (:func:`~exudyn_gearbox.model.gearbox.gear_mesh`)."""
    d = geo["d"]
    if kind == "sun":  # the sun as the kernel's pinion: the force on it is -F d_s
        loa, r_pin, r_ge = -d, geo["member_lever"], geo["planet_lever"]
    else:  # the ring as the pinion: the force on it is +F d_r; the deflection is minus the block's
        loa, r_pin, r_ge = d, -geo["member_lever"], -geo["planet_lever"]
    angle = -psi  # the kernel turns the centres by this angle: the line of centres (to the planet) on +x
    header = dict(values, phase0=phase0, base_radius_pinion=r_pin, base_radius_gear=r_ge, damping=damping,
                  contact_loss=1.0 if contact_loss else 0.0, span=MESH_SPAN, y_only=0.0, gear_stations=0.0,
                  centres_cos=math.cos(angle), centres_sin=math.sin(angle), loa_x=float(loa[0]),
                  loa_y=float(loa[1]), te_mean=0.0, te_amplitude=0.0, te_phase=0.0, backlash=0.0, runout=0.0,
                  eccentricity_pinion=0.0, eccentricity_gear=0.0, runout_phase_pinion=0.0, runout_phase_gear=0.0)
    own = ((f"x_{member}", f"y_{member}"),) * 2
    other = ((f"x_{planet}", f"y_{planet}"),) * 2
    return gear_mesh(member, planet, own, other, header, table.kernel_data(), k_mean, crack=crack, name=name,
                     suffix=name[len("mesh"):], contact_set=False)


def pin_block(name: str, point: tuple[str, str], carrier: str, centre_radius: float, psi: float,
              stiffness: float, damping: float) -> ElementBlock:
    """An isotropic spring k [N/m] and damper c [N s/m] between the point ``point`` (its x, y
    DOFs) and the pin at R_c (cos psi, sin psi) on the carrier body ``carrier``: K = k B^T B,
    C = c B^T B over (x, y, x_c, y_c, theta_c), B the point's displacement relative to the pin,
    (x - x_c + R_c sin psi theta_c, y - y_c - R_c cos psi theta_c). The damper turns with the
    carrier (it acts on B's rate)."""
    b = np.array([[1.0, 0.0, -1.0, 0.0, centre_radius * math.sin(psi)],
                  [0.0, 1.0, 0.0, -1.0, -centre_radius * math.cos(psi)]])
    btb = b.T @ b
    return ElementBlock(name, tuple(point) + (f"x_{carrier}", f"y_{carrier}", f"theta_{carrier}"),
                        stiffness=stiffness * btb, damping=damping * btb if damping else None, group="shaft")


def _isotropic(where: str, b, *pairs: tuple[str, str]) -> None:
    """Refuse a support whose x and y values differ: in the carrier frame it would turn."""
    for kx, ky in pairs:
        if getattr(b, kx) != getattr(b, ky):
            raise ParameterError(f"{where}.{kx} = {getattr(b, kx):g} != {ky} = {getattr(b, ky):g}: the bearings of "
                                 "a planetary stage are modelled in the frame that turns with the carrier, where a "
                                 "support that differs in x and y would change with time: give both the same value")


def _contact_term(label: str, suffix: str, where: str, b, k_re: float, cage_speed: float, race_speeds: dict,
                  dofs: tuple[str, str, str, str], duration: float) -> ForceTerm:
    """The ball-contact term ``bearing_<label>`` of bearing ``b`` (channels ``F_x<suffix>``,
    ``F_y<suffix>``) with its cage at ``cage_speed``
    [rad/s] relative to the carrier frame; a spall on the race ``"inner"`` / ``"outer"`` turns at
    ``race_speeds[race]`` [rad/s] relative to that frame (module docstring)."""
    if b.cage_slip:
        raise ParameterError(f"{where}.cage_slip = {b.cage_slip:g}: cage slip is not built for the bearings of "
                             "planetary stages yet (give 0)")
    if b.defect is None:
        kernel, reference = "exudyn_gearbox.model.forces:bearing_contact_term", \
            "exudyn_gearbox.model.equations:bearing_term_reference"
        layout, data = BEARING_LAYOUT, bearing_data(b, k_re, cage_speed)
        zone = None
    else:
        if b.defect.location not in race_speeds:
            raise ParameterError(f"{where}.defect.location = {b.defect.location!r}: a ball spall is not built for "
                                 "the bearings of planetary stages yet (a race spall: 'inner' or 'outer')")
        kernel = "exudyn_gearbox.model.defect_forces:defective_bearing_contact_term"
        reference = "exudyn_gearbox.model.defect_forces:defective_bearing_term_reference"
        layout, data = defect_data(b, k_re, cage_speed, 0.0, 0.0, duration)
        data = data.copy()
        data[layout.offset("defect_location")] = LOCATION_CODE["inner"]  # a race turning at ring_speed
        data[layout.offset("ring_speed")] = race_speeds[b.defect.location]
        zone = "exudyn_gearbox.model.defect_forces:defect_zone_mask"
    return ForceTerm(name=f"bearing_{label}", kernel=kernel, dofs=dofs, layout=layout, data=data,
                     aux=tuple(Channel(f"{a}{suffix}", "N", f"ball-contact force of bearing {label}, {a[-1]} "
                                       "(carrier frame, on the outer ring)", "aux", f"{a}{suffix}")
                               for a in BEARING_AUX),
                     reference=reference, gap_pairs=((dofs[0], dofs[2]), (dofs[1], dofs[3])), zone_kernel=zone)


def _point(dof_x: str, dof_y: str, text: str) -> tuple[Dof, Dof]:
    return (Dof(dof_x, "translation", f"{text}, x (carrier frame)"),
            Dof(dof_y, "translation", f"{text}, y (carrier frame)"))


def member_bearing(label: str, where: str, b, body: str, k_re: float, cage_speed_abs: float, member_speed: float,
                   omega: float, duration: float) -> Component:
    """A member's ball bearing in the carrier frame (module docstring): ``label`` its DOF suffix,
    ``b`` its :class:`~exudyn_gearbox.parameters.bearings.BearingParams`, ``body`` the member's
    body label, ``k_re`` [N/m^1.5], ``cage_speed_abs`` the cage's absolute angular speed
    [rad/s] (signed), ``member_speed`` the member's [rad/s] (signed), ``omega`` the carrier's."""
    _isotropic(where, b, ("stiffness_inner_x", "stiffness_inner_y"), ("stiffness_outer_x", "stiffness_outer_y"),
               ("damping_inner_x", "damping_inner_y"), ("damping_outer_x", "damping_outer_y"))
    j = label
    xs, ys, xp, yp, xr, yr = f"x_s{j}", f"y_s{j}", f"x_p{j}", f"y_p{j}", f"x_r{j}", f"y_r{j}"
    term = _contact_term(j, j, where, b, k_re, cage_speed_abs - omega,
                         {"inner": member_speed - omega, "outer": -omega}, (xs, ys, xp, yp), duration)
    links = []
    for q in ("x", "y"):
        links += [LinearLink(f"k_s{q}{j}", f"{q}_s{j}", f"{q}_{body}", b.stiffness_inner_x, b.damping_inner_x, "shaft"),
                  LinearLink(f"k_p{q}{j}", f"{q}_p{j}", None, b.stiffness_outer_x, b.damping_outer_x),
                  LinearLink(f"k_r{q}{j}", f"{q}_r{j}", f"{q}_p{j}", b.stiffness_resonator, b.damping_resonator)]
    blocks = (frame_blocks(f"s{j}", (xs, ys), b.mass_inner, omega, 0.0)
              + frame_blocks(f"p{j}", (xp, yp), b.mass_outer, omega, b.damping_outer_x)
              + frame_blocks(f"r{j}", (xr, yr), b.mass_resonator, omega, 0.0)
              + stationary_damper(f"s{j}", (xs, ys), (f"x_{body}", f"y_{body}"), b.damping_inner_x, omega)
              + stationary_damper(f"r{j}", (xr, yr), (xp, yp), b.damping_resonator, omega))
    return Component(
        name=f"bearing_{j}",
        dofs=_point(xs, ys, f"bearing {j} inner ring") + _point(xp, yp, f"bearing {j} outer ring")
        + _point(xr, yr, f"bearing {j} resonator"),
        nodes=(Node(f"ring_s{j}", "point2d", (xs, ys), b.mass_inner),
               Node(f"ring_p{j}", "point2d", (xp, yp), b.mass_outer),
               Node(f"resonator_r{j}", "point2d", (xr, yr), b.mass_resonator)),
        links=tuple(links), blocks=tuple(blocks), terms=(term,),
        channels=tuple(Channel(f"a_{q}_r{j}", "m/s^2", f"acceleration of bearing {j}'s resonator, {q} (carrier "
                               "frame)", "a", f"{q}_r{j}") for q in ("x", "y")),
        info={"bearing": b, "hertz_constant": k_re, "cage_speed": cage_speed_abs - omega, "resonator": (xr, yr),
              "shaft_speed_hz": abs(member_speed) / (2.0 * math.pi)})


def planet_bearing(label: str, where: str, b, planet: str, carrier: str, centre_radius: float, psi: float,
                   k_re: float, cage_speed: float, planet_speed: float, omega: float, duration: float) -> Component:
    """Planet ``planet``'s ball bearing on its pin at ``centre_radius`` [m], ``psi`` [rad] on the
    carrier body ``carrier`` (module docstring): ``cage_speed`` and ``planet_speed`` [rad/s]
    relative to the carrier."""
    _isotropic(where, b, ("stiffness_inner_x", "stiffness_inner_y"), ("stiffness_outer_x", "stiffness_outer_y"),
               ("damping_inner_x", "damping_inner_y"), ("damping_outer_x", "damping_outer_y"))
    j = label
    xs, ys, xp, yp = f"x_s_{j}", f"y_s_{j}", f"x_p_{j}", f"y_p_{j}"
    term = _contact_term(j, f"_{j}", where, b, k_re, cage_speed, {"inner": 0.0, "outer": planet_speed},
                         (xs, ys, xp, yp), duration)
    blocks = [pin_block(f"pin_{j}", (xs, ys), carrier, centre_radius, psi, b.stiffness_inner_x, b.damping_inner_x)]
    blocks += frame_blocks(f"s_{j}", (xs, ys), b.mass_inner, omega, 0.0)
    blocks += frame_blocks(f"p_{j}", (xp, yp), b.mass_outer, omega, 0.0)
    links = [LinearLink(f"k_p{q}_{j}", f"{q}_p_{j}", f"{q}_{planet}", b.stiffness_outer_x, b.damping_outer_x,
                        "shaft") for q in ("x", "y")]
    return Component(
        name=f"bearing_{j}",
        dofs=_point(xs, ys, f"bearing {j} inner ring (on the pin)") + _point(xp, yp, f"bearing {j} outer ring (in "
                                                                                  "the planet)"),
        nodes=(Node(f"ring_s{j}", "point2d", (xs, ys), b.mass_inner),
               Node(f"ring_p{j}", "point2d", (xp, yp), b.mass_outer)),
        links=tuple(links), blocks=tuple(blocks), terms=(term,),
        info={"bearing": b, "hertz_constant": k_re, "cage_speed": cage_speed,
              "shaft_speed_hz": abs(planet_speed) / (2.0 * math.pi)})  # the races' relative speed
