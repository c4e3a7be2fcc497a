"""The radii of an unshifted involute spur gear and the centre distance of a pair [m].

The one coding of these formulas: :meth:`GearPairGeometry.from_params
<exudyn_gearbox.physics.gear_geometry.GearPairGeometry.from_params>` (the physics of a pair)
and the gear-train kinematics (:mod:`~exudyn_gearbox.parameters.train_kinematics`: shaft
positions, base radii of the torque path) both call them, so that a train's shaft positions
and its meshes' nominal centre distances agree to the bit. They live in the parameters
package because the parameters import nothing from ``physics``.

References
----------
.. [1] ISO 21771:2007, Gears - Cylindrical involute gears and gear pairs - Concepts and
   geometry: reference diameter d = m z, base diameter d_b = d cos(alpha), centre distance
   of an unshifted external pair a = (d_1 + d_2) / 2.
"""

from __future__ import annotations

import math


def pitch_radius(module: float, teeth: int) -> float:
    """Reference (pitch) radius r = m z / 2 [m] of a gear of module ``module`` [m] and
    ``teeth`` teeth [-]."""
    return 0.5 * module * teeth


def base_radius(module: float, teeth: int, pressure_angle: float) -> float:
    """Base radius r_b = r cos(alpha) [m]; ``pressure_angle`` alpha [rad]."""
    return pitch_radius(module, teeth) * math.cos(pressure_angle)


def centre_distance(module: float, teeth_1: int, teeth_2: int) -> float:
    """Nominal centre distance a = r_1 + r_2 = m (z_1 + z_2) / 2 [m] of an unshifted external
    pair (the operating centre distance of standard gears without profile shift)."""
    return pitch_radius(module, teeth_1) + pitch_radius(module, teeth_2)
