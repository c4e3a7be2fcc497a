"""Frozen parameter dataclasses of the gearbox model, all in SI units: the physics only.

Every dataclass validates itself on construction and raises
:class:`~exudyn_gearbox.errors.ParameterError` naming the field and the allowed range
(:mod:`~exudyn_gearbox.parameters.checks`). Variants are made with :func:`dataclasses.replace`
(which validates again).

The physical fields have no default values: the values live in the shipped sets only,
``printed`` (Tables 1 and 2 of the paper) and ``default`` (with the corrections of
``docs/model.md``), in ``sets/*.toml``, read by :mod:`exudyn_gearbox.parameters.loading`.
Build variants from a loaded set, e.g. ``replace(load_parameters("default").gear, module=3e-3)``.
The only defaults are bookkeeping (labels, names, sources) and the two optional values whose
absence has a meaning (``hertz_constant`` and ``input_torque``: None computes them).
All fields are keyword-only.

This module holds the gear pair (:class:`GearParams` with its errors and crack), the operating
point, the contact-ratio formula and the whole set, :class:`GearboxParameters`; the bearings
and the shafts have their own modules (:mod:`~exudyn_gearbox.parameters.bearings`,
:mod:`~exudyn_gearbox.parameters.shafts`), imported here. How a run integrates and what it
writes (the ``[solver]`` and ``[outputs]`` tables) is no physics:
:class:`~exudyn_gearbox.parameters.run_setup.RunSetup` holds a set with them.

Angles are stored in radians; the fields marked with :data:`ANGLE` metadata are given in
degrees in TOML files and override paths, under the field name with ``_deg`` appended.

This package imports nothing from ``physics``, ``model`` or ``backends``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

from exudyn_gearbox.errors import ParameterError
from exudyn_gearbox.parameters.bearings import (  # noqa: F401 - re-exported: physics imports them from here
    DEFECT_LOCATIONS,
    DEFECT_PROFILES,
    BearingDefect,
    BearingParams,
)
from exudyn_gearbox.parameters.checks import (  # noqa: F401 - the angle limits are re-exported (validity)
    ANGLE,
    CONTACT_ANGLE_MAX_DEG,
    CRACK_ANGLE_MAX_DEG,
    PRESSURE_ANGLE_MAX_DEG,
    check_angle,
    check_finite,
    check_int_at_least,
    check_non_negative,
    check_phase,
    check_positive,
    label_prefix,
)
from exudyn_gearbox.parameters.options import ModelOptions
from exudyn_gearbox.parameters.profiles import LoadProfile, SpeedProfile
from exudyn_gearbox.parameters.shafts import (  # noqa: F401 - re-exported
    MAX_DIAMETER_TO_WALL,
    ShaftGeometry,
    ShaftParams,
    ShaftSegment,
)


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
                check_non_negative(self, name)
        for name in ("runout_phase_pinion", "runout_phase_gear"):
            if getattr(self, name) is not None:
                check_phase(self, name)
        for name in ("pitch_deviations_pinion", "pitch_deviations_gear"):
            value = getattr(self, name)
            if value is None:
                continue
            if isinstance(value, (str, bytes)) or not hasattr(value, "__iter__"):
                raise ParameterError(f"{label_prefix(self)}{name} = {value!r}: must be a list of "
                                     "numbers [m], one per tooth")
            items = tuple(value)
            if not all(isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)
                       for v in items):
                raise ParameterError(f"{label_prefix(self)}{name}: every entry must be a finite number [m]")
            items = tuple(float(v) for v in items)
            total = math.fsum(items)
            scale = max((abs(v) for v in items), default=0.0)
            if abs(total) > 1e-9 * max(scale, 1e-6) * len(items):
                raise ParameterError(
                    f"{label_prefix(self)}{name}: the single pitch deviations sum to {total:.6g} m; "
                    "they must sum to zero (the pitches close the circle)")
            object.__setattr__(self, name, items)
        if self.iso1328_grade is not None:
            grade = self.iso1328_grade
            if isinstance(grade, bool) or not isinstance(grade, int) or not 1 <= grade <= 11:
                raise ParameterError(f"{label_prefix(self)}iso1328_grade = {grade!r}: must be an "
                                     "integer in 1 ... 11 (ISO 1328-1:2013 flank tolerance classes)")
        if self.seed is not None and (isinstance(self.seed, bool) or not isinstance(self.seed, int)
                                      or self.seed < 0):
            raise ParameterError(f"{label_prefix(self)}seed = {self.seed!r}: must be an integer >= 0")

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
            raise ParameterError(f"{label_prefix(self)}member = {self.member!r}: must be one of "
                                 f"{', '.join(repr(x) for x in CRACK_MEMBERS)}")
        check_int_at_least(self, "tooth", 0)
        check_non_negative(self, "depth")
        check_angle(self, "angle", 0.0, CRACK_ANGLE_MAX_DEG, low_open=True,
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
        check_int_at_least(self, "teeth_pinion", 12)
        check_int_at_least(self, "teeth_gear", 12)
        check_positive(
            self, "module", "face_width", "young_modulus", "addendum_coefficient",
            "dedendum_coefficient", "bore_radius_pinion", "bore_radius_gear", "mass_pinion",
            "mass_gear", "inertia_pinion", "inertia_gear",
        )
        check_non_negative(self, "te_mean", "te_amplitude", "mesh_damping_ratio")
        check_finite(self, "mesh_phase")
        check_phase(self, "te_phase")
        for name in ("diametral_inertia_pinion", "diametral_inertia_gear", "constant_mesh_stiffness"):
            if getattr(self, name) is not None:
                check_positive(self, name)
        check_angle(self, "pressure_angle", 0.0, PRESSURE_ANGLE_MAX_DEG, low_open=True, high_open=True)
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
    speed_profile : SpeedProfile or None
        ``[operating.speed_profile]``: the input speed over time; given, it replaces
        ``input_speed``, which is set to the profile's first speed (the start of the run).
    load_profile : LoadProfile or None
        ``[operating.load_profile]``: the load torque over time; given, it replaces
        ``load_torque``, which is set to the profile's first torque.
    """

    input_speed: float
    load_torque: float
    input_torque: float | None = None
    speed_profile: SpeedProfile | None = None
    load_profile: LoadProfile | None = None
    _label: str = field(default="operating", repr=False, compare=False)

    def __post_init__(self) -> None:
        if self.speed_profile is not None:  # the profile replaces the constant (also a base set's)
            object.__setattr__(self, "input_speed", self.speed_profile.speeds[0])
        if self.load_profile is not None:
            object.__setattr__(self, "load_torque", self.load_profile.torques[0])
        check_positive(self, "input_speed")
        check_non_negative(self, "load_torque")
        if self.input_speed > 500.0:
            raise ParameterError(
                f"operating.input_speed = {self.input_speed!r} Hz: must be in (0, 500] Hz"
            )
        if self.input_torque is not None:
            check_finite(self, "input_torque")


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
    """The physics of a gearbox: gear pair, bearings, shafts, operating point, model options.

    How a run integrates it and what the run writes are not part of it: a parameter file's
    ``[solver]`` settings and ``[outputs]`` table go with it into a
    :class:`~exudyn_gearbox.parameters.run_setup.RunSetup`
    (:func:`~exudyn_gearbox.parameters.loading.load_run`), so that the derived physics and its
    caches never depend on them.

    Attributes
    ----------
    name : str
        Set name (``"default"``, ``"printed"`` or a file name).
    gear, shafts, operating
        See the respective classes.
    options : ModelOptions
        The modelling switches (their TOML keys stay in the tables of the file, ``solver.coupling``
        and ``solver.feedback_gain`` in ``[solver]``).
    bearings : tuple of BearingParams
        Bearings ``[bearings.1]``, ``[bearings.2]``, ... in label order; the paper's topology
        (:func:`~exudyn_gearbox.model.gearbox.paper_components`) needs four: 1 and 2 carry the
        pinion shaft, 3 and 4 the gear shaft.
    sources : dict
        Parameter path -> source or reasoning, as read from the TOML ``source`` entries.
    base : str
        The shipped set this one was built over (``"default"`` or ``"printed"``).
    toml : dict or None
        The nested TOML dict this set was built from (angles in degrees; the whole file, its
        ``[solver]`` and ``[outputs]`` tables too), kept by the loader; a result file's parameter
        document when the set was read from one.
    overrides : dict
        Dotted path -> value of every override of the physics applied to the set since it was
        loaded (:func:`~exudyn_gearbox.parameters.overrides.override_parameters`), in order; a
        run's overrides of all its parts are :attr:`RunSetup.overrides
        <exudyn_gearbox.parameters.run_setup.RunSetup.overrides>`.
    paper_case : bool
        The set is the paper's gearbox (top-level ``paper_case = true`` in the shipped
        ``default`` and ``printed`` sets; not inherited by a set or file built over them, and
        lost by any override, of the physics or of the run's solver settings and outputs:
        :func:`~exudyn_gearbox.parameters.overrides.override_run`): the validation report then
        runs the cases that compare with the paper's printed values.
    """

    name: str = "default"
    gear: GearParams
    bearings: tuple[BearingParams, ...]
    shafts: ShaftParams
    operating: OperatingPoint
    options: ModelOptions
    sources: dict = field(default_factory=dict, compare=False)
    base: str = field(default="default", compare=False)
    toml: dict | None = field(default=None, repr=False, compare=False)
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
        return replace(self, operating=replace(self.operating, input_speed=input_speed))
