"""Localized bearing defects (spalls on a race or a ball) and random cage slip.

A spall is modelled as extra clearance of the ball that is over it, as a function of where that
ball is (Sawalhi & Randall 2008; Epps 1991 for the rectangular and half-sine profiles):

* ``outer``: the spall is fixed in the housing at azimuth ``angle`` (from +x towards +y); ball i
  at azimuth theta_i is over it while |wrap(theta_i - angle)| < Delta / 2, Delta = width / r_o,
  with r_o = (D + d cos a) / 2 the contact radius on the outer race. Balls pass at BPFO.
* ``inner``: the spall turns with the inner ring, at ``angle`` in the ring's frame at t = 0:
  |wrap(theta_i - angle - Omega_s t)| < Delta / 2, Delta = width / r_i, r_i = (D - d cos a) / 2.
  Balls pass at BPFI; the spall moves through the load zone once per shaft turn (f_r sidebands).
* ``ball``: the spall is on ball ``ball``, which spins relative to the cage at
  Omega_b = 2 pi BSF. Its spin angle psi = Omega_b t + angle (0: facing the outer race) brings the
  spall against the outer race (|wrap(psi)| < Delta_b / 2) and the inner race
  (|wrap(psi - pi)| < Delta_b / 2), Delta_b = width / (d / 2): twice per spin, 2 BSF, carried
  round by the cage (FTF sidebands).

Drop profile along the defect, with u in [-1/2, 1/2] the position across it:

* ``rectangular``: ``depth``;
* ``half_sine``: ``depth cos(pi u)``;
* ``ball_path``: the ball of radius r = d / 2 bridging a pit of width w cannot reach a bottom
  deeper than its own sagitta over that chord: ``min(depth, r - sqrt(r^2 - w^2 / 4))`` over the
  whole width (Sawalhi & Randall 2008; the race curvature is neglected, as there).

Cage slip: real cages lag the kinematic speed by 1-2 % and by a varying amount. Revolution k of
the cage (counted from t = 0) runs at w_c (1 - s_k), s_k uniform in [s (1 - v), s (1 + v)] with
the mean slip s (``cage_slip``) and the relative variation v (``cage_slip_variation``). u_k in
[0, 1) comes from a counter-based generator (SplitMix64 of ``seed`` and k), so the cage angle is
a pure function of t that both backends evaluate identically; the revolution start times are
tabulated for the run (:func:`slip_table`) and continued beyond the table by the same formula.

References
----------
Sawalhi, N., Randall, R. B. (2008). Simulating gear and bearing interactions in the presence of
faults, Part I. Mechanical Systems and Signal Processing 22, 1924-1951.
Epps, I. K. (1991). An investigation into vibrations excited by discrete faults in rolling
element bearings. PhD thesis, University of Canterbury.
Steele, G. L., Lea, D., Flood, C. H. (2014). Fast splittable pseudorandom number generators.
OOPSLA 2014 (SplitMix64).
"""

from __future__ import annotations

import math

import numpy as np

from exudyn_gearbox._compiled import njit
from exudyn_gearbox.parameters.core import DEFECT_LOCATIONS, DEFECT_PROFILES

LOCATIONS, PROFILES = DEFECT_LOCATIONS, DEFECT_PROFILES
LOCATION_CODE = {"none": 0, "outer": 1, "inner": 2, "ball": 3}
PROFILE_CODE = {"rectangular": 0, "half_sine": 1, "ball_path": 2}

_MASK64 = (1 << 64) - 1


def contact_radius(bearing, location: str) -> float:
    """Radius along which a spall's width is measured [m]: the outer- or inner-race contact
    radius (D +- d cos a) / 2, or the ball radius d / 2 for a ball spall."""
    d, pitch_d = bearing.ball_diameter, bearing.pitch_diameter
    if location == "outer":
        return 0.5 * (pitch_d + d * math.cos(bearing.contact_angle))
    if location == "inner":
        return 0.5 * (pitch_d - d * math.cos(bearing.contact_angle))
    if location == "ball":
        return 0.5 * d
    raise ValueError(f"location = {location!r}: must be one of {', '.join(LOCATIONS)}")


def effective_depth(bearing, depth: float, width: float, profile: str) -> float:
    """Largest extra clearance the spall gives [m] (``ball_path``: capped by the ball's sagitta)."""
    if profile == "ball_path":
        r = 0.5 * bearing.ball_diameter
        return min(depth, r - math.sqrt(r * r - 0.25 * width * width))
    return depth


def ball_spacing(bearing, location: str) -> float:
    """Arc between neighbouring balls at the spall's contact radius [m] (a ball: its circumference)."""
    if location == "ball":
        return math.pi * bearing.ball_diameter
    return 2.0 * math.pi * contact_radius(bearing, location) / bearing.balls


def check_defect(bearing, defect, where: str) -> None:
    """Refuse a spall the model cannot represent (raises ParameterError naming the key).

    The depth must not exceed the ball radius, the width must be below the ball spacing at the
    contact radius (two balls would sit in one spall) and below the ball diameter (the ball
    path would have no sagitta), and the ball index must name a ball.
    """
    from exudyn_gearbox.errors import ParameterError

    r = 0.5 * bearing.ball_diameter
    if defect.depth > r:
        raise ParameterError(f"{where}.depth = {defect.depth!r} m: must not exceed the ball radius "
                             f"{r:.6g} m")
    spacing = ball_spacing(bearing, defect.location)
    limit = min(spacing, bearing.ball_diameter)
    if defect.width >= limit:
        what = "ball spacing" if spacing <= bearing.ball_diameter else "ball diameter"
        raise ParameterError(f"{where}.width = {defect.width!r} m: must be smaller than the {what} "
                             f"{limit:.6g} m at the contact radius")
    if defect.location == "ball" and not 0 <= defect.ball < bearing.balls:
        raise ParameterError(f"{where}.ball = {defect.ball!r}: must be a ball index in 0..{bearing.balls - 1}")


# --------------------------------------------------------------------------- cage slip
def splitmix64_uniform(seed: int, k: int) -> float:
    """u_k in [0, 1) of revolution k from the counter-based generator (plain Python, the
    reference of :func:`_uniform_kernel`)."""
    z = (seed * 0x9E3779B97F4A7C15 + (k + 1) * 0xBF58476D1CE4E5B9) & _MASK64
    z = ((z ^ (z >> 30)) * 0xBF58476D1CE4E5B9) & _MASK64
    z = ((z ^ (z >> 27)) * 0x94D049BB133111EB) & _MASK64
    z ^= z >> 31
    return (z >> 11) * (1.0 / 9007199254740992.0)


def revolution_slip(seed: int, k: int, slip: float, variation: float) -> float:
    """s_k of cage revolution k [-]."""
    return slip * (1.0 + variation * (2.0 * splitmix64_uniform(seed, k) - 1.0))


def slip_table(seed: int, slip: float, variation: float, cage_speed: float, revolutions: int) -> np.ndarray:
    """Start times T_0 = 0, T_1, ... T_revolutions of the cage revolutions with slip [s]."""
    periods = [2.0 * math.pi / (cage_speed * (1.0 - revolution_slip(seed, k, slip, variation)))
               for k in range(revolutions)]
    return np.concatenate(([0.0], np.cumsum(periods)))


def cage_angle_reference(t: float, phase: float, cage_speed: float, seed: int, slip: float,
                         variation: float) -> float:
    """Cage angle at t [rad] with slip, by summing the revolutions one by one (reference)."""
    if slip == 0.0:
        return cage_speed * t + phase
    start, k = 0.0, 0
    while True:
        speed = cage_speed * (1.0 - revolution_slip(seed, k, slip, variation))
        period = 2.0 * math.pi / speed
        if t < start + period:
            return phase + 2.0 * math.pi * k + speed * (t - start)
        start += period
        k += 1


@njit(inline="always")
def _uniform_kernel(seed, k):
    """SplitMix64 of (seed, k) -> [0, 1), in uint64 arithmetic (wraps as the reference masks)."""
    z = np.uint64(seed) * np.uint64(0x9E3779B97F4A7C15) + np.uint64(k + 1) * np.uint64(0xBF58476D1CE4E5B9)
    z = (z ^ (z >> np.uint64(30))) * np.uint64(0xBF58476D1CE4E5B9)
    z = (z ^ (z >> np.uint64(27))) * np.uint64(0x94D049BB133111EB)
    z = z ^ (z >> np.uint64(31))
    return float(z >> np.uint64(11)) * (1.0 / 9007199254740992.0)


@njit(inline="always")
def cage_angle_kernel(t, phase, cage_speed, seed, slip, variation, starts, n_starts):
    """Cage angle at t [rad]: w_c t + phase without slip; with slip, revolution k = the one with
    T_k <= t < T_{k+1} from the table ``starts[:n_starts]`` (continued beyond it)."""
    if slip == 0.0:
        return cage_speed * t + phase
    k = int(t * cage_speed * (1.0 - slip) / (2.0 * math.pi))
    if k > n_starts - 2:
        k = n_starts - 2
    while k > 0 and starts[k] > t:
        k -= 1
    while k < n_starts - 2 and starts[k + 1] <= t:
        k += 1
    start = starts[k]
    while True:
        speed = cage_speed * (1.0 - slip * (1.0 + variation * (2.0 * _uniform_kernel(seed, k) - 1.0)))
        period = 2.0 * math.pi / speed
        if t < start + period or k < n_starts - 2:
            return phase + 2.0 * math.pi * k + speed * (t - start)
        start += period
        k += 1


# --------------------------------------------------------------------------- spall drop
@njit(inline="always")
def _wrapped(rel_angle):
    """``rel_angle`` [rad] wrapped into [-pi, pi)."""
    return rel_angle - 2.0 * math.pi * math.floor(rel_angle / (2.0 * math.pi) + 0.5)


@njit(inline="always")
def in_defect_zone(rel_angle, half_width):
    """Whether angular offset ``rel_angle`` [rad] from the spall's centre (any multiple of
    2 pi) lies over the spall of half angular width ``half_width`` [rad] (edges outside)."""
    u = _wrapped(rel_angle)
    return -half_width < u < half_width


@njit(inline="always")
def defect_shape(rel_angle, half_width, depth, profile):
    """The drop profile [m] at ``rel_angle`` without the test for the spall's edges: inside the
    spall it is :func:`defect_drop`; beyond the edges it continues the profile smoothly (what
    rk4-aligned uses within a sub-step that ends at an edge, so that the stage evaluations of
    that sub-step see one smooth force)."""
    u = _wrapped(rel_angle)
    if profile == 1:
        return depth * math.cos(0.5 * math.pi * u / half_width)
    return depth


@njit(inline="always")
def defect_drop(rel_angle, half_width, depth, profile):
    """Extra clearance [m] at angular offset ``rel_angle`` [rad] from the spall's centre (any
    multiple of 2 pi), half angular width ``half_width`` [rad], ``profile`` code of
    :data:`PROFILE_CODE`."""
    if depth == 0.0 or not in_defect_zone(rel_angle, half_width):
        return 0.0
    return defect_shape(rel_angle, half_width, depth, profile)


def defect_drop_reference(rel_angle, half_width: float, depth: float, profile: str):
    """:func:`defect_drop` in numpy (vectorised over ``rel_angle``)."""
    u = np.angle(np.exp(1j * np.asarray(rel_angle, dtype=float)))
    inside = np.abs(u) < half_width
    shape = np.cos(0.5 * np.pi * u / half_width) if profile == "half_sine" else np.ones_like(u)
    return np.where(inside & (depth != 0.0), depth * shape, 0.0)
