"""The ball bearings of a parameter set (``[bearings.N]``) and their localized defects
(``[bearings.N.defect]``), in SI units (angles in radians; ``_deg`` keys in files)."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from exudyn_gearbox.errors import ParameterError
from exudyn_gearbox.parameters.checks import (
    ANGLE,
    CONTACT_ANGLE_MAX_DEG,
    check_angle,
    check_int_at_least,
    check_non_negative,
    check_phase,
    check_positive,
    label_prefix,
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
            raise ParameterError(f"{label_prefix(self)}location = {self.location!r}: must be one of "
                                 f"{', '.join(repr(x) for x in DEFECT_LOCATIONS)}")
        if self.profile not in DEFECT_PROFILES:
            raise ParameterError(f"{label_prefix(self)}profile = {self.profile!r}: must be one of "
                                 f"{', '.join(repr(x) for x in DEFECT_PROFILES)}")
        check_phase(self, "angle")
        check_non_negative(self, "width", "depth")
        check_int_at_least(self, "ball", 0)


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
            raise ParameterError(f"{label_prefix(self)}designation = {self.designation!r}: must be a non-empty string")
        check_int_at_least(self, "balls", 3)
        check_positive(
            self, "ball_diameter", "pitch_diameter", "contact_exponent", "young_modulus",
            "mass_inner", "mass_outer", "mass_resonator", "stiffness_inner_x",
            "stiffness_inner_y", "stiffness_outer_x", "stiffness_outer_y", "stiffness_resonator",
        )
        check_non_negative(
            self, "radial_clearance", "damping_inner_x", "damping_inner_y", "damping_outer_x",
            "damping_outer_y", "damping_resonator",
        )
        check_phase(self, "cage_phase")
        check_angle(self, "contact_angle", 0.0, CONTACT_ANGLE_MAX_DEG, high_open=True)
        if self.ball_diameter >= self.pitch_diameter:
            raise ParameterError(
                f"{label_prefix(self)}ball_diameter = {self.ball_diameter!r} m: must be smaller than "
                f"pitch_diameter = {self.pitch_diameter!r} m"
            )
        if self.balls * self.ball_diameter >= math.pi * self.pitch_diameter:
            raise ParameterError(
                f"{label_prefix(self)}balls = {self.balls}: {self.balls} balls of "
                f"{self.ball_diameter * 1e3:.4g} mm do not fit on a {self.pitch_diameter * 1e3:.4g}"
                " mm pitch circle"
            )
        for name in ("groove_ratio_inner", "groove_ratio_outer"):
            if not 0.5 < getattr(self, name) < 1.0:
                raise ParameterError(f"{label_prefix(self)}{name} = {getattr(self, name)!r}: must be in (0.5, 1)")
        if not 0.0 < self.poisson_ratio < 0.5:
            raise ParameterError(f"{label_prefix(self)}poisson_ratio = {self.poisson_ratio!r}: must be in (0, 0.5)")
        if self.hertz_constant is not None:
            check_positive(self, "hertz_constant")
        if not 0.0 <= self.cage_slip < 0.1:
            raise ParameterError(f"{label_prefix(self)}cage_slip = {self.cage_slip!r}: must be in [0, 0.1) "
                                 "(real cages slip by 1-2 %)")
        if not 0.0 <= self.cage_slip_variation <= 1.0:
            raise ParameterError(f"{label_prefix(self)}cage_slip_variation = {self.cage_slip_variation!r}: "
                                 "must be in [0, 1]")
        if not (isinstance(self.cage_slip_seed, int) and 0 <= self.cage_slip_seed < 2**53):
            raise ParameterError(f"{label_prefix(self)}cage_slip_seed = {self.cage_slip_seed!r}: must be an "
                                 "integer in [0, 2^53)")
        if self.linear_stiffness is not None:
            check_positive(self, "linear_stiffness")
        if self.linear_damping is not None:
            check_non_negative(self, "linear_damping")

    @property
    def clearance(self) -> float:
        """Clearance c_bw of Eq. 5 per ball at the concentric position [m]: P_d / 2."""
        return 0.5 * self.radial_clearance
