"""Envelopes and spectral kurtosis: the analytic signal of a band, the (squared) envelope
spectrum, the STFT spectral kurtosis (Antoni 2006) and the fast kurtogram (Antoni 2007).
"""

from __future__ import annotations

import math

import numpy as np

def analytic_band(x: np.ndarray, fs: float, band: tuple[float, float]) -> np.ndarray:
    """Complex analytic signal of ``x`` band-passed to ``band`` = (low, high) [Hz], by an FFT mask.

    ``Z(f) = 2 X(f)`` for low <= f <= high, 0 elsewhere (negative frequencies included), then
    the inverse FFT: the result's modulus is the Hilbert envelope of the band-passed signal.
    Why a mask and not e.g. a Butterworth band-pass: the Hilbert transform is an FFT operation
    anyway, so band-pass and Hilbert transform are one step, zero-phase, with exact band edges
    (the band the kurtogram picked is the band demodulated, with no transition band reaching
    into a neighbouring mesh harmonic) and no filter order to choose or filter to become
    unstable for a narrow band at a high sample rate. Its price: the FFT is circular, so the
    first and last few ``1 / (high - low)`` of the envelope see the other end of the record;
    :func:`envelope_spectrum` applies a Hann window, which weights those ends down.
    """
    x = np.asarray(x, float)
    lo, hi = float(band[0]), float(band[1])
    if not 0.0 <= lo < hi <= fs / 2.0:
        raise ValueError(f"band {lo:g}-{hi:g} Hz must lie in [0, fs/2 = {fs / 2:g}] Hz with low < high")
    spec = np.fft.fft(x - x.mean())
    f = np.fft.fftfreq(x.size, 1.0 / fs)
    keep = (f >= lo) & (f <= hi)
    z = np.zeros_like(spec)
    z[keep] = 2.0 * spec[keep]
    return np.fft.ifft(z)


def envelope_spectrum(
    x: np.ndarray,
    fs: float,
    band: tuple[float, float],
    squared: bool = True,
    window: str = "hann",
    channel: str = "x",
    input_speed: float = 1.0,
    t_start: float = 0.0,
):
    """(Squared) envelope spectrum of ``x`` in ``band`` = (low, high) [Hz], as a :class:`Spectrum`.

    The envelope is ``|z|`` of :func:`analytic_band` (``|z|^2`` with ``squared``, the squared
    envelope spectrum of Randall & Antoni 2011, whose lines are not blurred by the modulus' kink
    at zero); its amplitude spectrum is taken like any channel's
    (:func:`exudyn_gearbox.signal.amplitude_spectrum`: mean removed, window gain corrected, DC =
    the mean). Units: the channel's for the envelope, its square for the squared envelope. An
    impulse train repeating at f_0 through a resonance inside the band gives lines at f_0,
    2 f_0, ...; a carrier of amplitude ``A (1 + m cos 2 pi f_a t)`` inside the band gives a
    line ``A m`` at f_a in the envelope spectrum, and ``2 A^2 m`` at f_a plus ``A^2 m^2 / 2`` at
    2 f_a in the squared one (the square of ``1 + m cos``).
    The spectrum's ``channel`` is ``"SES(<channel>)"`` or ``"ES(<channel>)"``.
    """
    from exudyn_gearbox.results import SimulationResult
    from exudyn_gearbox.signal import amplitude_spectrum

    z = analytic_band(x, fs, band)
    env = (z.real**2 + z.imag**2) if squared else np.abs(z)
    name = f"{'SES' if squared else 'ES'}({channel})"
    t = t_start + np.arange(env.size) / fs
    res = SimulationResult(t, {name: env}, {"input_speed_hz": input_speed})
    return amplitude_spectrum(res, name, t_start=t_start, window=window)


def _kurtosis_complex(c: np.ndarray) -> float:
    """Kurtosis of a complex signal, ``<|c|^4> / <|c|^2>^2 - 2`` (0 for circular Gaussian noise)."""
    p = c.real**2 + c.imag**2
    m2 = float(np.mean(p))
    return float(np.mean(p * p) / (m2 * m2) - 2.0) if m2 > 0 else 0.0


def spectral_kurtosis(x: np.ndarray, fs: float, nperseg: int = 256, alpha: float = 1e-3) -> dict:
    """Spectral kurtosis by the short-time Fourier transform (Antoni 2006, Sec. 4).

    ``SK(f) = <|X(t_k, f)|^4> / <|X(t_k, f)|^2>^2 - 2``, averaged over the STFT frames t_k
    (Hann window of ``nperseg`` samples, hop ``nperseg / 4``). It is 0 for stationary Gaussian
    noise, -1 for a pure tone, and large positive in a band where transients recur.

    Threshold: for stationary Gaussian noise the estimate is asymptotically normal with mean 0
    and variance 4 / K, K the number of independent frames (Antoni 2006); K is taken as the
    number of non-overlapping frames (overlapping frames are not independent, so this is
    conservative), and ``threshold = z(1 - alpha / n_freq) 2 / sqrt(K)`` keeps the chance that
    any of the n_freq bins of noise exceeds it below ``alpha``. Bins at 0 and fs/2 are
    dropped (a real signal's DFT is not circular there).

    Returns ``{"frequency_hz", "sk", "threshold", "frames", "nperseg"}``.
    """
    from statistics import NormalDist

    from scipy.signal import get_window

    x = np.asarray(x, float)
    x = x - x.mean()
    nperseg = int(nperseg)
    if x.size < 2 * nperseg:
        raise ValueError(f"{x.size} samples: need at least 2 nperseg = {2 * nperseg}")
    hop = max(1, nperseg // 4)
    frames = np.lib.stride_tricks.sliding_window_view(x, nperseg)[::hop]
    spec = np.fft.rfft(frames * get_window("hann", nperseg), axis=1)[:, 1:-1]
    p = spec.real**2 + spec.imag**2
    m2 = p.mean(axis=0)
    sk = np.where(m2 > 0, (p * p).mean(axis=0) / np.where(m2 > 0, m2, 1.0) ** 2 - 2.0, 0.0)
    k_indep = x.size // nperseg
    z = NormalDist().inv_cdf(1.0 - alpha / sk.size)
    return {
        "frequency_hz": np.fft.rfftfreq(nperseg, 1.0 / fs)[1:-1],
        "sk": sk,
        "threshold": float(z * 2.0 / math.sqrt(k_indep)),
        "frames": int(frames.shape[0]),
        "nperseg": nperseg,
    }


def _split(c: np.ndarray, parts: int, taps: int) -> list[np.ndarray]:
    """Split a complex signal whose content lies in [0, 1/2) cycles/sample into ``parts`` bands.

    Each band j covers [j, j + 1] / (2 parts): a low-pass FIR (Hamming window, cut-off
    1 / (4 parts)) modulated to the band centre (a quasi-analytic band-pass, Antoni 2007 Sec. 3),
    then shifted down by j / (2 parts) so the band starts at 0, then decimated by ``parts``: the
    child's content again lies in [0, 1/2) of its own rate, ready for the next split, and in
    the natural frequency order (no spectral reversal to undo).
    """
    from scipy.signal import firwin

    h = firwin(taps, 1.0 / (4 * parts), fs=1.0)
    n = np.arange(taps) - (taps - 1) / 2.0
    m = np.arange(c.size)
    out = []
    for j in range(parts):
        centre = (2 * j + 1) / (4.0 * parts)
        y = np.convolve(c, h * np.exp(2j * np.pi * centre * n), mode="same")
        y = y * np.exp(-2j * np.pi * (j / (2.0 * parts)) * m)
        out.append(y[::parts])
    return out


def fast_kurtogram(
    x: np.ndarray,
    fs: float,
    max_level: int | None = None,
    thirds: bool = True,
    min_bandwidth: float = 0.0,
    alpha: float = 1e-3,
) -> dict:
    """Fast kurtogram (Antoni 2007): kurtosis of the complex envelope in a 1/3-binary tree of bands.

    Level 0 is the analytic signal of ``x`` (band [0, fs/2]). Each node at level k is split in
    two (:func:`_split`, 32 taps), giving level k + 1 with 2^(k+1) bands of width
    fs / 2^(k+2); with ``thirds`` each node at level k is also split in three (48 taps), giving
    level k + log2(3) (1.58, 2.58, ...) with 3 2^k bands of width fs / (6 2^k). The kurtosis of
    each band's complex envelope c is ``<|c|^4> / <|c|^2>^2 - 2`` (0 for Gaussian noise, -1 for a
    pure tone, large for repeated transients). ``max_level`` defaults to
    ``min(8, floor(log2(n)) - 10)`` (at least 1), so that every band keeps >= 512 samples
    (the deepest 1/3 level, from level max_level - 1, has n / (3 2^(max_level - 1))): with
    fewer, the kurtosis estimate scatters so much (+-2 / sqrt(n)) that the largest of the
    many deep bands of pure noise wins over a real impulsive band.

    Significance: for Gaussian noise, the kurtosis of n independent circular Gaussian samples
    has standard deviation 2 / sqrt(n) (delta method on the moments of an exponential |c|^2;
    the same 4 / K variance as Antoni 2006's SK estimator). The best band is ``significant``
    when its kurtosis exceeds ``threshold = 2 z(1 - alpha / n_bands) 2 / sqrt(n)`` (n: samples
    in that band, Bonferroni over all bands). The leading factor 2 is measured, not derived: the
    decimated samples are correlated through the filters' transition bands (measured standard
    deviations 1.1-1.3 times 2 / sqrt(n)) and |c|^4 has a heavy (stretched-exponential) tail, so
    the normal approximation alone flagged 5 of 40 white-noise records of 7.5e4 samples; with
    the factor 2, 1 of 120 records (60 of 2e4 and 60 of 7.5e4 samples, seeds 0-59) was
    flagged. Take the flag as a hint, the kurtosis values as the evidence.

    The best band is the largest kurtosis over bands at least ``min_bandwidth`` [Hz] wide (an
    envelope spectrum of a band of width B shows modulation frequencies up to B only).

    Returns
    -------
    dict
        ``levels`` (list of float), ``kurtosis`` (one array per level, bands in frequency
        order), ``bandwidth_hz`` (per level), ``best`` {``level``, ``band_hz`` (low, high),
        ``centre_hz``, ``bandwidth_hz``, ``kurtosis``, ``threshold``, ``significant``}.
    """
    from statistics import NormalDist

    from scipy.signal import hilbert

    x = np.asarray(x, float)
    x = x - x.mean()
    if x.size < 256:
        raise ValueError(f"{x.size} samples: the kurtogram needs at least 256")
    if max_level is None:
        max_level = int(max(1, min(8, math.floor(math.log2(max(x.size, 2))) - 10)))
    nodes = [hilbert(x)]
    rows = []  # (level, bandwidth, kurtosis array, samples per band)
    rows.append((0.0, fs / 2.0, np.array([_kurtosis_complex(nodes[0])]), nodes[0].size))
    for k in range(max_level):
        if thirds:
            children = [c3 for c in nodes for c3 in _split(c, 3, 48)]
            rows.append((k + math.log2(3.0), fs / (6.0 * 2**k), np.array([_kurtosis_complex(c) for c in children]),
                         children[0].size))
        nodes = [c2 for c in nodes for c2 in _split(c, 2, 32)]
        rows.append((float(k + 1), fs / 2.0 ** (k + 2), np.array([_kurtosis_complex(c) for c in nodes]), nodes[0].size))
    rows.sort(key=lambda r: r[0])
    best = None
    n_bands = sum(r[2].size for r in rows)
    for level, bw, kurt, n in rows:
        if bw < min_bandwidth - 1e-9:
            continue
        i = int(np.argmax(kurt))
        if best is None or kurt[i] > best["kurtosis"]:
            thr = 2.0 * NormalDist().inv_cdf(1.0 - alpha / n_bands) * 2.0 / math.sqrt(n)
            best = {
                "level": float(level),
                "band_hz": (float(i * bw), float((i + 1) * bw)),
                "centre_hz": float((i + 0.5) * bw),
                "bandwidth_hz": float(bw),
                "kurtosis": float(kurt[i]),
                "threshold": float(thr),
                "significant": bool(kurt[i] > thr),
            }
    return {
        "levels": [r[0] for r in rows],
        "kurtosis": [r[2] for r in rows],
        "bandwidth_hz": [r[1] for r in rows],
        "best": best,
    }
