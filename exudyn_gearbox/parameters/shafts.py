"""The shafts of a parameter set (``[shafts]``, and for beam shafts ``[shafts.input]``,
``[shafts.output]`` with their ``segments``), in SI units."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from exudyn_gearbox.errors import ParameterError
from exudyn_gearbox.parameters.checks import (
    check_finite,
    check_int_at_least,
    check_non_negative,
    check_positive,
    label_prefix,
)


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
        check_positive(self, "length", "outer_diameter")
        check_non_negative(self, "inner_diameter")
        if self.inner_diameter >= self.outer_diameter:
            raise ParameterError(f"{label_prefix(self)}inner_diameter = {self.inner_diameter!r} m: must be "
                                 f"smaller than outer_diameter = {self.outer_diameter!r} m")
        wall = 0.5 * (self.outer_diameter - self.inner_diameter)
        if self.inner_diameter > 0.0 and self.outer_diameter / wall > MAX_DIAMETER_TO_WALL:
            largest = self.outer_diameter * (1.0 - 2.0 / MAX_DIAMETER_TO_WALL)
            raise ParameterError(
                f"{label_prefix(self)}inner_diameter = {self.inner_diameter!r} m: leaves a wall of "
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
        where = label_prefix(self)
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
            check_finite(self, name)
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
        check_positive(
            self, "length", "inertia_input", "inertia_output", "torsional_stiffness_input",
            "torsional_stiffness_output",
        )
        check_non_negative(self, "torsional_damping_input", "torsional_damping_output")
        check_int_at_least(self, "elements_per_segment", 1)
        if not isinstance(self.gyroscopic, bool):
            raise ParameterError(f"shafts.gyroscopic = {self.gyroscopic!r}: must be true or false")
        for name in ("young_modulus", "shear_modulus", "density"):
            if getattr(self, name) is not None:
                check_positive(self, name)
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
