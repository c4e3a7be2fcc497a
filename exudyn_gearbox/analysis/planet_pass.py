"""The planet-pass sidebands of a fixed sensor on the ring (issue 26, docs/planetary.md, "Report
case: Planetary stage"): which lines l f_m + k f_c a planetary stage's ``sensor_<stage>``
channel carries, and how large they are.

The channel is sum_n w(psi_n + Omega t - phi_s) F_rn(t) (McFadden & Smith 1985, Proc. IMechE
199(C1):65-70): each planet's ring-planet mesh force F_rn weighted by the Hann window w of its
angle from the sensor, half-width beta. With the window's Fourier series w(phi) = sum_k c_k
e^{i k phi} and the planets' mesh forces equal but for their phases (F_rn(t) = F(t - gamma_rn /
f_m), gamma_rn = -z_r psi_n / 2 pi: Parker & Lin 2004), harmonic l of the mesh force, of
amplitude A_l, gives at l f_m + k f_c the sum c_k A_l sum_n exp(i psi_n (k + l z_r)): for N
equally spaced planets N c_k A_l where (l z_r + k) mod N = 0, and nothing elsewhere. The lines
come in a family k = k0 + j N (k0 = -l z_r mod N), spaced by the planet-pass frequency N f_c
and asymmetric about l f_m unless k0 = 0; their sizes follow the window's coefficients. (A
line of harmonic l' != l may fall on the same frequency, at k' = k + (l - l') z_r: its c_k' is
of order 1 / k'^3, below 1e-5 for |k'| >= z_r / 2 of the shipped set.)
"""

from __future__ import annotations

import math

__all__ = ["expected_sideband", "in_sideband_family", "window_coefficient"]


def window_coefficient(k: int, half_width: float) -> float:
    """Fourier coefficient c_k [-] of the sensor's window w(phi) = (1 + cos(pi phi / beta)) / 2
    for |phi| < beta, 0 beyond (one turn, period 2 pi; ``half_width`` beta [rad] in (0, pi]):
    c_k = (1 / 2 pi) int w(phi) cos(k phi) dphi = a^2 sin(k beta) / (2 pi k (a^2 - k^2)),
    a = pi / beta (c_0 = beta / 2 pi; c_a = beta / 4 pi where k = a). With beta = 90 deg
    (a = 2): c_0 = 1/4, c_1 = 2 / 3 pi, c_2 = 1/8, c_3 = 2 / 15 pi, and c_k = 0 for even
    |k| >= 4."""
    if not 0.0 < half_width <= math.pi:
        raise ValueError(f"half_width = {half_width!r} rad: must be in (0, pi]")
    a = math.pi / half_width
    k = abs(int(k))
    if k == 0:
        return half_width / (2.0 * math.pi)
    if abs(k - a) < 1e-12:
        return half_width / (4.0 * math.pi)
    return a * a * math.sin(k * half_width) / (2.0 * math.pi * k * (a * a - k * k))


def in_sideband_family(teeth_ring: int, planets: int, harmonic: int, k: int) -> bool:
    """Whether the line ``harmonic`` f_m + ``k`` f_c survives the sum over ``planets`` equally
    spaced planets: (l z_r + k) mod N = 0."""
    return (harmonic * teeth_ring + k) % planets == 0


def expected_sideband(teeth_ring: int, planets: int, harmonic: int, k: int, half_width: float,
                      mesh_line: float) -> float:
    """The amplitude at ``harmonic`` f_m + ``k`` f_c of the sensor's signal [unit of
    ``mesh_line``]: N |c_k| A_l in the family (:func:`in_sideband_family`), 0 elsewhere;
    ``mesh_line`` A_l is the amplitude of one planet's ring-planet mesh force at l f_m (in the
    carrier frame), ``half_width`` the sensor's beta [rad]."""
    if not in_sideband_family(teeth_ring, planets, harmonic, k):
        return 0.0
    return planets * abs(window_coefficient(k, half_width)) * mesh_line
