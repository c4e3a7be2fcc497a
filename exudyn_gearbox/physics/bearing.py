"""Deep-groove ball bearing: Hertz contact constant, ball kinematics and contact force.

Implements Eq. 2-5 and Eq. 7 of the paper, with these readings (``docs/bearings_and_coupling.md``):

* Eq. 3 switches on a ball when its contact deformation is positive; the printed
  condition ``delta_i > 0`` names a symbol that is defined nowhere and is read as
  ``eps_i > 0`` (Eq. 5).
* Eq. 5, ``eps_i = dx cos(th_i) + dy sin(th_i) - c_bw`` with ``dx = x_s - x_p``,
  ``dy = y_s - y_p``. ``c_bw`` is :attr:`BearingParams.clearance`, half the radial
  internal clearance P_d (Harris & Kotzalas: ``delta_psi = delta_r cos(psi) - P_d / 2``).
* Eq. 2 gives ``F = k_re sum eps_i^n (cos th_i, sin th_i)``. It enters the inner-ring
  equation of Eq. 1 as ``+F`` on the left-hand side (a restoring force: a positive ``dx``
  gives a positive ``F_x``) and the outer-ring equation as ``-F``. The force *acting on*
  the inner ring is therefore ``-F`` and on the outer ring ``+F``.
* Eq. 4 is the cage kinematics: the balls are carried at the cage speed,
  ``w_c = (1 - d/D cos a) w_s / 2 = 2 pi FTF``.
* Eq. 7, ``f_o = 0.5 f_r (1 - d/D)``, is the fundamental train (cage) frequency FTF, not
  the outer-race ball-pass frequency; ``BPFO = Z FTF``.
* The paper gives no ``k_re``. :func:`hertz_constant` computes it from the internal
  geometry by Hertz point-contact theory (inner and outer contact in series) unless
  :attr:`BearingParams.hertz_constant` is set.

References
----------
.. [1] T. A. Harris, M. N. Kotzalas, *Rolling Bearing Analysis: Essential Concepts of
   Bearing Technology*, 5th ed., CRC Press, 2006 (Ch. 2 macrogeometry and kinematics,
   Ch. 6 contact stress and deformation, Ch. 7 load distribution).
.. [2] B. J. Hamrock, D. E. Brewe, "Simplified solution for stresses and deformations",
   *J. Lubrication Technology* 105 (1983) 171-177.
.. [3] ISO 5753-1:2009, Rolling bearings - Internal clearance - Radial internal clearance
   for radial bearings.
.. [4] The paper: "Dynamic Model Used for Describing the Coupled Vibration of Gear Pair and
   Bearing in the Gearbox", Eq. 2-7.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache

from exudyn_gearbox._compiled import njit
import numpy as np

from exudyn_gearbox.parameters.core import BearingParams
from exudyn_gearbox.physics.bearing_defects import defect_drop, defect_shape

__all__ = [
    "BearingFrequencies",
    "ball_angles",
    "bearing_force",
    "bearing_force_kernel",
    "cage_angular_speed",
    "characteristic_frequencies",
    "ellipticity_from_curvature_difference",
    "hertz_constant",
    "hertz_contact_constants",
    "load_zone",
    "series_constant",
]


# --------------------------------------------------------------------------------------
# Hertz point contact
# --------------------------------------------------------------------------------------
def _curvature_difference_of_kappa(kappa: float) -> float:
    """Hertz curvature difference F(rho) for the ellipticity kappa = a/b >= 1 [-]."""
    from scipy.special import ellipe, ellipk  # imported when needed: a second of start-up

    m = 1.0 - 1.0 / (kappa * kappa)  # parameter m = e^2 of scipy's ellipk/ellipe
    big_e = ellipe(m)
    big_k = ellipk(m)
    return ((kappa * kappa + 1.0) * big_e - 2.0 * big_k) / ((kappa * kappa - 1.0) * big_e)


def ellipticity_from_curvature_difference(f_rho: float) -> dict:
    """Solve the Hertz relation F(rho) = [(k^2 + 1) E - 2 K] / [(k^2 - 1) E] for k.

    Parameters
    ----------
    f_rho : float
        Curvature difference F(rho) [-], in [0, 1).

    Returns
    -------
    dict
        ``kappa`` (ellipticity a/b [-]), ``K`` and ``E`` (complete elliptic integrals of the
        first and second kind of modulus e = sqrt(1 - 1/kappa^2) [-]), ``a_star``,
        ``b_star`` and ``delta_star`` (Harris' dimensionless semi-axes and deflection [-]).

    References
    ----------
    Harris & Kotzalas (2006), Ch. 6: F(rho), a*, b*, delta*.
    """
    if not 0.0 <= f_rho < 1.0:
        raise ValueError(f"curvature difference F(rho) = {f_rho!r}: must be in [0, 1)")
    from scipy.optimize import brentq
    from scipy.special import ellipe, ellipk
    if f_rho < 1e-6:
        # near-circular contact: F(rho) = 3/4 (k - 1) + O((k - 1)^2)
        kappa = 1.0 + 4.0 / 3.0 * f_rho
        m = 1.0 - 1.0 / kappa**2
        big_k, big_e = float(ellipk(m)), float(ellipe(m))
    else:
        # F(kappa) rises monotonically from 0 (kappa = 1) towards 1 (kappa -> inf).
        lo, hi = 1.0 + 1e-6, 2.0
        while _curvature_difference_of_kappa(hi) < f_rho:
            hi *= 2.0
            if hi > 1e7:  # F(rho) this close to 1 is a line contact, not a ball bearing
                raise ValueError(f"curvature difference F(rho) = {f_rho!r} is too close to 1")
        kappa = brentq(
            lambda k: _curvature_difference_of_kappa(k) - f_rho, lo, hi, xtol=1e-14, rtol=1e-14
        )
        m = 1.0 - 1.0 / kappa**2
        big_k, big_e = float(ellipk(m)), float(ellipe(m))
    a_star = (2.0 * kappa**2 * big_e / math.pi) ** (1.0 / 3.0)
    b_star = (2.0 * big_e / (math.pi * kappa)) ** (1.0 / 3.0)
    delta_star = 2.0 * big_k / math.pi * (math.pi / (2.0 * kappa**2 * big_e)) ** (1.0 / 3.0)
    return {
        "kappa": float(kappa),
        "K": float(big_k),
        "E": float(big_e),
        "a_star": float(a_star),
        "b_star": float(b_star),
        "delta_star": float(delta_star),
    }


def _race_curvatures(d: float, pitch: float, alpha: float, groove_ratio: float,
                     inner: bool) -> dict:
    """Principal curvatures of the ball-race contact (Harris & Kotzalas, Ch. 2) [1/m]."""
    gamma = d * math.cos(alpha) / pitch
    rho_ball = 2.0 / d  # rho_I1 = rho_I2
    if inner:
        rho_race_1 = 2.0 / d * gamma / (1.0 - gamma)  # convex raceway, rolling direction
    else:
        rho_race_1 = -2.0 / d * gamma / (1.0 + gamma)  # concave raceway, rolling direction
    rho_race_2 = -1.0 / (groove_ratio * d)  # concave groove, transverse direction
    sum_rho = 2.0 * rho_ball + rho_race_1 + rho_race_2
    f_rho = (rho_race_1 - rho_race_2) / sum_rho  # (rho_I1 - rho_I2) = 0 for a ball
    return {
        "gamma": gamma,
        "sum_rho": sum_rho,
        "F_rho": f_rho,
        "R_x": 1.0 / (rho_ball + rho_race_1),  # effective radius, rolling direction
        "R_y": 1.0 / (rho_ball + rho_race_2),  # effective radius, transverse direction
    }


def _contact_constant(sum_rho: float, delta_star: float, young: float, poisson: float) -> float:
    """K of Q = K delta^1.5 for one contact of two bodies of the same steel [N/m^1.5].

    From delta = delta*/2 (3 Q eta / (2 sum_rho))^(2/3) sum_rho with
    eta = 2 (1 - nu^2) / E: K = (2/delta*)^1.5 * 2 / (3 eta) / sqrt(sum_rho).
    """
    eta = 2.0 * (1.0 - poisson**2) / young
    return (2.0 / delta_star) ** 1.5 * 2.0 / (3.0 * eta) / math.sqrt(sum_rho)


def series_constant(k_inner: float, k_outer: float) -> float:
    """Two Hertz contacts in series: K = [(1/K_i)^(2/3) + (1/K_o)^(2/3)]^(-3/2) [N/m^1.5].

    The two contacts carry the same ball load Q and their deflections add,
    delta = (Q/K_i)^(2/3) + (Q/K_o)^(2/3) = (Q/K)^(2/3).
    """
    return ((1.0 / k_inner) ** (2.0 / 3.0) + (1.0 / k_outer) ** (2.0 / 3.0)) ** -1.5


@lru_cache(maxsize=64)
def _hertz_constants_cached(d: float, pitch: float, alpha: float, f_i: float, f_o: float,
                            young: float, poisson: float) -> tuple:
    out = {}
    for name, f, inner in (("inner", f_i, True), ("outer", f_o, False)):
        curv = _race_curvatures(d, pitch, alpha, f, inner)
        ell = ellipticity_from_curvature_difference(curv["F_rho"])
        k = _contact_constant(curv["sum_rho"], ell["delta_star"], young, poisson)
        out[f"K_{name}"] = k
        out[f"sum_rho_{name}"] = curv["sum_rho"]
        out[f"F_rho_{name}"] = curv["F_rho"]
        out[f"R_x_{name}"] = curv["R_x"]
        out[f"R_y_{name}"] = curv["R_y"]
        out[f"kappa_{name}"] = ell["kappa"]
        out[f"ellip_K_{name}"] = ell["K"]
        out[f"ellip_E_{name}"] = ell["E"]
        out[f"a_star_{name}"] = ell["a_star"]
        out[f"b_star_{name}"] = ell["b_star"]
        out[f"delta_star_{name}"] = ell["delta_star"]
    out["gamma"] = d * math.cos(alpha) / pitch
    out["K_total"] = series_constant(out["K_inner"], out["K_outer"])
    return tuple(out.items())


def hertz_contact_constants(bearing: BearingParams) -> dict:
    """Hertz point-contact data of the inner and outer race contacts of one ball.

    Parameters
    ----------
    bearing : BearingParams
        Bearing geometry (ball and pitch diameter, contact angle, groove ratios) and the
        elastic constants of balls and races (taken equal).

    Returns
    -------
    dict
        ``K_inner``, ``K_outer`` [N/m^1.5]: load-deflection constants of the two contacts
        (``Q = K delta^1.5``); ``K_total`` [N/m^1.5]: both in series;
        ``sum_rho_*`` [1/m]: curvature sums; ``F_rho_*`` [-]: curvature differences;
        ``R_x_*``, ``R_y_*`` [m]: effective radii in the rolling and transverse directions;
        ``kappa_*`` [-]: ellipticities a/b; ``ellip_K_*``, ``ellip_E_*`` [-]: complete
        elliptic integrals; ``a_star_*``, ``b_star_*``, ``delta_star_*`` [-]: Harris'
        dimensionless semi-axes and deflection; ``gamma`` [-] = d cos(a) / D.
        ``*`` is ``inner`` or ``outer``. This is always the geometric value; it ignores
        :attr:`BearingParams.hertz_constant`.

    Notes
    -----
    Curvatures (ball: I, raceway: II; 1: rolling direction, 2: transverse), with
    gamma = d cos(a) / D: rho_I1 = rho_I2 = 2/d; inner race rho_II1 = 2/d gamma/(1 - gamma),
    outer race rho_II1 = -2/d gamma/(1 + gamma); rho_II2 = -1/(f d). The ellipticity
    solves F(rho) = [(k^2 + 1) E(e) - 2 K(e)] / [(k^2 - 1) E(e)], e^2 = 1 - 1/k^2, and
    delta* = 2 K / pi (pi / (2 k^2 E))^(1/3). For steel (E = 207.5 GPa, nu = 0.3) the
    constant reduces to Harris' K = 2.15e5 (sum rho)^(-1/2) (delta*)^(-3/2) [N, mm].

    References
    ----------
    Harris & Kotzalas (2006), Ch. 2 and 6; Hamrock & Brewe (1983) for an independent
    approximation of k, E and K.
    """
    items = _hertz_constants_cached(
        float(bearing.ball_diameter), float(bearing.pitch_diameter),
        float(bearing.contact_angle), float(bearing.groove_ratio_inner),
        float(bearing.groove_ratio_outer), float(bearing.young_modulus),
        float(bearing.poisson_ratio),
    )
    return dict(items)


def hertz_constant(bearing: BearingParams) -> float:
    """Load-deflection constant k_re of Eq. 2 [N/m^1.5].

    Parameters
    ----------
    bearing : BearingParams
        The bearing.

    Returns
    -------
    float
        ``bearing.hertz_constant`` if it is set, else the Hertz point-contact constant of
        the inner and outer race contacts in series,
        ``K = [(1/K_i)^(2/3) + (1/K_o)^(2/3)]^(-3/2)`` (:func:`hertz_contact_constants`).

    References
    ----------
    Harris & Kotzalas (2006), Ch. 6 and 7.
    """
    if bearing.hertz_constant is not None:
        return float(bearing.hertz_constant)
    return hertz_contact_constants(bearing)["K_total"]


# --------------------------------------------------------------------------------------
# Kinematics and characteristic frequencies
# --------------------------------------------------------------------------------------
@dataclass(frozen=True)
class BearingFrequencies:
    """Characteristic frequencies of a bearing with the inner ring rotating [Hz].

    Attributes
    ----------
    ftf : float
        Fundamental train (cage) frequency [Hz]; the paper's Eq. 7 "f_o".
    bpfo : float
        Ball-pass frequency of the outer race, Z FTF [Hz].
    bpfi : float
        Ball-pass frequency of the inner race [Hz].
    bsf : float
        Ball spin frequency (one ball revolution relative to the cage) [Hz].
    """

    ftf: float
    bpfo: float
    bpfi: float
    bsf: float

    def lines(self) -> dict[str, float]:
        """``{"ftf", "bpfo", "bpfi", "bsf"}`` [Hz]: the form a result's metadata and the
        named-frequency registry take them in."""
        return {"ftf": self.ftf, "bpfo": self.bpfo, "bpfi": self.bpfi, "bsf": self.bsf}


def characteristic_frequencies(bearing: BearingParams, shaft_speed_hz: float) -> BearingFrequencies:
    """FTF, BPFO, BPFI and BSF for the inner ring at ``shaft_speed_hz``, outer ring fixed.

    Parameters
    ----------
    bearing : BearingParams
        Ball count Z, ball diameter d, pitch diameter D, contact angle a.
    shaft_speed_hz : float
        Inner-ring (shaft) rotation frequency f [Hz].

    Returns
    -------
    BearingFrequencies
        ``FTF = f/2 (1 - d/D cos a)``, ``BPFO = Z FTF = Z/2 f (1 - d/D cos a)``,
        ``BPFI = Z/2 f (1 + d/D cos a)``, ``BSF = D/(2 d) f (1 - (d/D)^2 cos^2 a)`` [Hz].

    References
    ----------
    Harris & Kotzalas (2006), Ch. 2 (kinematic speeds); the paper's Eq. 7 is the FTF.
    """
    f = float(shaft_speed_hz)
    ratio = bearing.ball_diameter / bearing.pitch_diameter * math.cos(bearing.contact_angle)
    z = bearing.balls
    ftf = 0.5 * f * (1.0 - ratio)
    return BearingFrequencies(
        ftf=ftf,
        bpfo=z * ftf,
        bpfi=0.5 * z * f * (1.0 + ratio),
        bsf=bearing.pitch_diameter / (2.0 * bearing.ball_diameter) * f * (1.0 - ratio**2),
    )


def cage_angular_speed(bearing: BearingParams, shaft_speed_hz: float) -> float:
    """Cage angular speed w_c = 2 pi FTF = (1 - d/D cos a) w_s / 2 (Eq. 4) [rad/s].

    Parameters
    ----------
    bearing : BearingParams
        The bearing.
    shaft_speed_hz : float
        Inner-ring rotation frequency [Hz]; w_s = 2 pi ``shaft_speed_hz``.

    Returns
    -------
    float
        [rad/s]. Eq. 4 prints (1 - d/D); the cos a factor is 1 for the deep-groove
        bearings of the paper (a = 0).
    """
    return 2.0 * math.pi * characteristic_frequencies(bearing, shaft_speed_hz).ftf


def _pitch_angles(balls: int) -> np.ndarray:
    return 2.0 * np.pi * np.arange(balls) / balls


def ball_angles(bearing: BearingParams, shaft_speed_hz: float, t) -> np.ndarray:
    """Azimuths of the balls, Eq. 4: th_i = 2 pi i / Z + w_c t + cage_phase [rad].

    Parameters
    ----------
    bearing : BearingParams
        Ball count Z and ``cage_phase`` (theta_0 of Eq. 4) [rad].
    shaft_speed_hz : float
        Inner-ring rotation frequency [Hz].
    t : float or array_like
        Time [s].

    Returns
    -------
    numpy.ndarray
        Shape (Z,) for a scalar ``t``, (len(t), Z) for a 1-D ``t`` (in general
        ``t.shape + (Z,)``) [rad], not wrapped. Ball i = 0..Z-1 is the paper's i = 1..Z.
    """
    cage = cage_angular_speed(bearing, shaft_speed_hz) * np.asarray(t, dtype=float)
    cage = cage + bearing.cage_phase
    return _pitch_angles(bearing.balls) + cage[..., None]


# --------------------------------------------------------------------------------------
# Contact force
# --------------------------------------------------------------------------------------
# Two codings of Eq. 2-5 only: the numpy reference (_ball_loads and bearing_force, which
# load_zone reuses) and the compiled bearing_force_rotating (bearing_force_kernel wraps it).
def _ball_loads(bearing: BearingParams, shaft_speed_hz: float, t, dx, dy, k: float):
    """Ball azimuths th_i (Eq. 4), deformations eps_i (Eq. 5) and loads Q_i (Eq. 3) [rad, m, N]."""
    theta = ball_angles(bearing, shaft_speed_hz, t)
    dx = np.asarray(dx, dtype=float)[..., None]
    dy = np.asarray(dy, dtype=float)[..., None]
    eps = dx * np.cos(theta) + dy * np.sin(theta) - bearing.clearance
    q = k * np.where(eps > 0.0, eps, 0.0) ** bearing.contact_exponent
    return theta, eps, q


def bearing_force(bearing: BearingParams, shaft_speed_hz: float, t, dx, dy,
                  k_re: float | None = None):
    """Ball-bearing contact force of Eq. 2-5, summed over all balls (numpy).

    Parameters
    ----------
    bearing : BearingParams
        The bearing (Z, d, D, clearance, exponent n, cage phase).
    shaft_speed_hz : float
        Inner-ring rotation frequency [Hz] (sets the cage angle of Eq. 4).
    t : float or array_like
        Time [s].
    dx, dy : float or array_like
        Inner-ring minus outer-ring displacement, ``x_s - x_p`` and ``y_s - y_p`` [m].
        ``t``, ``dx`` and ``dy`` broadcast against each other.
    k_re : float, optional
        Load-deflection constant [N/m^n]; default :func:`hertz_constant` (bearing).

    Returns
    -------
    (F_x, F_y) : tuple of float (or of numpy.ndarray for array input)
        The force of Eq. 2 [N], ``F = k_re sum_i max(eps_i, 0)^n (cos th_i, sin th_i)`` with
        ``eps_i = dx cos th_i + dy sin th_i - c_bw``. It enters Eq. 1 as ``+F`` in the
        inner-ring and ``-F`` in the outer-ring equation (left-hand side): positive ``dx``
        gives positive ``F_x``, a force that pushes the inner ring back.

    References
    ----------
    The paper, Eq. 2-5; Harris & Kotzalas (2006), Ch. 7.
    """
    k = hertz_constant(bearing) if k_re is None else float(k_re)
    theta, _, q = _ball_loads(bearing, shaft_speed_hz, t, dx, dy, k)
    fx = np.sum(q * np.cos(theta), axis=-1)
    fy = np.sum(q * np.sin(theta), axis=-1)
    if fx.ndim == 0:
        return float(fx), float(fy)
    return fx, fy


def load_zone(bearing: BearingParams, shaft_speed_hz: float, t: float, dx: float,
              dy: float) -> dict:
    """Which balls carry load at one instant, with their deformations and loads.

    Parameters
    ----------
    bearing : BearingParams
        The bearing.
    shaft_speed_hz : float
        Inner-ring rotation frequency [Hz].
    t : float
        Time [s] (scalar).
    dx, dy : float
        ``x_s - x_p``, ``y_s - y_p`` [m].

    Returns
    -------
    dict
        ``angles`` [rad] (Z,): ball azimuths wrapped to [0, 2 pi); ``deformation`` [m] (Z,):
        eps_i of Eq. 5 (negative: gap); ``loaded`` (Z,) bool: eps_i > 0; ``loads`` [N] (Z,):
        Q_i = k_re eps_i^n (0 when unloaded); ``n_loaded`` [-]; ``max_load`` [N];
        ``radial_displacement`` [m] = |(dx, dy)|; ``load_direction`` [rad] = atan2(dy, dx);
        ``half_angle`` [rad]: the load-zone half angle psi_l, cos(psi_l) = c_bw / delta_r
        (Harris & Kotzalas, Ch. 7), 0 when delta_r <= c_bw (no ball loaded);
        ``k_re`` [N/m^n]; ``force`` (F_x, F_y) [N] as :func:`bearing_force`.
    """
    if np.ndim(t) or np.ndim(dx) or np.ndim(dy):
        raise ValueError("load_zone takes scalar t, dx and dy")
    k = hertz_constant(bearing)
    theta, eps, loads = _ball_loads(bearing, shaft_speed_hz, t, dx, dy, k)
    loaded = eps > 0.0
    delta_r = math.hypot(float(dx), float(dy))
    c = bearing.clearance
    if delta_r > c:
        half_angle = math.acos(c / delta_r)
    else:
        half_angle = 0.0
    return {
        "angles": np.mod(theta, 2.0 * np.pi),
        "deformation": eps,
        "loaded": loaded,
        "loads": loads,
        "n_loaded": int(np.count_nonzero(loaded)),
        "max_load": float(loads.max()),
        "radial_displacement": delta_r,
        "load_direction": math.atan2(float(dy), float(dx)),
        "half_angle": half_angle,
        "k_re": k,
        "force": bearing_force(bearing, shaft_speed_hz, t, dx, dy, k),
    }


@njit
def bearing_force_kernel(dx: float, dy: float, cage_angle: float, balls: int, clearance: float,
                         k_re: float, exponent: float) -> tuple[float, float]:
    """Compiled Eq. 2-5 for the right-hand side (same result as :func:`bearing_force`).

    Parameters
    ----------
    dx, dy : float
        ``x_s - x_p``, ``y_s - y_p`` [m].
    cage_angle : float
        ``cage_angular_speed * t + cage_phase`` [rad]; ball i = 0..Z-1 sits at
        ``2 pi i / Z + cage_angle``.
    balls : int
        Ball count Z [-].
    clearance : float
        c_bw of Eq. 5 [m] (:attr:`BearingParams.clearance`).
    k_re : float
        Load-deflection constant [N/m^n].
    exponent : float
        Exponent n [-] (1.5).

    Returns
    -------
    (F_x, F_y) : tuple of float
        [N], sign convention as :func:`bearing_force`.
    """
    pitch = 2.0 * np.pi / balls
    return bearing_force_rotating(dx, dy, math.cos(cage_angle), math.sin(cage_angle),
                                  math.cos(pitch), math.sin(pitch), balls, clearance, k_re, exponent)


@njit
def bearing_force_rotating(dx: float, dy: float, cos_cage: float, sin_cage: float,
                           cos_pitch: float, sin_pitch: float, balls: int, clearance: float,
                           k_re: float, exponent: float) -> tuple[float, float]:
    """:func:`bearing_force_kernel` with the trigonometry of the cage angle and the ball pitch
    2 pi / Z given, for callers that have them at hand (the right-hand side precomputes the
    pitch terms).

    The ball directions are generated by rotating (cos, sin) of the cage angle by the ball
    pitch: no trigonometric call per ball (their cost dominated the right-hand side). The
    recurrence's round-off, about Z * 1e-16, is far below the model's accuracy.
    """
    return bearing_force_with_defect(dx, dy, cos_cage, sin_cage, cos_pitch, sin_pitch, balls,
                                     clearance, k_re, exponent, 0.0, 0.0, 0.0, 0.0, 0, -1, 0.0, -2)


@njit(inline="always")
def bearing_force_with_defect(dx, dy, cos_cage, sin_cage, cos_pitch, sin_pitch, balls, clearance,
                              k_re, exponent, race_angle0, pitch, half_width, race_depth, profile,
                              gap_ball, ball_gap, zone_ball):
    """:func:`bearing_force_rotating` with a localized defect: extra clearance of each ball [m].

    Ball i (at cage angle + i pitch) gets ``defect_drop(race_angle0 + i pitch, half_width,
    race_depth, profile)`` (a race spall; ``race_angle0`` [rad] is ball 0's offset from the
    spall's centre, ``race_depth`` 0 switches it off) and ball ``gap_ball`` also ``ball_gap``
    (a spall on that ball; -1: none). Without a defect the arithmetic is the healthy bearing's
    operation for operation, so a spall of zero size gives the same forces to the bit.
    ``zone_ball``: -2, each ball's position decides whether it is over a race spall; >= -1, the
    zone is frozen (rk4-aligned): only ball ``zone_ball`` (-1: none) is, with the profile
    continued beyond the edges (:func:`~exudyn_gearbox.physics.bearing_defects.defect_shape`).
    """
    fx = 0.0
    fy = 0.0
    c = cos_cage
    s = sin_cage
    three_halves = exponent == 1.5
    for i in range(balls):
        eps = dx * c + dy * s - clearance
        if race_depth != 0.0:
            if zone_ball < -1:
                eps -= defect_drop(race_angle0 + i * pitch, half_width, race_depth, profile)
            elif i == zone_ball:
                eps -= defect_shape(race_angle0 + i * pitch, half_width, race_depth, profile)
        if i == gap_ball:
            eps -= ball_gap
        if eps > 0.0:
            q = k_re * (eps * math.sqrt(eps) if three_halves else eps**exponent)
            fx += q * c
            fy += q * s
        c, s = c * cos_pitch - s * sin_pitch, s * cos_pitch + c * sin_pitch
    return fx, fy
