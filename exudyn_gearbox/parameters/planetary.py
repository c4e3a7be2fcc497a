"""Planetary stages of a gear train (issue 26, ``docs/planetary.md``): the ``[[planetary]]`` parts.

A stage names three shafts of the train, the sun, the ring and the carrier, and adds the
planets: ``planets`` equal planets (:class:`PlanetGear`), each on its pin on the carrier at the
planet-centre radius (the sun-planet operating centre distance, m (z_s + z_p) / 2 for gears
without profile shift), mounted by its bearing (:class:`PlanetBearing`), meshing with the sun
(external) and the ring (internal, the ring's gear ``internal = true``). The stage's two
meshes per planet take the train's ``[defaults.mesh]`` keys.

The checks of a stage against its train are :func:`check_planetary` (called by
:func:`~exudyn_gearbox.parameters.train_checks.check_train`): one line each, naming the part and
the numbers (``docs/planetary.md``, "Refusals"). The stage's kinematics (speeds, planet
angles, radii, mesh phases) are :mod:`~exudyn_gearbox.parameters.planetary_kinematics`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from exudyn_gearbox.errors import ParameterError
from exudyn_gearbox.parameters.bearings import BearingParams
from exudyn_gearbox.parameters.checks import (
    ANGLE,
    CRACK_ANGLE_MAX_DEG,
    PRESSURE_ANGLE_MAX_DEG,
    check_angle,
    check_finite,
    check_int_at_least,
    check_non_negative,
    check_positive,
    label_prefix,
)

PLANETARY_MESH_KEYS = ("mesh_model", "constant_mesh_stiffness", "mesh_damping_ratio", "mesh_geometry",
                       "tooth_model", "tooth_torsion", "contact_loss")
"""The ``[defaults.mesh]`` keys a planetary stage's meshes take (the others: not built yet)."""
PLANETARY_MESH_MODELS = ("constant", "pem")
"""The mesh models built for planetary meshes: constant stiffness (linear blocks), or the
potential-energy method (the sun-planet mesh external, the ring-planet mesh internal,
docs/planetary.md, "Time-varying meshes")."""
TOOTH_MODELS = ("root", "base")
"""The planets' and the sun's tooth cantilever of ``mesh_model = "pem"`` (as a train mesh's)."""
PLANET_BEARING_MODELS = ("spring", "hertz")
RESONATOR_KEYS = ("mass_resonator", "stiffness_resonator", "damping_resonator", "resonator_direction")
"""The keys of a ``[[bearings]]`` table a Hertz planet bearing does not take: it has no
resonator (its outer ring sits in the planet's bore, not in the housing)."""
ANGLE_TOLERANCE_DEG = 1e-9
"""Planet angles [deg] that differ from an assembling position by less than this are taken as
that position (the rounding of angles written in decimal degrees, 360/7 = 51.428571...)."""


@dataclass(frozen=True, kw_only=True)
class PlanetGear:
    """The planets' gear (``planet = {...}``): the keys of a train's gear without ``name``,
    ``shaft``, ``position``, ``internal`` (every planet of a stage is this gear). The gear keys
    it does not set come from ``[defaults.gear]``.

    Attributes
    ----------
    teeth : int
        z_p [-].
    mass, inertia : float
        Lumped mass [kg] and polar moment of inertia [kg m^2] of one planet (with its bearing's
        inner ring, if any).
    module, pressure_angle, face_width, young_modulus, poisson_ratio, addendum_coefficient, \
dedendum_coefficient, bore_radius
        As a train's gear ([m], [rad] (``pressure_angle_deg``), [m], [Pa], [-], [-], [-], [m]);
        module and pressure angle must equal the sun's and the ring's.
    """

    teeth: int
    mass: float
    inertia: float
    module: float
    pressure_angle: float = field(metadata=ANGLE)
    face_width: float
    young_modulus: float
    poisson_ratio: float
    addendum_coefficient: float
    dedendum_coefficient: float
    bore_radius: float
    _label: str = field(default="planet", repr=False, compare=False)

    def __post_init__(self) -> None:
        check_int_at_least(self, "teeth", 5)
        check_positive(self, "mass", "inertia", "module", "face_width", "young_modulus", "bore_radius")
        check_non_negative(self, "addendum_coefficient", "dedendum_coefficient")
        check_angle(self, "pressure_angle", 0.0, PRESSURE_ANGLE_MAX_DEG, low_open=True)


@dataclass(frozen=True, kw_only=True)
class PlanetBearing:
    """The bearing of each planet on its pin (``planet_bearing = {...}``).

    Attributes
    ----------
    model : str
        ``"spring"``: one isotropic linear spring and damper from the planet's centre to its
        pin (no rings, no resonator). ``"hertz"``: a ball bearing with the paper's ball contact
        (``params``): its inner ring on the pin, its outer ring in the planet's bore, each a
        lumped ring on isotropic springs (``stiffness_inner_*`` to the pin,
        ``stiffness_outer_*`` to the planet), no resonator (docs/planetary.md, "Hertz bearings").
    stiffness : float or None
        k_p [N/m], > 0 (``"spring"`` only).
    damping : float or None
        c_p [N s/m], >= 0 (``"spring"`` only).
    params : BearingParams or None
        The ball bearing (``"hertz"`` only): a ``[[bearings]]`` table's keys over
        ``[defaults.bearing]``, without the resonator's (:data:`RESONATOR_KEYS`).
    """

    model: str
    stiffness: float | None = None
    damping: float | None = None
    params: BearingParams | None = None
    _label: str = field(default="planet_bearing", repr=False, compare=False)

    def __post_init__(self) -> None:
        where = label_prefix(self)
        if self.model not in PLANET_BEARING_MODELS:
            raise ParameterError(f"{where}model = {self.model!r}: must be 'spring' (one isotropic linear spring "
                                 "and damper from the planet to its pin) or 'hertz' (a ball bearing)")
        if self.model == "spring":
            for key in ("stiffness", "damping"):
                if getattr(self, key) is None:
                    raise ParameterError(f"{where}{key}: required with model = 'spring' ([N/m], [N s/m])")
            check_positive(self, "stiffness")
            check_non_negative(self, "damping")
            if self.params is not None:
                raise ParameterError(f"{where}model = 'spring' takes stiffness and damping only")
        elif not isinstance(self.params, BearingParams):
            raise ParameterError(f"{where}model = 'hertz' needs the ball bearing's keys ([defaults.bearing])")
        elif self.stiffness is not None or self.damping is not None:
            raise ParameterError(f"{where}stiffness, damping: the keys of model = 'spring'; a 'hertz' planet "
                                 "bearing takes a bearing table's keys (stiffness_inner_x, ...)")


@dataclass(frozen=True, kw_only=True)
class SunCrack:
    """A root crack of one sun tooth (``sun_crack = {...}`` of a stage with ``mesh_model =
    "pem"``): the mesh-stiffness model of a cracked tooth (``docs/faults.md``) in the sun-planet
    meshes, which meet the tooth in turn.

    Attributes
    ----------
    tooth : int
        0-based sun tooth: tooth 0 is in the pair that enters planet 1's mesh in mesh cycle 0.
    depth : float
        Crack length q from the root point [m], >= 0 (0: healthy).
    angle : float
        Crack angle to the tooth centre line [rad] (``angle_deg`` in files), in (0, 90] deg.
    """

    tooth: int
    depth: float
    angle: float = field(metadata=ANGLE)
    _label: str = field(default="sun_crack", repr=False, compare=False)

    def __post_init__(self) -> None:
        check_int_at_least(self, "tooth", 0)
        check_non_negative(self, "depth")
        check_angle(self, "angle", 0.0, CRACK_ANGLE_MAX_DEG, low_open=True,
                    what=" (crack angle to the tooth centre line)")


@dataclass(frozen=True, kw_only=True)
class TrainPlanetary:
    """One planetary stage (``[[planetary]]``).

    Attributes
    ----------
    name : str
        Unique among the stages (channels of planet n of stage s: ``x_<s>_p<n>``, ...).
    sun, ring, carrier : str
        Names of three different shafts of the train: the sun's shaft carries one external
        gear, the ring's one gear with ``internal = true``, the carrier none of its own (its
        ``mass`` and ``inertia`` are the shaft's).
    planets : int
        N >= 2.
    angles_deg : tuple of float or None
        The planets' angles on the carrier [deg] from +x towards +y, in [0, 360), rising
        (first 0 by convention, not required); None: equally spaced, 360 n / N. Given in
        degrees because they are a list (``angles`` gives radians).
    planet : PlanetGear
    planet_bearing : PlanetBearing
    mesh_model, constant_mesh_stiffness, mesh_damping_ratio, mesh_geometry
        The stage's meshes (from ``[defaults.mesh]`` unless the stage's ``mesh`` table sets
        them): ``"constant"`` stiffness k [N/m]; the damping ratio [-] as a train mesh's;
        ``"consistent"`` geometry (the line of action from the pressure angle).
    tooth_model, tooth_torsion, contact_loss
        The meshes' tooth cantilever and torsion (``mesh_model = "pem"``) and tooth separation
        (``"pem"`` only), as a train mesh's.
    sensor_angle, sensor_half_width : float
        [rad] (``sensor_angle_deg``, ``sensor_half_width_deg`` in files, defaults 90 and 90): the
        position on the ring of the accelerometer of the channel ``sensor_<name>`` (the
        ring-planet mesh forces weighted by their transfer path to it, McFadden & Smith 1985),
        and the angular distance beyond which a planet's mesh adds nothing to it, in (0, 180]
        deg (docs/planetary.md, "Fixed-frame signals").
    sun_crack : SunCrack or None
        A cracked sun tooth (``mesh_model = "pem"`` only).
    defect_planet : int
        The planet (1 ... N) whose bearing has the Hertz planet bearing's ``defect`` (a spall);
        the other planets' bearings are healthy.
    """

    name: str
    sun: str
    ring: str
    carrier: str
    planets: int
    angles_deg: tuple[float, ...] | None = None
    planet: PlanetGear
    planet_bearing: PlanetBearing
    mesh_model: str = "constant"
    constant_mesh_stiffness: float | None = None
    mesh_damping_ratio: float = 0.0
    mesh_geometry: str = "consistent"
    tooth_model: str = "root"
    tooth_torsion: bool = True
    contact_loss: bool = False
    sensor_angle: float = field(default=0.5 * math.pi, metadata=ANGLE)
    sensor_half_width: float = field(default=0.5 * math.pi, metadata=ANGLE)
    sun_crack: SunCrack | None = None
    defect_planet: int = 1
    _label: str = field(default="planetary", repr=False, compare=False)

    def __post_init__(self) -> None:
        where = label_prefix(self)
        check_int_at_least(self, "planets", 2)
        if self.angles_deg is not None:
            angles = tuple(self.angles_deg)
            object.__setattr__(self, "angles_deg", angles)
            if len(angles) != self.planets:
                raise ParameterError(f"{where}angles_deg: {len(angles)} angles for planets = {self.planets}")
            for i, a in enumerate(angles):
                if not (isinstance(a, (int, float)) and math.isfinite(a) and 0.0 <= a < 360.0):
                    raise ParameterError(f"{where}angles_deg[{i}] = {a!r}: must be a number in [0, 360) deg")
            if any(b <= a for a, b in zip(angles, angles[1:])):
                raise ParameterError(f"{where}angles_deg = {list(angles)}: must rise (planets in order round the "
                                     "carrier)")
        if self.mesh_model not in PLANETARY_MESH_MODELS:
            raise ParameterError(f"{where}mesh_model = {self.mesh_model!r}: must be one of "
                                 f"{', '.join(repr(m) for m in PLANETARY_MESH_MODELS)}")
        if self.tooth_model not in TOOTH_MODELS:
            raise ParameterError(f"{where}tooth_model = {self.tooth_model!r}: must be one of "
                                 f"{', '.join(repr(m) for m in TOOTH_MODELS)}")
        for key in ("tooth_torsion", "contact_loss"):
            if not isinstance(getattr(self, key), bool):
                raise ParameterError(f"{where}{key} = {getattr(self, key)!r}: must be true or false")
        if self.mesh_model == "pem":
            pass  # constant_mesh_stiffness is the 'constant' model's (a train mesh's convention: kept, not read)
        elif self.contact_loss:
            raise ParameterError(f"{where}contact_loss = true: the constant-stiffness meshes of a stage are "
                                 "linear (no tooth separation): use mesh_model = 'pem'")
        elif self.constant_mesh_stiffness is None:
            raise ParameterError(f"{where}mesh_model = 'constant' needs {where}constant_mesh_stiffness [N/m] "
                                 "(or [defaults.mesh] constant_mesh_stiffness)")
        else:
            check_positive(self, "constant_mesh_stiffness")
        check_finite(self, "mesh_damping_ratio", "sensor_angle")
        if self.sun_crack is not None and self.mesh_model != "pem":
            raise ParameterError(f"{where}sun_crack: a cracked tooth changes the mesh stiffness of mesh_model = "
                                 f"'pem' (this stage's meshes are {self.mesh_model!r})")
        check_int_at_least(self, "defect_planet", 1)
        if self.defect_planet > self.planets:
            raise ParameterError(f"{where}defect_planet = {self.defect_planet}: must be in 1 ... {self.planets} "
                                 "(the planet whose bearing has the spall)")
        check_angle(self, "sensor_half_width", 0.0, 180.0, low_open=True)
        check_non_negative(self, "mesh_damping_ratio")
        if self.mesh_geometry != "consistent":
            raise ParameterError(f"{where}mesh_geometry = {self.mesh_geometry!r}: planetary meshes take the "
                                 "'consistent' geometry (the line of action from the pressure angle)")

    @property
    def roles(self) -> dict[str, str]:
        """Member shaft name -> its role, ``"sun"``, ``"ring"`` or ``"carrier"``."""
        return {self.sun: "sun", self.ring: "ring", self.carrier: "carrier"}

    @property
    def angles(self) -> tuple[float, ...]:
        """The planets' angles psi_n [rad] on the carrier (equally spaced if none are given)."""
        if self.angles_deg is None:
            return tuple(2.0 * math.pi * n / self.planets for n in range(self.planets))
        return tuple(math.radians(a) for a in self.angles_deg)


def check_planetary(train) -> None:
    """Refuse a stage that does not fit its train or cannot be built (one line, naming the part
    and the numbers): members that are not shafts of the train or not three different ones, a
    sun or ring shaft without its one gear, a ring gear not internal or an internal gear
    elsewhere, gears of different module or pressure angle, a ring whose teeth are not
    z_s + 2 z_p (no profile shift), planets that cannot be assembled at their angles
    (:func:`~exudyn_gearbox.parameters.planetary_kinematics.assembly_refusal`), planets whose
    tip circles intersect, a stage with no member held (the kinematics need one fixed member)."""
    from exudyn_gearbox.parameters.planetary_kinematics import assembly_refusal, overlap_refusal

    shafts = [s.name for s in train.shafts]
    rings = set()
    for p in train.planetary:
        where = f"planetary.{p.name}"
        for key in ("sun", "ring", "carrier"):
            if getattr(p, key) not in shafts:
                raise ParameterError(f"{where}.{key} = {getattr(p, key)!r}: no such shaft of the train "
                                     f"(shafts: {', '.join(shafts)})")
        if len({p.sun, p.ring, p.carrier}) != 3:
            raise ParameterError(f"{where}: sun, ring and carrier must be three different shafts "
                                 f"({p.sun!r}, {p.ring!r}, {p.carrier!r})")
        sun, ring = stage_gear(train, p, "sun"), stage_gear(train, p, "ring")
        if train.gears_on(p.carrier):
            raise ParameterError(f"{where}.carrier = {p.carrier!r}: the carrier carries no gear of its own "
                                 f"(gears on it: {', '.join(g.name for g in train.gears_on(p.carrier))})")
        if sun.internal:
            raise ParameterError(f"gears.{sun.name}.internal = true: the sun of {where} is an external gear")
        if not ring.internal:
            raise ParameterError(f"gears.{ring.name}: the ring of {where} needs internal = true")
        rings.add(ring.name)
        for key in ("module", "pressure_angle"):
            values = {g: getattr(x, key) for g, x in ((sun.name, sun), (ring.name, ring), ("planet", p.planet))}
            if len(set(values.values())) > 1:
                shown = ", ".join(f"{g} {math.degrees(v) if key == 'pressure_angle' else v:.6g}"
                                  for g, v in values.items())
                raise ParameterError(f"{where}: sun, ring and planets differ in {key} ({shown}); a stage's gears "
                                     "share module and pressure angle")
        z_s, z_r, z_p = sun.teeth, ring.teeth, p.planet.teeth
        if z_r != z_s + 2 * z_p:
            raise ParameterError(f"{where}: ring teeth {z_r} != sun {z_s} + 2 x planet {z_p} = {z_s + 2 * z_p} "
                                 "(concentric gears without profile shift; profile shift: not built yet)")
        for text in (assembly_refusal(z_s, z_r, p.angles, p.angles_deg is None), overlap_refusal(p, sun)):
            if text:
                raise ParameterError(f"{where}: {text}")
        held = [m for m in (p.sun, p.ring, p.carrier) if m not in (train.operating.input_shaft,
                                                                   train.operating.load_shaft)]
        if len(held) != 1:
            raise ParameterError(f"{where}: the input and load shafts ({train.operating.input_shaft!r}, "
                                 f"{train.operating.load_shaft!r}) must be two of its members (sun, ring, carrier)")
        if not train.shaft(held[0]).torsional_support_stiffness:
            raise ParameterError(f"shafts.{held[0]}: the member of {where} that is neither input nor load is held "
                                 "in the housing: give it torsional_support_stiffness > 0 [N m/rad]")
    for g in train.gears:
        if g.internal and g.name not in rings:
            raise ParameterError(f"gears.{g.name}.internal = true: an internal gear is built only as the ring of a "
                                 "[[planetary]] stage")


def stage_gear(train, stage: TrainPlanetary, member: str):
    """The one gear on the ``member`` (``"sun"``, ``"ring"``) shaft of ``stage``."""
    shaft = getattr(stage, member)
    on = train.gears_on(shaft)
    if len(on) != 1:
        raise ParameterError(f"planetary.{stage.name}.{member} = {shaft!r}: the {member} shaft carries one gear, "
                             f"the {member} ({len(on)} on it)")
    return on[0]


def stage_pair(train, stage: TrainPlanetary, kind: str):
    """Today's :class:`~exudyn_gearbox.parameters.core.GearParams` of a ``"sun"`` (sun as the
    pinion, the planet as the gear: the external pair) or ``"ring"`` (the planet as the pinion,
    the ring as the gear: the internal pair of
    :func:`~exudyn_gearbox.physics.internal_mesh_table.build_internal_mesh_table`) mesh of
    ``stage``: what the mesh-stiffness tables and the pair geometry take. No transmission error,
    mesh phase 0 (each planet's phase is its term's, docs/planetary.md, "Time-varying meshes").
    The gears of a stage with ``mesh_model = "pem"`` share face width, material and rack
    profile (refused otherwise, one line), as the gears of a train's mesh."""
    from exudyn_gearbox.parameters.core import GearParams
    from exudyn_gearbox.parameters.train_checks import PAIR_KEYS

    member = stage_gear(train, stage, kind)
    planet = stage.planet
    for key in PAIR_KEYS:
        if getattr(member, key) != getattr(planet, key):
            raise ParameterError(f"planetary.{stage.name}: the {kind} ({member.name!r}) and the planets differ in "
                                 f"{key} ({getattr(member, key)!r} and {getattr(planet, key)!r}); the gears of a "
                                 "stage with mesh_model = 'pem' share module, pressure angle, face width, material "
                                 "and rack profile")
    values = {key: getattr(planet, key) for key in PAIR_KEYS}
    pinion, gear = (member, planet) if kind == "sun" else (planet, member)
    for key in ("teeth", "bore_radius", "mass", "inertia"):
        values[f"{key}_pinion"], values[f"{key}_gear"] = getattr(pinion, key), getattr(gear, key)
    crack = None
    if kind == "sun" and stage.sun_crack is not None and stage.sun_crack.depth > 0.0:
        from exudyn_gearbox.parameters.core import ToothCrack

        c = stage.sun_crack
        crack = ToothCrack(member="pinion", tooth=c.tooth, depth=c.depth, angle=c.angle,
                           _label=f"planetary.{stage.name}.sun_crack")
    return GearParams(**values, te_mean=0.0, te_amplitude=0.0, te_phase=0.0, mesh_phase=0.0,
                      mesh_damping_ratio=stage.mesh_damping_ratio, crack=crack,
                      _label=f"planetary.{stage.name}.{kind}_mesh")
