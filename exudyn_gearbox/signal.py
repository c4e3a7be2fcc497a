"""Spectra of simulated signals: one-sided amplitude spectra, order axis, peak listing.

The amplitude spectrum is scaled so that a sinusoid of amplitude A at a bin frequency shows as
A (window coherent gain removed; the DC bin is not doubled).
"""

from __future__ import annotations

import bisect
import math
from dataclasses import dataclass

import numpy as np

from exudyn_gearbox.errors import GearboxError

DEFAULT_TRANSIENT_FRACTION = 0.25
DEFAULT_TRANSIENT_MAX = 0.5  # [s]
LINE_SEPARATION_BINS = 2.5
"""Bins two Hann-windowed lines must lie apart to show as two maxima (the main lobe is +-2 bins)."""


def default_transient(t_end: float) -> float:
    """Start-up time discarded before spectra and RMS by default [s]: 25 % of the run, at most 0.5 s."""
    return min(DEFAULT_TRANSIENT_MAX, DEFAULT_TRANSIENT_FRACTION * t_end)


@dataclass(frozen=True)
class Spectrum:
    """A one-sided amplitude spectrum.

    Attributes
    ----------
    frequency : np.ndarray
        Bin frequencies [Hz].
    amplitude : np.ndarray
        Amplitudes [unit of the channel].
    channel : str
        Channel name.
    input_speed : float
        f_r1 [Hz], for the order axis.
    t_start, t_end : float
        The analysed time window [s].
    window : str
        Window name.
    unit : str
        Unit of the amplitudes (the channel's, from the result's channel registry).
    """

    frequency: np.ndarray
    amplitude: np.ndarray
    channel: str
    input_speed: float
    t_start: float
    t_end: float
    window: str
    unit: str = "?"

    @property
    def order(self) -> np.ndarray:
        """Frequencies as orders of the input shaft speed, F / f_r1 [-]."""
        return self.frequency / self.input_speed

    @property
    def resolution(self) -> float:
        """Bin spacing [Hz]."""
        return float(self.frequency[1] - self.frequency[0])

    def amplitude_at(self, frequency: float, search_bins: int = 2) -> float:
        """Largest amplitude within +-search_bins bins of ``frequency`` [Hz]."""
        i = int(round(frequency / self.resolution))
        lo, hi = max(0, i - search_bins), min(len(self.amplitude), i + search_bins + 1)
        if lo >= hi:
            return 0.0
        return float(np.max(self.amplitude[lo:hi]))

    def peaks(self, n: int = 10, min_separation_hz: float | None = None, f_min: float = 1.0) -> list[dict]:
        """The n largest local maxima, largest first.

        Returns
        -------
        list of dict
            ``freq_hz`` [Hz] and ``order`` [-] of the peak bin (the line lies within half a
            bin, :attr:`resolution` / 2, of it), ``amplitude`` and its ``unit`` (the channel's).
        """
        sep = min_separation_hz if min_separation_hz is not None else 3 * self.resolution
        distance = max(1, int(round(sep / self.resolution)))
        idx = largest_peaks(self.amplitude, distance, n, self.frequency >= f_min)
        unit = self.unit
        return [{"freq_hz": float(self.frequency[i]), "order": float(self.order[i]),
                 "amplitude": float(self.amplitude[i]), "unit": unit} for i in idx]


def local_maxima(x: np.ndarray) -> np.ndarray:
    """Indices of the local maxima of ``x``, the middle (rounded down) of a flat top; the ends
    never count. The same set as :func:`scipy.signal.find_peaks` without conditions."""
    x = np.asarray(x, dtype=float)
    if x.size < 3:
        return np.zeros(0, dtype=np.int64)
    starts = np.concatenate(([0], np.flatnonzero(x[1:] != x[:-1]) + 1))
    ends = np.concatenate((starts[1:] - 1, [x.size - 1]))
    level = x[starts]
    top = np.flatnonzero((level[1:-1] > level[:-2]) & (level[1:-1] > level[2:])) + 1
    return (starts[top] + ends[top]) // 2


def largest_peaks(x: np.ndarray, distance: int, count: int, accept: np.ndarray | None = None) -> np.ndarray:
    """The ``count`` largest local maxima of ``x`` that ``accept`` (bool per sample) admits,
    largest first, after removing every maximum closer than ``distance`` samples to a larger
    kept one.

    The thinning is that of :func:`scipy.signal.find_peaks` with ``distance`` (maxima taken
    from the largest down, each kept one suppressing its neighbours, before ``accept`` is
    applied), stopped as soon as ``count`` admitted maxima are kept: the same indices, without
    importing scipy.signal (about a second of start-up) on the path of every simulation.
    """
    peaks = local_maxima(x)
    x = np.asarray(x, dtype=float)
    order = np.argsort(x[peaks])[::-1]
    kept: list[int] = []          # sorted positions of the maxima kept so far
    chosen: list[int] = []
    for j in order:
        pos = int(peaks[j])
        k = bisect.bisect_left(kept, pos)
        if (k < len(kept) and kept[k] - pos < distance) or (k > 0 and pos - kept[k - 1] < distance):
            continue
        kept.insert(k, pos)
        if accept is None or accept[pos]:
            chosen.append(pos)
            if len(chosen) == count:
                break
    return np.array(chosen, dtype=np.int64)


def window_samples(window: str, n: int) -> np.ndarray:
    """The periodic (FFT) window of ``n`` samples: ``"hann"`` and ``"boxcar"`` in numpy (as
    :func:`scipy.signal.get_window` computes them), any other name from scipy."""
    if window == "boxcar":
        return np.ones(n)
    if window == "hann":  # scipy's general cosine with (0.5, 0.5) on n + 1 points, last dropped
        fac = np.linspace(-np.pi, np.pi, n + 1)
        w = np.zeros(n + 1)
        for k, a in enumerate((0.5, 0.5)):
            w += a * np.cos(k * fac)
        return w[:-1]
    from scipy.signal import get_window

    try:
        return get_window(window, n, fftbins=True)
    except ValueError as exc:
        raise GearboxError(f"window = {window!r}: {exc}") from None


def round_to_uncertainty(value: float, uncertainty: float) -> str:
    """``value`` printed to the digit the ``uncertainty`` supports (same unit as the value).

    The last printed digit is the first place whose unit is >= the uncertainty: 2073.3 +- 3.3
    prints as "2070", 69.11 +- 0.11 as "69", 3.0048 +- 0.0048 as "3.00"; but a value larger
    than its uncertainty keeps its leading digit (26.7 +- 13.3 prints as "30", not "0").
    """
    if not (math.isfinite(uncertainty) and uncertainty > 0):
        return f"{value:g}"
    place = math.ceil(math.log10(uncertainty) - 1e-12)
    if abs(value) > uncertainty:
        place = min(place, math.floor(math.log10(abs(value))))
    if place <= 0:
        return f"{value:.{-place}f}"
    return f"{round(value, -place):.0f}"


def amplitude_spectrum(result, name: str = "a_r1", t_start: float | None = None,
                       window: str = "hann") -> Spectrum:
    """One-sided amplitude spectrum of channel ``name`` of a result, after a transient.

    Parameters
    ----------
    result : SimulationResult
    name : str
        Channel name (``a_r1`` is the paper's signal).
    t_start : float, optional
        Discard the signal before this time [s]; default :func:`default_transient`.
    window : str
        Any :func:`scipy.signal.get_window` name (``"hann"``, ``"boxcar"``, ``"flattop"``...).
    """
    t = result.time
    t_end = float(t[-1])
    t_start = default_transient(t_end) if t_start is None else t_start
    if not 0.0 <= t_start < t_end:
        raise GearboxError(f"transient = {t_start!r} s: must be in [0, {t_end:.6g}) s")
    keep = t >= t_start - 1e-12
    x = np.asarray(result[name][keep], dtype=float)
    if x.size < 16:
        raise GearboxError(f"only {x.size} samples after the transient: run longer or shorten --transient")
    w = window_samples(window, x.size)
    dt = float(t[1] - t[0])
    spec = np.fft.rfft((x - x.mean()) * w)
    amp = np.abs(spec) * 2.0 / w.sum()
    amp[0] = abs(x.mean())
    freq = np.fft.rfftfreq(x.size, dt)
    return Spectrum(freq, amp, name, float(result.metadata.get("input_speed_hz", 1.0)),
                    float(t[keep][0]), t_end, window, result.unit(name))
