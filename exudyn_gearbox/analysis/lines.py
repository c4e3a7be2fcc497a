"""Spectral lines: the amplitude of one line (Hann scalloping corrected), noise floors, the
false-alarm threshold of a line detector and the lines that stand out of a band.

Pure functions of a :class:`~exudyn_gearbox.signal.Spectrum` or of arrays; amplitudes in the
spectrum's unit, frequencies in Hz.
"""

from __future__ import annotations

import math

import numpy as np

from exudyn_gearbox.signal import local_maxima

# --- single lines ------------------------------------------------------------------------


def _hann_gain(delta: float) -> float:
    """Hann-window amplitude response at ``delta`` bins from a tone, normalised to 1 at 0."""
    d = abs(delta)
    if d < 1e-12:
        return 1.0
    if abs(d - 1.0) < 1e-12:
        return 0.5
    return abs(math.sin(math.pi * d) / (math.pi * d) / (1.0 - d * d))


def _refine(amplitude: np.ndarray, i: int, window: str) -> tuple[float, float]:
    """(offset in bins, amplitude correction factor) of a local maximum at bin ``i``.

    For the Hann window a single tone at ``i + delta`` gives bins with the ratio
    ``A[i+1] / A[i] = (1 + delta) / (2 - delta)`` (0 <= delta <= 1/2), which is inverted here;
    the tone's amplitude is ``A[i] / gain(delta)``. Other windows: no refinement.
    """
    if window != "hann" or i <= 0 or i >= len(amplitude) - 1 or amplitude[i] <= 0:
        return 0.0, 1.0
    left, right = amplitude[i - 1], amplitude[i + 1]
    sign = 1.0 if right >= left else -1.0
    r = max(left, right) / amplitude[i]
    delta = min(max((2.0 * r - 1.0) / (1.0 + r), 0.0), 0.5)
    return sign * delta, 1.0 / _hann_gain(delta)


def line_amplitude(spectrum, frequency: float, search_bins: int = 2) -> dict:
    """The spectral line nearest ``frequency`` [Hz]: the largest bin within +-``search_bins``.

    Returns ``{"freq_hz", "amplitude", "bin_amplitude", "nominal_hz"}``: the interpolated line
    frequency, its window-corrected amplitude (Hann), the raw bin value and the requested
    frequency. Outside the spectrum the amplitude is 0.
    """
    res = spectrum.resolution
    i0 = int(round(frequency / res))
    lo, hi = max(0, i0 - search_bins), min(len(spectrum.amplitude), i0 + search_bins + 1)
    if lo >= hi:
        return {"freq_hz": float(frequency), "amplitude": 0.0, "bin_amplitude": 0.0, "nominal_hz": float(frequency)}
    amp = spectrum.amplitude
    i = lo + int(np.argmax(amp[lo:hi]))
    delta, gain = _refine(amp, i, spectrum.window)
    return {
        "freq_hz": float((i + delta) * res),
        "amplitude": float(amp[i] * gain),
        "bin_amplitude": float(amp[i]),
        "nominal_hz": float(frequency),
    }


def noise_floor(spectrum, f_lo: float, f_hi: float) -> float:
    """Median amplitude in [f_lo, f_hi] [unit of the channel]: a robust noise-floor estimate."""
    f = spectrum.frequency
    band = spectrum.amplitude[(f >= f_lo) & (f <= f_hi)]
    return float(np.median(band)) if band.size else 0.0


def detection_factor(n_bins: int, p_fa: float = 1e-3) -> float:
    """Factor T over the median noise amplitude above which a noise bin is taken for a line.

    For Gaussian noise the bins of an amplitude spectrum are Rayleigh distributed, with median
    ``sigma sqrt(ln 2)``, so ``P(A > T median) = 2 ** (-T**2)``. Requiring that none of
    ``n_bins`` bins passes with probability larger than ``p_fa`` (Bonferroni; neighbouring Hann
    bins are correlated, which only makes it conservative) gives ``T = sqrt(log2(n_bins / p_fa))``:
    4.8 for 10^4 bins at p_fa = 1e-3, 5.0 for 4 10^4 bins.
    """
    return math.sqrt(math.log2(max(int(n_bins), 1) / p_fa))


def local_floor(amplitude: np.ndarray, half_width: int = 50) -> np.ndarray:
    """Running median of a spectrum over +-``half_width`` bins (edges reflected) [its unit].

    A robust local noise floor: lines narrower than half the window do not raise it, and it
    follows a sloping continuum (a squared envelope spectrum of band noise falls linearly).
    """
    a = np.asarray(amplitude, float)
    w = max(1, min(int(half_width), max(1, (a.size - 1) // 2)))
    padded = np.pad(a, w, mode="reflect") if a.size > 1 else np.repeat(a, 2 * w + 1)
    windows = np.lib.stride_tricks.sliding_window_view(padded, 2 * w + 1)
    return np.median(windows, axis=1)[: a.size]


def find_lines(
    spectrum,
    f_lo: float,
    f_hi: float,
    threshold: float | None = None,
    snr: float = 10.0,
    exclude: tuple = (),
    p_fa: float | None = None,
    floor_bins: int = 50,
) -> list[dict]:
    """Spectral lines (local maxima) in [f_lo, f_hi] that stand out.

    Parameters
    ----------
    spectrum : Spectrum
    f_lo, f_hi : float
        Band [Hz].
    threshold : float, optional
        Minimum amplitude; default ``snr`` times the band's median (:func:`noise_floor`).
    p_fa : float, optional
        Instead of ``snr``: a line must stand :func:`detection_factor` (n_bins in the band,
        ``p_fa``) times above the :func:`local_floor` over +-``floor_bins`` bins, so that
        Gaussian noise gives a false line with probability at most ``p_fa`` per call. The
        lines then also carry ``floor`` (the local floor at the line) [unit of the spectrum].
    exclude : tuple of (freq_hz, amplitude)
        Strong lines (carriers) whose window leakage must not be taken for lines: a maximum
        within 2 bins of one, or below 3 times its Hann side-lobe envelope
        ``A / (pi d (d^2 - 1))`` at ``d`` bins, is dropped.

    Returns
    -------
    list of dict
        ``{"freq_hz", "amplitude"}`` (interpolated, window-corrected), by frequency.
    """
    amp, res = spectrum.amplitude, spectrum.resolution
    f = spectrum.frequency
    floor = None
    if threshold is None and p_fa is not None:
        n_bins = int(np.count_nonzero((f >= f_lo) & (f <= f_hi)))
        floor = local_floor(amp, floor_bins)
        limit = detection_factor(n_bins, p_fa) * floor
    else:
        limit = np.full(amp.shape, snr * noise_floor(spectrum, f_lo, f_hi) if threshold is None else threshold)
    idx = local_maxima(amp)
    idx = idx[(f[idx] >= f_lo) & (f[idx] <= f_hi) & (amp[idx] >= limit[idx])]
    lines = []
    for i in idx:
        delta, gain = _refine(amp, int(i), spectrum.window)
        freq = (i + delta) * res
        a = float(amp[i] * gain)
        leak = False
        for fc, ac in exclude:
            d = abs(freq - fc) / res
            if d <= 2.0 or a < 3.0 * ac / (math.pi * d * (d * d - 1.0)):
                leak = True
                break
        if not leak:
            line = {"freq_hz": float(freq), "amplitude": a}
            if floor is not None:
                line["floor"] = float(floor[i])
            lines.append(line)
    return lines
