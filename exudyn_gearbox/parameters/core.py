"""Frozen parameter dataclasses of the gearbox model, all in SI units.

Every dataclass validates itself on construction and raises
:class:`~exudyn_gearbox.errors.ParameterError` naming the field and the allowed range.
Variants are made with :func:`dataclasses.replace` (which validates again).

The physical fields have no default values: the values live in the shipped sets only,
``printed`` (Tables 1 and 2 of the paper) and ``default`` (with the corrections of
``docs/model.md``), in ``sets/*.toml``, read by :mod:`exudyn_gearbox.parameters.loading`.
Build variants from a loaded set, e.g. ``replace(load_parameters("default").gear, module=3e-3)``.
The only defaults are bookkeeping (labels, names, sources) and the two optional values whose
absence has a meaning (``hertz_constant`` and ``input_torque``: None computes them).
All fields are keyword-only.

Angles are stored in radians; the fields marked with :data:`ANGLE` metadata are given in
degrees in TOML files and override paths, under the field name with ``_deg`` appended.

This package imports nothing from ``physics``, ``model`` or ``backends``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from exudyn_gearbox.errors import ParameterError
from exudyn_gearbox.parameters.options import ModelOptions
from exudyn_gearbox.parameters.output_table import OutputSettings

#: Field metadata of an angle: stored in radians, written in degrees under ``<name>_deg``.
ANGLE = {"angle": True}


def _check_positive(obj: object, *names: str) -> None:
    for name in names:
        value = getattr(obj, name)
        if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0):
            raise ParameterError(
                f"{_prefix(obj)}{name} = {value!r}: must be a finite number > 0"
            )


def _check_non_negative(obj: object, *names: str) -> None:
    for name in names:
        value = getattr(obj, name)
        if not (isinstance(value, (int, float)) and math.isfinite(value) and value >= 0):
            raise ParameterError(
                f"{_prefix(obj)}{name} = {value!r}: must be a finite number >= 0"
            )


def _check_finite(obj: object, *names: str) -> None:
    for name in names:
        value = getattr(obj, name)
        if not (isinstance(value, (int, float)) and math.isfinite(value)):
            raise ParameterError(f"{_prefix(obj)}{name} = {value!r}: must be a finite number")


def _check_int_at_least(obj: object, name: str, minimum: int) -> None:
    value = getattr(obj, name)
    if isinstance(value, bool) or not isinstance(value, int) or value < minimum:
        raise ParameterError(f"{_prefix(obj)}{name} = {value!r}: must be an integer >= {minimum}")


#: Upper limits of the geometric angles [deg] (also used to spot radians typed as degrees:
#: :func:`~exudyn_gearbox.physics.validity.angle_unit_warnings`).
PRESSURE_ANGLE_MAX_DEG = 45.0
CONTACT_ANGLE_MAX_DEG = 45.0
CRACK_ANGLE_MAX_DEG = 90.0

#: Largest |value| of a phase or position angle [deg]: whole turns beyond it add nothing, and
#: a huge value loses the angle itself to rounding (1e300 deg keeps no digit below one turn).
PHASE_LIMIT_DEG = 360.0


def _check_angle(obj: object, name: str, low_deg: float, high_deg: float, *, low_open: bool = False,
                 high_open: bool = False, what: str = "") -> None:
    """Refuse an angle field (stored in radians) outside its range [low_deg, high_deg] (open
    ends as flagged), naming the key the user typed (``<name>_deg``) and the value in degrees."""
    value = getattr(obj, name)
    ok = isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)
    if ok:
        low, high = math.radians(low_deg), math.radians(high_deg)
        ok = (low < value if low_open else low <= value) and (value < high if high_open else value <= high)
    if not ok:
        shown = f"{math.degrees(value):.6g}" if isinstance(value, (int, float)) else repr(value)
        raise ParameterError(f"{_prefix(obj)}{name}_deg = {shown}: must be in "
                             f"{'(' if low_open else '['}{low_deg:g}, {high_deg:g}{')' if high_open else ']'}"
                             f" deg{what}")


def _check_phase(obj: object, *names: str) -> None:
    """Refuse phase or position angles outside +-:data:`PHASE_LIMIT_DEG`."""
    for name in names:
        _check_angle(obj, name, -PHASE_LIMIT_DEG, PHASE_LIMIT_DEG,
                     what=" (an angle of position or phase: add or remove whole turns)")


def _prefix(obj: object) -> str:
    label = getattr(obj, "_label", None)
    return f"{label}." if label else ""


@dataclass(frozen=True, kw_only=True)
class GearErrors:
    """Manufacturing errors of the gear pair: the ``[gear.errors]`` table (all optional).

    Absent keys mean no error of that kind, unless ``iso1328_grade`` is given: then the
    runout and the single pitch deviations that are not given explicitly come from the ISO
    1328-1:2013 tolerances of that flank tolerance class
    (:func:`exudyn_gearbox.physics.gear_errors.resolve_gear_errors`). Explicit keys take
    precedence over the grade. Tooth numbering and sign conventions: ``docs/model.md``,
    "Gear errors".

    Attributes
    ----------
    runout_pinion, runout_gear : float or None
        Radial runout F_r (total indicated) [m], >= 0; the eccentricity is F_r / 2.
    runout_phase_pinion, runout_phase_gear : float or None
        Angle of the eccentricity at t = 0 [rad], from the line of centres towards the mating
        gear, in the gear's direction of rotation; ``runout_phase_pinion_deg`` ... in files.
        None: 0, or drawn from ``seed`` when the grade sets the runout.
    pitch_deviations_pinion, pitch_deviations_gear : tuple of float or None
        Single pitch deviations f_pt [m], one per tooth (entry i: the pitch from tooth i - 1 to
        tooth i), summing to zero (a closed circle).
    iso1328_grade : int or None
        ISO 1328-1:2013 flank tolerance class, 1 ... 11.
    seed : int or None
        Seed of the random pitch-deviation pattern and runout phases of a grade [-] (None: 0).
    """

    runout_pinion: float | None = None
    runout_gear: float | None = None
    runout_phase_pinion: float | None = field(default=None, metadata=ANGLE)
    runout_phase_gear: float | None = field(default=None, metadata=ANGLE)
    pitch_deviations_pinion: tuple | None = None
    pitch_deviations_gear: tuple | None = None
    iso1328_grade: int | None = None
    seed: int | None = None
    _label: str = field(default="gear.errors", repr=False, compare=False)

    def __post_init__(self) -> None:
        for name in ("runout_pinion", "runout_gear"):
            if getattr(self, name) is not None:
                _check_non_negative(self, name)
        for name in ("runout_phase_pinion", "runout_phase_gear"):
            if getattr(self, name) is not None:
                _check_phase(self, name)
        for name in ("pitch_deviations_pinion", "pitch_deviations_gear"):
            value = getattr(self, name)
            if value is None:
                continue
            if isinstance(value, (str, bytes)) or not hasattr(value, "__iter__"):
                raise ParameterError(f"{_prefix(self)}{name} = {value!r}: must be a list of "
                                     "numbers [m], one per tooth")
            items = tuple(value)
            if not all(isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)
                       for v in items):
                raise ParameterError(f"{_prefix(self)}{name}: every entry must be a finite number [m]")
            items = tuple(float(v) for v in items)
            total = math.fsum(items)
            scale = max((abs(v) for v in items), default=0.0)
            if abs(total) > 1e-9 * max(scale, 1e-6) * len(items):
                raise ParameterError(
                    f"{_prefix(self)}{name}: the single pitch deviations sum to {total:.6g} m; "
                    "they must sum to zero (the pitches close the circle)")
            object.__setattr__(self, name, items)
        if self.iso1328_grade is not None:
            grade = self.iso1328_grade
            if isinstance(grade, bool) or not isinstance(grade, int) or not 1 <= grade <= 11:
                raise ParameterError(f"{_prefix(self)}iso1328_grade = {grade!r}: must be an "
                                     "integer in 1 ... 11 (ISO 1328-1:2013 flank tolerance classes)")
        if self.seed is not None and (isinstance(self.seed, bool) or not isinstance(self.seed, int)
                                      or self.seed < 0):
            raise ParameterError(f"{_prefix(self)}seed = {self.seed!r}: must be an integer >= 0")

    @property
    def any(self) -> bool:
        """True when any error is set (explicitly or through a grade)."""
        return self.iso1328_grade is not None or any(
            getattr(self, name) for name in ("runout_pinion", "runout_gear",
                                             "pitch_deviations_pinion", "pitch_deviations_gear"))


CRACK_MEMBERS = ("pinion", "gear")
"""Which gear of the pair holds a cracked tooth (:class:`ToothCrack`)."""


@dataclass(frozen=True, kw_only=True)
class ToothCrack:
    """A root crack through the face width of one tooth (``[gear.crack]``).

    Attributes
    ----------
    member : str
        ``"pinion"`` or ``"gear"``: the gear that holds the cracked tooth.
    tooth : int
        0-based tooth number (tooth 0 of both gears is in the pair that enters contact in mesh
        cycle 0; ``docs/model.md``, "Gear errors").
    depth : float
        Crack length q from the root point [m], >= 0 (0: healthy).
    angle : float
        Crack angle nu to the tooth centre line [rad] (``angle_deg`` in files), in (0, 90] deg.

    The limits that depend on the tooth (tooth index below the tooth count, crack tip not
    beyond the centre line) are checked when the system is built
    (:func:`~exudyn_gearbox.physics.tooth_crack.check_crack`); model: ``docs/faults.md``.
    """

    member: str
    tooth: int
    depth: float
    angle: float = field(metadata=ANGLE)
    _label: str = field(default="gear.crack", repr=False, compare=False)

    def __post_init__(self) -> None:
        if self.member not in CRACK_MEMBERS:
            raise ParameterError(f"{_prefix(self)}member = {self.member!r}: must be one of "
                                 f"{', '.join(repr(x) for x in CRACK_MEMBERS)}")
        _check_int_at_least(self, "tooth", 0)
        _check_non_negative(self, "depth")
        _check_angle(self, "angle", 0.0, CRACK_ANGLE_MAX_DEG, low_open=True,
                     what=" (crack angle to the tooth centre line)")


#: Largest normal backlash, as a fraction of the base pitch [-]: the teeth, whose thickness
#: along the line of action is about p_b / 2 each, are then thinned by up to 10 %, while the
#: mesh stiffness is computed for full standard teeth (a project choice).
MAX_BACKLASH_BASE_PITCHES = 0.1


@dataclass(frozen=True, kw_only=True)
class GearParams:
    """The spur gear pair (paper Table 1, Table 2, Eq. 21-25).

    Attributes
    ----------
    module : float
        Normal module [m].
    teeth_pinion, teeth_gear : int
        Tooth numbers z1 (driving) and z2 (driven) [-].
    pressure_angle : float
        Standard pressure angle alpha [rad], in (0, 45 deg).
    face_width : float
        Face width W [m].
    young_modulus : float
        Young's modulus E of both gears [Pa].
    poisson_ratio : float
        Poisson's ratio nu of both gears [-], in (0, 0.5).
    addendum_coefficient, dedendum_coefficient : float
        Addendum h_a/m and dedendum h_f/m of the standard rack [-] (ISO 53: 1.0, 1.25).
    bore_radius_pinion, bore_radius_gear : float
        Gear body bore radii r_int [m], needed by the fillet-foundation stiffness (Sainsot).
    mass_pinion, mass_gear : float
        Lumped masses of the gear bodies [kg].
    inertia_pinion, inertia_gear : float
        Polar moments of inertia [kg m^2].
    constant_mesh_stiffness : float or None
        [N/m] of the constant mesh model (``gear.mesh_model = "constant"``), needed there; the
        mesh damping is then 2 zeta sqrt(k m_eq) with this k.
    diametral_inertia_pinion, diametral_inertia_gear : float or None
        Diametral moments of inertia about a diameter through the centre [kg m^2]; used by
        beam shafts only (the gear as a rigid disk on its station), needed there.
    te_mean, te_amplitude : float
        Transmission error e_o and e_m of Eq. 23 [m].
    te_phase : float
        Phase phi_o of Eq. 23 [rad]; ``te_phase_deg`` [deg] in parameter files.
    mesh_phase : float
        Mesh-cycle position at t = 0 as a fraction of one mesh period [-], in [0, 1) (no angle:
        it keeps its plain key in parameter files).
    mesh_damping_ratio : float
        Damping ratio of the mesh [-]; c_t = 2 zeta sqrt(k_mean m_eq) (not given by the paper).
    backlash : float or None
        Normal backlash j_bn along the line of action [m], in (0, :data:`MAX_BACKLASH_BASE_PITCHES`
        p_b]. None (absent): no back-flank
        contact. Given, the teeth separate and meet the back flanks when the mesh deflection
        reaches -j_bn (Kahraman & Singh 1990); ``docs/model.md``, "Tooth separation".
    errors : GearErrors or None
        The ``[gear.errors]`` table; None: no gear errors.
    crack : ToothCrack or None
        The ``[gear.crack]`` table; None: no cracked tooth.

    The switches of the ``[gear]`` table (``tooth_model``, ``tooth_torsion``,
    ``contact_loss``) are model options: :class:`~exudyn_gearbox.parameters.options.ModelOptions`.
    """

    module: float
    teeth_pinion: int
    teeth_gear: int
    pressure_angle: float = field(metadata=ANGLE)
    face_width: float
    young_modulus: float
    poisson_ratio: float
    addendum_coefficient: float
    dedendum_coefficient: float
    bore_radius_pinion: float
    bore_radius_gear: float
    mass_pinion: float
    mass_gear: float
    inertia_pinion: float
    inertia_gear: float
    te_mean: float
    te_amplitude: float
    te_phase: float = field(metadata=ANGLE)
    mesh_phase: float
    mesh_damping_ratio: float
    constant_mesh_stiffness: float | None = None
    diametral_inertia_pinion: float | None = None
    diametral_inertia_gear: float | None = None
    backlash: float | None = None
    errors: GearErrors | None = None
    crack: ToothCrack | None = None
    _label: str = field(default="gear", repr=False, compare=False)

    def __post_init__(self) -> None:
        _check_int_at_least(self, "teeth_pinion", 12)
        _check_int_at_least(self, "teeth_gear", 12)
        _check_positive(
            self, "module", "face_width", "young_modulus", "addendum_coefficient",
            "dedendum_coefficient", "bore_radius_pinion", "bore_radius_gear", "mass_pinion",
            "mass_gear", "inertia_pinion", "inertia_gear",
        )
        _check_non_negative(self, "te_mean", "te_amplitude", "mesh_damping_ratio")
        _check_finite(self, "mesh_phase")
        _check_phase(self, "te_phase")
        for name in ("diametral_inertia_pinion", "diametral_inertia_gear", "constant_mesh_stiffness"):
            if getattr(self, name) is not None:
                _check_positive(self, name)
        _check_angle(self, "pressure_angle", 0.0, PRESSURE_ANGLE_MAX_DEG, low_open=True, high_open=True)
        if not 0.0 < self.poisson_ratio < 0.5:
            raise ParameterError(
                f"gear.poisson_ratio = {self.poisson_ratio!r}: must be in (0, 0.5)"
            )
        if not 0.0 <= self.mesh_phase < 1.0:
            raise ParameterError(f"gear.mesh_phase = {self.mesh_phase!r}: must be in [0, 1)")
        if self.backlash is not None:
            if not (isinstance(self.backlash, (int, float)) and math.isfinite(self.backlash)
                    and self.backlash > 0):
                raise ParameterError(f"gear.backlash = {self.backlash!r}: must be a finite number "
                                     "> 0 [m] (leave it out for no back-flank contact)")
            base_pitch = math.pi * self.module * math.cos(self.pressure_angle)
            limit = MAX_BACKLASH_BASE_PITCHES * base_pitch
            if self.backlash > limit:
                raise ParameterError(
                    f"gear.backlash = {self.backlash!r} m: must be <= {limit:.4g} m, "
                    f"{MAX_BACKLASH_BASE_PITCHES:g} of the base pitch p_b = pi m cos(alpha) = "
                    f"{base_pitch * 1e3:.4g} mm: a normal backlash j_bn thins the teeth by j_bn / p_b of "
                    "their thickness along the line of action, and the mesh stiffness is that of full "
                    "standard teeth (millimetres given as metres?)")
        if self.errors is not None:
            if not isinstance(self.errors, GearErrors):
                raise ParameterError(f"gear.errors = {self.errors!r}: must be a table")
            for member, z in (("pinion", self.teeth_pinion), ("gear", self.teeth_gear)):
                values = getattr(self.errors, f"pitch_deviations_{member}")
                if values is not None and len(values) != z:
                    raise ParameterError(
                        f"gear.errors.pitch_deviations_{member}: {len(values)} values, must be one "
                        f"per tooth ({z}, teeth_{member})")
        if self.crack is not None and not isinstance(self.crack, ToothCrack):
            raise ParameterError(f"gear.crack = {self.crack!r}: must be a table")
        for name, z in (("bore_radius_pinion", self.teeth_pinion),
                        ("bore_radius_gear", self.teeth_gear)):
            root = self.module * (z / 2 - self.dedendum_coefficient)
            if getattr(self, name) >= root:
                raise ParameterError(
                    f"gear.{name} = {getattr(self, name)!r} m: must be smaller than the root "
                    f"radius {root:.6g} m"
                )


DEFECT_LOCATIONS = ("outer", "inner", "ball")
"""Where a bearing spall can sit (:class:`BearingDefect`)."""
DEFECT_PROFILES = ("rectangular", "half_sine", "ball_path")
"""Drop profiles of a spall (:mod:`exudyn_gearbox.physics.bearing_defects`)."""


@dataclass(frozen=True, kw_only=True)
class BearingDefect:
    """A localized spall on a race or a ball (``[bearings.N.defect]``).

    Attributes
    ----------
    location : str
        ``"outer"`` (fixed in the housing), ``"inner"`` (turning with the shaft) or ``"ball"``.
    angle : float
        Centre of the spall [rad] (``angle_deg`` in files), from +x towards +y: in the housing
        frame (outer race), in the inner ring's frame at t = 0 (inner race); for a ball, its
        spin angle at t = 0 (0: facing the outer race).
    width : float
        Extent along the race (or round the ball) at the contact radius [m].
    depth : float
        Depth [m].
    profile : str
        ``"rectangular"``, ``"half_sine"`` or ``"ball_path"``
        (:mod:`exudyn_gearbox.physics.bearing_defects`).
    ball : int
        Index of the spalled ball (0 .. Z - 1; ball 0 sits at the cage angle), for ``"ball"``.

    The physical limits (depth up to the ball radius, width below the ball spacing) are
    checked when the system is built (:func:`~exudyn_gearbox.physics.bearing_defects.check_defect`).
    """

    location: str
    angle: float = field(metadata=ANGLE)
    width: float
    depth: float
    profile: str
    ball: int = 0
    _label: str = field(default="defect", repr=False, compare=False)

    def __post_init__(self) -> None:
        if self.location not in DEFECT_LOCATIONS:
            raise ParameterError(f"{_prefix(self)}location = {self.location!r}: must be one of "
                                 f"{', '.join(repr(x) for x in DEFECT_LOCATIONS)}")
        if self.profile not in DEFECT_PROFILES:
            raise ParameterError(f"{_prefix(self)}profile = {self.profile!r}: must be one of "
                                 f"{', '.join(repr(x) for x in DEFECT_PROFILES)}")
        _check_phase(self, "angle")
        _check_non_negative(self, "width", "depth")
        _check_int_at_least(self, "ball", 0)


@dataclass(frozen=True, kw_only=True)
class BearingParams:
    """One deep-groove ball bearing with its lumped rings and resonator (Eq. 1-7).

    Attributes
    ----------
    designation : str
        Catalogue designation, e.g. ``"6304"``.
    balls : int
        Number of balls Z [-].
    ball_diameter : float
        Ball diameter d [m].
    pitch_diameter : float
        Pitch diameter D [m].
    contact_angle : float
        Nominal contact angle [rad] (0 for a radially loaded deep-groove bearing).
    groove_ratio_inner, groove_ratio_outer : float
        Groove radius / ball diameter of the inner and outer race [-], > 0.5.
    radial_clearance : float
        Radial internal clearance P_d (ISO 5753) [m]. The clearance c_bw of Eq. 5 is P_d / 2.
    hertz_constant : float or None
        Load-deflection constant k_re of Eq. 2 [N/m^1.5]; None computes it from the geometry
        (Hertz point contact, inner and outer contact in series).
    contact_exponent : float
        Exponent n of Eq. 2 [-] (1.5 for ball contact).
    young_modulus, poisson_ratio : float
        Elastic constants of balls and races [Pa], [-].
    mass_inner, mass_outer, mass_resonator : float
        Lumped masses m_s, m_p, m_r [kg].
    stiffness_inner_x, stiffness_inner_y : float
        k_sx, k_sy: inner ring to gear body [N/m].
    stiffness_outer_x, stiffness_outer_y : float
        k_px, k_py: outer ring to housing [N/m].
    stiffness_resonator : float
        k_r: resonator to outer ring [N/m].
    damping_inner_x, damping_inner_y, damping_outer_x, damping_outer_y, damping_resonator
        The matching viscous dampings [N s/m].
    (``resonator_direction`` is a model option: ``ModelOptions.resonator_directions``.)
    cage_phase : float
        Initial cage angle theta_0 of Eq. 4 [rad]; ``cage_phase_deg`` [deg] in parameter files.
    cage_slip : float
        Mean slip s of the cage behind its kinematic speed [-], in [0, 0.1) (0: none).
    cage_slip_variation : float
        Relative variation v of the slip from one cage revolution to the next [-], in [0, 1]:
        revolution k slips by s (1 + v (2 u_k - 1)), u_k uniform in [0, 1).
    cage_slip_seed : int
        Seed of the counter-based generator of u_k (0 <= seed < 2^53).
    defect : BearingDefect or None
        A localized spall (``[bearings.N.defect]``), or None (healthy).
    linear_stiffness, linear_damping : float or None
        Isotropic stiffness [N/m] and damping [N s/m] between inner and outer ring of the
        linear bearing model (``bearings.N.model = "linear"``, for validation against linear
        rotordynamics codes); needed by that model only.
    """

    designation: str
    balls: int
    ball_diameter: float
    pitch_diameter: float
    contact_angle: float = field(metadata=ANGLE)
    groove_ratio_inner: float
    groove_ratio_outer: float
    radial_clearance: float
    hertz_constant: float | None = None
    contact_exponent: float
    young_modulus: float
    poisson_ratio: float
    mass_inner: float
    mass_outer: float
    mass_resonator: float
    stiffness_inner_x: float
    stiffness_inner_y: float
    stiffness_outer_x: float
    stiffness_outer_y: float
    stiffness_resonator: float
    damping_inner_x: float
    damping_inner_y: float
    damping_outer_x: float
    damping_outer_y: float
    damping_resonator: float
    cage_phase: float = field(metadata=ANGLE)
    cage_slip: float
    cage_slip_variation: float
    cage_slip_seed: int
    defect: BearingDefect | None = None
    linear_stiffness: float | None = None
    linear_damping: float | None = None
    _label: str = field(default="bearing", repr=False, compare=False)

    def __post_init__(self) -> None:
        if not isinstance(self.designation, str) or not self.designation:
            raise ParameterError(f"{_prefix(self)}designation = {self.designation!r}: must be a non-empty string")
        _check_int_at_least(self, "balls", 3)
        _check_positive(
            self, "ball_diameter", "pitch_diameter", "contact_exponent", "young_modulus",
            "mass_inner", "mass_outer", "mass_resonator", "stiffness_inner_x",
            "stiffness_inner_y", "stiffness_outer_x", "stiffness_outer_y", "stiffness_resonator",
        )
        _check_non_negative(
            self, "radial_clearance", "damping_inner_x", "damping_inner_y", "damping_outer_x",
            "damping_outer_y", "damping_resonator",
        )
        _check_phase(self, "cage_phase")
        _check_angle(self, "contact_angle", 0.0, CONTACT_ANGLE_MAX_DEG, high_open=True)
        if self.ball_diameter >= self.pitch_diameter:
            raise ParameterError(
                f"{_prefix(self)}ball_diameter = {self.ball_diameter!r} m: must be smaller than "
                f"pitch_diameter = {self.pitch_diameter!r} m"
            )
        if self.balls * self.ball_diameter >= math.pi * self.pitch_diameter:
            raise ParameterError(
                f"{_prefix(self)}balls = {self.balls}: {self.balls} balls of "
                f"{self.ball_diameter * 1e3:.4g} mm do not fit on a {self.pitch_diameter * 1e3:.4g}"
                " mm pitch circle"
            )
        for name in ("groove_ratio_inner", "groove_ratio_outer"):
            if not 0.5 < getattr(self, name) < 1.0:
                raise ParameterError(f"{_prefix(self)}{name} = {getattr(self, name)!r}: must be in (0.5, 1)")
        if not 0.0 < self.poisson_ratio < 0.5:
            raise ParameterError(f"{_prefix(self)}poisson_ratio = {self.poisson_ratio!r}: must be in (0, 0.5)")
        if self.hertz_constant is not None:
            _check_positive(self, "hertz_constant")
        if not 0.0 <= self.cage_slip < 0.1:
            raise ParameterError(f"{_prefix(self)}cage_slip = {self.cage_slip!r}: must be in [0, 0.1) "
                                 "(real cages slip by 1-2 %)")
        if not 0.0 <= self.cage_slip_variation <= 1.0:
            raise ParameterError(f"{_prefix(self)}cage_slip_variation = {self.cage_slip_variation!r}: "
                                 "must be in [0, 1]")
        if not (isinstance(self.cage_slip_seed, int) and 0 <= self.cage_slip_seed < 2**53):
            raise ParameterError(f"{_prefix(self)}cage_slip_seed = {self.cage_slip_seed!r}: must be an "
                                 "integer in [0, 2^53)")
        if self.linear_stiffness is not None:
            _check_positive(self, "linear_stiffness")
        if self.linear_damping is not None:
            _check_non_negative(self, "linear_damping")

    @property
    def clearance(self) -> float:
        """Clearance c_bw of Eq. 5 per ball at the concentric position [m]: P_d / 2."""
        return 0.5 * self.radial_clearance


#: Largest outer diameter / wall thickness D/t of a hollow shaft segment [-]. Steel tubes up to
#: D/t = 60 reach their material strength before local (shell) buckling, so that beam theory
#: describes them; thinner walls buckle and ovalise first (the D/t limit of API RP 2A-WSD's
#: local-buckling clause, quoted from memory; a project choice as the bound of the model).
MAX_DIAMETER_TO_WALL = 60.0


@dataclass(frozen=True, kw_only=True)
class ShaftSegment:
    """One cylindrical segment of a beam shaft (``[[shafts.input.segments]]`` entries).

    Attributes
    ----------
    length : float
        [m], > 0.
    outer_diameter : float
        [m], > 0.
    inner_diameter : float
        Bore [m], 0 <= inner < outer (default 0: solid); a tube's outer_diameter / wall
        thickness at most :data:`MAX_DIAMETER_TO_WALL`.
    """

    length: float
    outer_diameter: float
    inner_diameter: float = 0.0
    _label: str = field(default="shafts.segment", repr=False, compare=False)

    def __post_init__(self) -> None:
        _check_positive(self, "length", "outer_diameter")
        _check_non_negative(self, "inner_diameter")
        if self.inner_diameter >= self.outer_diameter:
            raise ParameterError(f"{_prefix(self)}inner_diameter = {self.inner_diameter!r} m: must be "
                                 f"smaller than outer_diameter = {self.outer_diameter!r} m")
        wall = 0.5 * (self.outer_diameter - self.inner_diameter)
        if self.inner_diameter > 0.0 and self.outer_diameter / wall > MAX_DIAMETER_TO_WALL:
            largest = self.outer_diameter * (1.0 - 2.0 / MAX_DIAMETER_TO_WALL)
            raise ParameterError(
                f"{_prefix(self)}inner_diameter = {self.inner_diameter!r} m: leaves a wall of "
                f"{wall * 1e3:.4g} mm, outer_diameter / wall = {self.outer_diameter / wall:.4g}; a beam "
                f"shaft needs at most {MAX_DIAMETER_TO_WALL:g} (inner_diameter <= {largest:.6g} m): a "
                "thinner tube buckles locally and ovalises before it bends as a beam, which the "
                "Timoshenko element does not model")


@dataclass(frozen=True, kw_only=True)
class ShaftGeometry:
    """Geometry of one shaft along its axis z (``[shafts.input]``, ``[shafts.output]``).

    Positions are measured from the start of the first segment [m].

    Attributes
    ----------
    segments : tuple of ShaftSegment
        The shaft's cylindrical segments, in order along z.
    bearing_positions : tuple of float
        z of its two bearings (input: bearings 1, 2; output: 3, 4) [m], ascending.
    gear_position : float
        z of its gear (the pinion on the input shaft) [m].
    drive_position, load_position : float or None
        z of the drive inertia I_f1 (input shaft only) or of the load inertia I_f2 (output
        shaft only) [m]; None: the start of the shaft (z = 0).
    """

    segments: tuple[ShaftSegment, ...]
    bearing_positions: tuple[float, ...]
    gear_position: float
    drive_position: float | None = None
    load_position: float | None = None
    _label: str = field(default="shafts.input", repr=False, compare=False)

    def __post_init__(self) -> None:
        where = _prefix(self)
        if not isinstance(self.segments, (tuple, list)) or not self.segments or not all(
                isinstance(seg, ShaftSegment) for seg in self.segments):
            raise ParameterError(f"{where}segments: must be a non-empty list of "
                                 "{length = ..., outer_diameter = ...} tables")
        object.__setattr__(self, "segments", tuple(self.segments))
        positions = self.bearing_positions
        if not isinstance(positions, (tuple, list)) or len(positions) != 2 or not all(
                isinstance(z, (int, float)) and not isinstance(z, bool) and math.isfinite(z) for z in positions):
            raise ParameterError(f"{where}bearing_positions = {positions!r}: must be a list of two "
                                 "positions [m]")
        object.__setattr__(self, "bearing_positions", tuple(float(z) for z in positions))
        total = self.length
        z1, z2 = self.bearing_positions
        if not 0.0 <= z1 < z2 <= total:
            raise ParameterError(f"{where}bearing_positions = [{z1!r}, {z2!r}] m: must be ascending "
                                 f"and inside the shaft, 0 <= z1 < z2 <= {total:.6g} m")
        names = ["gear_position"] + [n for n in ("drive_position", "load_position")
                                     if getattr(self, n) is not None]
        for name in names:
            _check_finite(self, name)
            z = getattr(self, name)
            if not 0.0 <= z <= total:
                raise ParameterError(f"{where}{name} = {z!r} m: must be inside the shaft, "
                                     f"in [0, {total:.6g}] m")
        if min(abs(self.gear_position - z) for z in self.bearing_positions) < 1e-6:
            raise ParameterError(f"{where}gear_position = {self.gear_position!r} m: must be at least "
                                 "1 um from the bearing positions (a gear and a bearing on one station)")

    @property
    def length(self) -> float:
        """Total length [m] (sum of the segment lengths)."""
        return float(sum(seg.length for seg in self.segments))

    @property
    def rotor_position(self) -> float:
        """z of the drive or load inertia [m] (0 unless given)."""
        z = self.drive_position if self.drive_position is not None else self.load_position
        return 0.0 if z is None else float(z)


@dataclass(frozen=True, kw_only=True)
class ShaftParams:
    """Input and output shafts: length, torsion (Table 2) and, for beam shafts, their geometry.

    Attributes
    ----------
    length : float
        Bearing span L [m]; the gears sit at mid-span (rigid shafts, the paper's model).
    inertia_input, inertia_output : float
        I_f1, I_f2 [kg m^2].
    torsional_stiffness_input, torsional_stiffness_output : float
        k_f1, k_f2 [N m/rad]. With beam shafts, k_f acts in series with the shaft's own
        torsion between the gear and the drive or load inertia (a coupling stiffness).
    torsional_damping_input, torsional_damping_output : float
        c_f1, c_f2 [N m s/rad].
    elements_per_segment : int
        Beam shafts: Timoshenko elements per span between stations (segment ends, bearings,
        gear) [-], >= 1.
    gyroscopic : bool
        Beam shafts: include the gyroscopic matrices of shaft and gears.
    young_modulus, density : float or None
        Shaft material E [Pa], rho [kg/m^3] (needed by beam shafts).
    poisson_ratio, shear_modulus : float or None
        nu [-] or G [Pa]: exactly one of them with beam shafts (G = E / (2 (1 + nu))).
    input, output : ShaftGeometry or None
        Geometry of the pinion shaft and the gear shaft (needed by beam shafts).
    (``misalignment`` and ``model`` are model options: ``ModelOptions.misalignment``,
    ``ModelOptions.shaft_model``.)
    """

    length: float
    inertia_input: float
    inertia_output: float
    torsional_stiffness_input: float
    torsional_stiffness_output: float
    torsional_damping_input: float
    torsional_damping_output: float
    elements_per_segment: int
    gyroscopic: bool
    young_modulus: float | None = None
    poisson_ratio: float | None = None
    shear_modulus: float | None = None
    density: float | None = None
    input: ShaftGeometry | None = None
    output: ShaftGeometry | None = None
    _label: str = field(default="shafts", repr=False, compare=False)

    def __post_init__(self) -> None:
        _check_positive(
            self, "length", "inertia_input", "inertia_output", "torsional_stiffness_input",
            "torsional_stiffness_output",
        )
        _check_non_negative(self, "torsional_damping_input", "torsional_damping_output")
        _check_int_at_least(self, "elements_per_segment", 1)
        if not isinstance(self.gyroscopic, bool):
            raise ParameterError(f"shafts.gyroscopic = {self.gyroscopic!r}: must be true or false")
        for name in ("young_modulus", "shear_modulus", "density"):
            if getattr(self, name) is not None:
                _check_positive(self, name)
        if self.poisson_ratio is not None and not (
                isinstance(self.poisson_ratio, (int, float)) and 0.0 < self.poisson_ratio < 0.5):
            raise ParameterError(f"shafts.poisson_ratio = {self.poisson_ratio!r}: must be in (0, 0.5)")
        if self.poisson_ratio is not None and self.shear_modulus is not None:
            raise ParameterError("shafts: give shafts.poisson_ratio or shafts.shear_modulus, not both")
        for name, other in (("input", "load_position"), ("output", "drive_position")):
            geometry = getattr(self, name)
            if geometry is not None and getattr(geometry, other) is not None:
                right = "drive_position" if name == "input" else "load_position"
                raise ParameterError(f"shafts.{name}.{other}: not a key of the {name} shaft "
                                     f"(use shafts.{name}.{right})")

    @property
    def has_beam_data(self) -> bool:
        """True when material and both geometries are given."""
        return (self.input is not None and self.output is not None and self.young_modulus is not None
                and self.density is not None
                and (self.poisson_ratio is not None or self.shear_modulus is not None))

    @property
    def material_shear_modulus(self) -> float:
        """G [Pa]: the given one, or E / (2 (1 + nu))."""
        if self.shear_modulus is not None:
            return float(self.shear_modulus)
        return float(self.young_modulus) / (2.0 * (1.0 + float(self.poisson_ratio)))

    @property
    def material_poisson_ratio(self) -> float:
        """nu [-]: the given one, or E / (2 G) - 1 (for Cowper's shear coefficient)."""
        if self.poisson_ratio is not None:
            return float(self.poisson_ratio)
        return float(self.young_modulus) / (2.0 * float(self.shear_modulus)) - 1.0

    def check_model(self, model: str) -> None:
        """Refuse data that do not fit shaft model ``model`` (``"rigid"`` or ``"beam"``)."""
        if model == "beam":
            missing = [f"shafts.{n}" for n in ("young_modulus", "density", "input", "output")
                       if getattr(self, n) is None]
            if self.poisson_ratio is None and self.shear_modulus is None:
                missing.append("shafts.poisson_ratio (or shafts.shear_modulus)")
            if missing:
                raise ParameterError(f"shafts.model = 'beam' needs {', '.join(missing)}")
            nu = self.material_poisson_ratio
            if not 0.0 < nu < 0.5:
                raise ParameterError(f"shafts.shear_modulus = {self.shear_modulus!r} Pa: gives a Poisson "
                                     f"ratio E / 2G - 1 = {nu:.4g}, must be in (0, 0.5)")
            return
        for name in ("input", "output"):  # rigid shafts: the gear at mid-span of length L
            g = getattr(self, name)
            if g is None:
                continue
            z1, z2 = g.bearing_positions
            tol = 1e-9
            if abs((z2 - z1) - self.length) > tol or abs(g.gear_position - 0.5 * (z1 + z2)) > tol:
                raise ParameterError(
                    f"shafts.{name}: with shafts.model = 'rigid' the bearings must be "
                    f"shafts.length = {self.length:.6g} m apart and the gear at mid-span (bearings at "
                    f"{z1:.6g}, {z2:.6g} m, gear at {g.gear_position:.6g} m); use shafts.model = 'beam'")


@dataclass(frozen=True, kw_only=True)
class OperatingPoint:
    """Speed and load.

    Attributes
    ----------
    input_speed : float
        Input shaft rotation frequency f_r1 [Hz].
    load_torque : float
        Load torque T_out on the output shaft [N m] (Table 2's "Load 30").
    input_torque : float or None
        Motor torque T_in [N m]; None balances the load, T_in = T_out R_pin / R_ge, so that the
        vibratory angles do not drift (``docs/model.md``, "Rotations").
    """

    input_speed: float
    load_torque: float
    input_torque: float | None = None
    _label: str = field(default="operating", repr=False, compare=False)

    def __post_init__(self) -> None:
        _check_positive(self, "input_speed")
        _check_non_negative(self, "load_torque")
        if self.input_speed > 500.0:
            raise ParameterError(
                f"operating.input_speed = {self.input_speed!r} Hz: must be in (0, 500] Hz"
            )
        if self.input_torque is not None:
            _check_finite(self, "input_torque")


#: Relative tolerance on t_end / dt being a whole number [-]: far above the rounding of the
#: quotient (about 1e-16 n) and far below the smallest real mismatch of one step in 5e7 (2e-8).
STEP_COUNT_TOLERANCE = 1e-9


@dataclass(frozen=True, kw_only=True)
class SolverSettings:
    """How to integrate the equations of motion.

    Attributes
    ----------
    method : str
        ``"rk4"`` (fixed-step classical Runge-Kutta, the paper's method), ``"rk4-aligned"``
        (RK4 with steps split at the nominal mesh-stiffness jumps), ``"radau"`` or ``"bdf"``
        (scipy's implicit adaptive solvers, for stiff sets such as ``printed``), and for the
        Exudyn backend ``"generalized-alpha"``.
    dt : float
        Fixed step, or the output step of adaptive solvers [s].
    t_end : float
        End time [s], a whole number of steps dt (to a relative :data:`STEP_COUNT_TOLERANCE`),
        so that the run ends where its metadata says.
    (``coupling`` and ``feedback_gain`` are model options: :class:`ModelOptions`.)
    backend_options : dict
        Backend name -> its own options, from the ``[solver.numpy]`` and ``[solver.exudyn]``
        tables (e.g. ``spectral_radius``, ``connectors``); None (no table) means the backends'
        defaults. Keys are checked against the backend registry where a run uses them
        (:func:`exudyn_gearbox.backends.resolve_options`).
    rtol, atol : float
        Tolerances of the adaptive solvers [-], [m].
    """

    method: str
    dt: float
    t_end: float
    rtol: float
    atol: float
    backend_options: dict | None = field(default=None, metadata={"subtables": True})
    _label: str = field(default="solver", repr=False, compare=False)

    METHODS = ("rk4", "rk4-aligned", "radau", "bdf", "generalized-alpha")

    def __post_init__(self) -> None:
        _check_positive(self, "dt", "t_end", "rtol", "atol")
        if self.method not in self.METHODS:
            raise ParameterError(
                f"solver.method = {self.method!r}: must be one of {', '.join(self.METHODS)}"
            )
        if self.dt > 1e-3:
            raise ParameterError(f"solver.dt = {self.dt!r} s: must be in (0, 1e-3] s")
        if self.t_end < self.dt:
            raise ParameterError(f"solver.t_end = {self.t_end!r} s: must be at least dt = {self.dt!r} s")
        if self.t_end / self.dt > 5e7:
            raise ParameterError(
                f"solver.t_end / solver.dt = {self.t_end / self.dt:.3g} steps: at most 5e7"
            )
        steps = self.t_end / self.dt
        if abs(steps - round(steps)) > STEP_COUNT_TOLERANCE * steps:
            below, above = math.floor(steps) * self.dt, math.ceil(steps) * self.dt
            raise ParameterError(
                f"solver.t_end = {self.t_end!r} s is not a whole number of steps of solver.dt = "
                f"{self.dt!r} s ({steps:.12g} steps; a run would end at {round(steps) * self.dt:.12g} s): "
                f"give t_end = {below:.12g} or {above:.12g} s (--t-end), or a dt that divides it (--dt)")


def transverse_contact_ratio(base_radii, tip_radii, line_of_action: float, base_pitch: float) -> float:
    """Transverse contact ratio eps = [sum of sqrt(r_a^2 - r_b^2) - T1 T2] / p_b [-] (ISO 21771).

    ``base_radii``, ``tip_radii``: (pinion, gear) r_b and r_a [m]; ``line_of_action``: the length
    T1 T2 = a' sin(alpha') [m]; ``base_pitch``: p_b [m]. The one coding of the formula: the
    parameters' check (:func:`nominal_contact_ratio`) and
    :meth:`exudyn_gearbox.physics.gear_geometry.GearPairGeometry.contact_ratio` call it.
    """
    paths = 0.0
    for rb, ra in zip(base_radii, tip_radii):
        paths += rb * (math.sqrt(max(ra * ra - rb * rb, 0.0)) / rb)
    return float((paths - line_of_action) / base_pitch)


def nominal_contact_ratio(gear: GearParams) -> float:
    """Transverse contact ratio of the pair at its nominal centre distance [-] (ISO 21771).

    :func:`transverse_contact_ratio` of a standard (unshifted) pair with a sin(alpha) =
    sqrt(a^2 - (r_b1 + r_b2)^2): the value of
    :meth:`exudyn_gearbox.physics.gear_geometry.GearPairGeometry.contact_ratio` at Delta a = 0,
    from the parameters alone (the parameters do not import physics).
    """
    m, alpha = float(gear.module), float(gear.pressure_angle)
    radii = [0.5 * m * z for z in (int(gear.teeth_pinion), int(gear.teeth_gear))]
    ha = gear.addendum_coefficient * m
    base = tuple(r * math.cos(alpha) for r in radii)
    a, rbs = radii[0] + radii[1], base[0] + base[1]
    line = math.sqrt(max(a * a - rbs * rbs, 0.0))
    return transverse_contact_ratio(base, tuple(r + ha for r in radii), line, math.pi * m * math.cos(alpha))


@dataclass(frozen=True, kw_only=True)
class GearboxParameters:
    """A complete parameter set: gear pair, bearings, shafts, operating point, solver, options.

    Attributes
    ----------
    name : str
        Set name (``"default"``, ``"printed"`` or a file name).
    gear, shafts, operating, solver
        See the respective classes.
    options : ModelOptions
        The modelling switches (their TOML keys stay in the tables above).
    outputs : OutputSettings
        The ``[outputs]`` table: channels and sample rate a run writes (default: all, every step).
    bearings : tuple of BearingParams
        Bearings ``[bearings.1]``, ``[bearings.2]``, ... in label order; the paper's topology
        (:func:`~exudyn_gearbox.model.gearbox.paper_components`) needs four: 1 and 2 carry the
        pinion shaft, 3 and 4 the gear shaft.
    sources : dict
        Parameter path -> source or reasoning, as read from the TOML ``source`` entries.
    base : str
        The shipped set this one was built over (``"default"`` or ``"printed"``).
    toml : dict or None
        The nested TOML dict this set was built from (angles in degrees), kept by the loader;
        a result file's parameter document when the set was read from one.
    overrides : dict
        Dotted path -> value of every override applied to the set since it was loaded
        (:func:`~exudyn_gearbox.simulation.with_overrides`, ``--set``, the CLI's flags by the
        path they set), in order; recorded beside the parameters in a result's metadata.
    paper_case : bool
        The set is the paper's gearbox (top-level ``paper_case = true`` in the shipped
        ``default`` and ``printed`` sets; not inherited by a set or file built over them, and
        lost by any override): the validation report then runs the cases that compare with
        the paper's printed values.
    """

    name: str = "default"
    gear: GearParams
    bearings: tuple[BearingParams, ...]
    shafts: ShaftParams
    operating: OperatingPoint
    solver: SolverSettings
    options: ModelOptions
    sources: dict = field(default_factory=dict, compare=False)
    base: str = field(default="default", compare=False)
    toml: dict | None = field(default=None, repr=False, compare=False)
    outputs: OutputSettings = field(default_factory=OutputSettings)
    overrides: dict = field(default_factory=dict, repr=False, compare=False)
    paper_case: bool = field(default=False, compare=False)

    def __post_init__(self) -> None:
        if len(self.bearings) < 1:
            raise ParameterError("bearings: at least one bearing table ([bearings.1]) is needed")
        if len(self.options.resonator_directions) != len(self.bearings):
            raise ParameterError(f"bearings: {len(self.bearings)} bearings but "
                                 f"{len(self.options.resonator_directions)} resonator directions")
        self.shafts.check_model(self.options.shaft_model)
        if self.options.bearing_models and len(self.options.bearing_models) != len(self.bearings):
            raise ParameterError(f"bearings: {len(self.bearings)} bearings but "
                                 f"{len(self.options.bearing_models)} bearing models")
        for j, b in enumerate(self.bearings, start=1):
            if self.options.bearing_model(j - 1) == "linear":
                missing = [f"bearings.{j}.{n}" for n in ("linear_stiffness", "linear_damping")
                           if getattr(b, n) is None]
                if missing:
                    raise ParameterError(f"bearings.{j}.model = 'linear' needs {', '.join(missing)}")
        if self.options.mesh_model == "constant" and self.gear.constant_mesh_stiffness is None:
            raise ParameterError("gear.mesh_model = 'constant' needs gear.constant_mesh_stiffness [N/m]")
        if self.options.shaft_model == "beam":
            missing = [f"gear.{n}" for n in ("diametral_inertia_pinion", "diametral_inertia_gear")
                       if getattr(self.gear, n) is None]
            if missing:
                raise ParameterError(f"shafts.model = 'beam' needs {', '.join(missing)}")
        eps = nominal_contact_ratio(self.gear)
        if not eps >= 1.0:
            raise ParameterError(
                f"gear: contact ratio {eps:.4g} < 1, the teeth cannot mesh continuously "
                "(check module, teeth_pinion, teeth_gear, pressure_angle, addendum_coefficient)"
            )

    def with_speed(self, input_speed: float) -> GearboxParameters:
        """Copy at another input speed [Hz]."""
        from dataclasses import replace

        return replace(self, operating=replace(self.operating, input_speed=input_speed))
