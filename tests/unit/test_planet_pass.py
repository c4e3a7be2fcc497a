"""The ring sensor's planet-pass sidebands (exudyn_gearbox/analysis/planet_pass.py): the window's
Fourier coefficients against quadrature, and the family rule with its amplitudes against the
spectrum of a synthetic sensor signal built from the sensor's definition (McFadden & Smith 1985)."""

import math

import numpy as np
import pytest

from exudyn_gearbox.analysis.planet_pass import expected_sideband, in_sideband_family, window_coefficient


def _window(phi, beta):
    phi = np.angle(np.exp(1j * phi))
    return np.where(np.abs(phi) < beta, 0.5 * (1.0 + np.cos(math.pi * phi / beta)), 0.0)


@pytest.mark.parametrize("beta_deg", [90.0, 60.0, 45.0, 180.0, 70.0])
def test_window_coefficients_are_the_fourier_series(beta_deg):
    beta = math.radians(beta_deg)
    phi = np.linspace(-math.pi, math.pi, 200_001)[:-1]  # one period, the rectangle rule is spectral
    w = _window(phi, beta)
    for k in range(0, 13):
        quad = float(np.mean(w * np.cos(k * phi)))
        # the rectangle rule on a periodic function with two kinks (w'' jumps at +-beta): error
        # of order (2 pi / n)^2, about 1e-9 here
        assert window_coefficient(k, beta) == pytest.approx(quad, abs=1e-8), k
        assert window_coefficient(-k, beta) == window_coefficient(k, beta)


def test_ninety_degree_window_in_closed_form():
    beta = math.pi / 2
    assert window_coefficient(0, beta) == pytest.approx(0.25)
    assert window_coefficient(1, beta) == pytest.approx(2.0 / (3.0 * math.pi))
    assert window_coefficient(2, beta) == pytest.approx(0.125)
    assert window_coefficient(3, beta) == pytest.approx(2.0 / (15.0 * math.pi))
    for k in (4, 6, 8, 10):
        assert abs(window_coefficient(k, beta)) < 1e-15
    with pytest.raises(ValueError, match="half_width"):
        window_coefficient(1, 0.0)


def test_family_rule():
    # the planetary set: z_r 92, three planets; l = 1: k = 1 + 3 j, l = 2: k = 2 + 3 j
    assert [k for k in range(-6, 7) if in_sideband_family(92, 3, 1, k)] == [-5, -2, 1, 4]
    assert [k for k in range(-6, 7) if in_sideband_family(92, 3, 2, k)] == [-4, -1, 2, 5]
    # z_r / N an integer: the family holds l f_m itself, symmetric
    assert [k for k in range(-6, 7) if in_sideband_family(96, 4, 1, k)] == [-4, 0, 4]


@pytest.mark.parametrize("z_r, planets, beta_deg", [(92, 3, 90.0), (92, 4, 90.0), (92, 5, 60.0), (71, 3, 120.0)])
def test_synthetic_sensor_has_the_expected_lines(z_r, planets, beta_deg):
    """sum_n w(psi_n + Omega t - phi_s) F(t - gamma_n / f_m) with F = A_1 cos(2 pi f_m t) +
    A_2 cos(4 pi f_m t), gamma_n = -z_r psi_n / 2 pi: the lines at l f_m + k f_c of its
    spectrum (2 carrier turns, Hann, the lines on bins) are expected_sideband's."""
    f_c, beta, phi_s = 7.0, math.radians(beta_deg), 0.5 * math.pi
    f_m, amps = z_r * f_c, {1: 0.8, 2: 0.5}
    rate, turns = 64 * 2 * f_m, 2
    t = np.arange(int(round(turns / f_c * rate))) / rate
    psi = 2 * math.pi * np.arange(planets) / planets
    x = np.zeros_like(t)
    for p in psi:
        gamma = -z_r * p / (2 * math.pi)
        force = sum(a * np.cos(2 * math.pi * lh * (f_m * t - gamma)) for lh, a in amps.items())
        x += _window(p + 2 * math.pi * f_c * t - phi_s, beta) * force
    w = 0.5 - 0.5 * np.cos(2 * math.pi * np.arange(t.size) / t.size)
    spec = np.abs(np.fft.rfft((x - x.mean()) * w)) * 2 / w.sum()
    res = rate / t.size
    for lh, a in amps.items():
        for k in range(-8, 9):
            got = spec[int(round((lh * f_m + k * f_c) / res))]
            # exact but for the other harmonic's line at the same frequency, l' f_m + k' f_c with
            # k' = k + (l - l') z_r: N |c_k'| A_l' with |k'| >= 63 here, c_k' ~ a^2 / (2 pi k'^3)
            # below 1e-5 (1.5e-6 measured for z_r 92, k' = -85)
            assert got == pytest.approx(expected_sideband(z_r, planets, lh, k, beta, a), abs=1e-5), (lh, k)
