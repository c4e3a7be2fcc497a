"""Spectral-line and waveform analysis used by the validation report.

Everything here is a pure function of arrays (or of a :class:`~exudyn_gearbox.signal.Spectrum`)
and returns plain numbers, lists and dicts, so that the report can store the results in JSON.

* :func:`line_amplitude`: frequency and amplitude of one spectral line, corrected for the
  Hann window's scalloping (exact for a single tone between bins).
* :func:`find_lines`: the spectral lines in a frequency band that stand out of the noise floor
  and out of a strong carrier's window leakage.
* :func:`identify_sidebands`: sideband families around a carrier (f_m, 2 f_m): their spacing is
  estimated from the spectrum itself, then matched against named candidate frequencies
  (f_r1, f_r2, each bearing's FTF, BPFO, BPFI, BSF ...).
* :func:`local_peaks_per_revolution`, :func:`dominant_order`: how many local peaks a waveform
  has per shaft revolution, and which order dominates it.
* :func:`classify_trend`: rising / falling / flat / mixed for a short sequence (Table 3, 4).
* :func:`orbit_axes`: principal axes of an orbit (Fig. 11).
* :func:`synchronous_residual`: how much of a signal is not periodic with a given period.
* :func:`observed_order`: convergence order from (step, error) pairs.

Diagnostics (issue 14; see ``docs/analysis.md``):

* :func:`candidate_frequencies`, :func:`characteristic_frequencies`: the named frequencies of a
  run (shaft speeds, each bearing's FTF, BPFO, BPFI, BSF, 2 BSF, the step-grid beat) from its
  metadata; :func:`unresolved_pairs`: which of them a spectrum cannot separate.
* :func:`detection_factor`, :func:`local_floor`: the false-alarm threshold of a line detector
  (:func:`find_lines` with ``p_fa``).
* :func:`analytic_band`, :func:`envelope_spectrum`: Hilbert envelope of a band and its
  (squared) envelope spectrum.
* :func:`spectral_kurtosis` (STFT estimator, Antoni 2006) and :func:`fast_kurtogram` (1/3-binary
  filter-bank tree, Antoni 2007): which band is impulsive.
* :func:`diagnose`: all of the above on one channel of a saved result (the ``analyze`` command),
  :func:`plot_diagnosis`: its figure.

References
----------
J. Antoni, "The spectral kurtosis: a useful tool for characterising non-stationary signals",
Mech. Syst. Signal Process. 20 (2006) 282-307.
J. Antoni, "Fast computation of the kurtogram for the detection of transient faults",
Mech. Syst. Signal Process. 21 (2007) 108-124.
R.B. Randall, J. Antoni, "Rolling element bearing diagnostics - a tutorial", Mech. Syst.
Signal Process. 25 (2011) 485-520 (squared envelope spectrum).
"""

from __future__ import annotations

import math

import numpy as np
from scipy.signal import find_peaks

from exudyn_gearbox.signal import LINE_SEPARATION_BINS, local_maxima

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


# --- sidebands -----------------------------------------------------------------------------


def _explained(offsets: np.ndarray, s: float, max_order: int, tol: float) -> np.ndarray:
    """Integer multiple n (1..max_order, signed) that explains each offset, 0 if none."""
    n = np.rint(offsets / s)
    ok = (np.abs(n) >= 1) & (np.abs(n) <= max_order) & (np.abs(offsets - n * s) <= tol)
    return np.where(ok, n, 0).astype(int)


def _match(spacing: float, candidates: dict, tol: float, harmonics: int = 3) -> tuple[str | None, float | None, list]:
    """Nearest candidate within ``tol``; failing that, the nearest harmonic ``n x name``."""
    if not candidates:
        return None, None, []
    items = sorted(candidates.items(), key=lambda kv: abs(kv[1] - spacing))
    within = [name for name, fc in items if abs(fc - spacing) <= tol]
    name, fc = items[0]
    if abs(fc - spacing) <= tol:
        return name, float(fc), within
    multiples = sorted(
        ((abs(n * fc - spacing), n, name, n * fc) for name, fc in candidates.items() for n in range(2, harmonics + 1))
    )
    if multiples and multiples[0][0] <= tol:
        _, n, name, f = multiples[0]
        return f"{n} x {name}", float(f), [f"{n} x {name}"]
    return None, None, within


def identify_sidebands(
    spectrum,
    carrier: float,
    candidates: dict | None = None,
    max_order: int = 5,
    band: float | None = None,
    snr: float = 10.0,
    max_families: int = 3,
    min_spacing: float | None = None,
    match_tolerance: float | None = None,
    rel_floor: float = 1e-6,
) -> dict:
    """Sideband families around ``carrier`` [Hz], spacing estimated from the spectrum.

    Method
    ------
    1. Lines in ``carrier +- band`` (default 0.45 carrier; for a harmonic h f pass 0.45 f)
       that stand ``snr`` times above the band's median, at least ``rel_floor`` times the
       carrier, and above the carrier's window leakage (:func:`find_lines`).
    2. Every offset |f - carrier| / k (k = 1..max_order) is a trial spacing s. A line is
       explained by s when its offset is within ``tol`` of n s, 1 <= |n| <= max_order, with
       ``tol`` = 0.75 bin. The spacing explaining the largest summed amplitude wins; among
       spacings explaining at least 95 % of that, the largest (so s / 2 never wins over s).
    3. The spacing is refined by weighted least squares over its lines,
       ``s = sum(a n offset) / sum(a n^2)``, and matched against ``candidates`` (name ->
       frequency [Hz]): the nearest within ``match_tolerance`` (default max(0.5 bin, 0.2 % of
       s)); failing that, the nearest second or third harmonic, reported as ``"2 x name"``.
    4. The explained lines are removed and steps 2-3 repeat for up to ``max_families``.
    5. For a matched family the amplitudes are also read at the named lines themselves,
       ``carrier + n match_hz`` for n = +-1..max_order (:func:`line_amplitude`, +-1 bin), so a
       weak line of the family below the detection threshold still gets its value.

    Returns
    -------
    dict
        ``carrier_hz``, ``carrier_amplitude``, ``threshold``, ``resolution_hz``, ``families``
        (each ``spacing_hz``, ``match``, ``match_hz``, ``candidates_within_tolerance``,
        ``lines`` [{``n``, ``freq_hz``, ``amplitude``}], ``summed_amplitude``,
        ``both_sides``, ``named_lines`` [{``n``, ``nominal_hz``, ``freq_hz``, ``amplitude``}]
        when matched, else []), ``spacing_hz`` / ``match`` / ``summed_amplitude`` of the first
        (strongest) family (None / None / 0 when there is none), and ``total_amplitude`` of
        all lines found in the band.
    """
    candidates = dict(candidates or {})
    res = spectrum.resolution
    band = 0.45 * carrier if band is None else band
    min_spacing = 2.5 * res if min_spacing is None else min_spacing
    c = line_amplitude(spectrum, carrier)
    fc, ac = c["freq_hz"], c["amplitude"]
    threshold = max(snr * noise_floor(spectrum, carrier - band, carrier + band), rel_floor * ac)
    lines = find_lines(spectrum, carrier - band, carrier + band, threshold=threshold, exclude=((fc, ac),))
    freqs = np.array([ln["freq_hz"] for ln in lines])
    amps = np.array([ln["amplitude"] for ln in lines])
    offsets = freqs - fc
    tol = 0.75 * res
    remaining = np.ones(len(lines), dtype=bool)
    families = []
    for _ in range(max_families):
        if not remaining.any():
            break
        off, a = offsets[remaining], amps[remaining]
        trials = np.unique(np.concatenate([np.abs(off) / k for k in range(1, max_order + 1)]))
        trials = trials[trials >= min_spacing]
        if trials.size == 0:
            break
        scores = np.array([a[_explained(off, s, max_order, tol) != 0].sum() for s in trials])
        best = scores.max()
        if best <= 0:
            break
        s = float(trials[scores >= 0.95 * best].max())
        n = _explained(off, s, max_order, tol)
        used = n != 0
        s = float(np.sum(a[used] * n[used] * off[used]) / np.sum(a[used] * n[used] ** 2))
        mtol = max(0.5 * res, 0.002 * s) if match_tolerance is None else match_tolerance
        name, fmatch, within = _match(s, candidates, mtol)
        where = np.flatnonzero(remaining)[used]
        named_lines = []
        if fmatch is not None:
            for k in [k for k in range(-max_order, max_order + 1) if k != 0]:
                at = line_amplitude(spectrum, fc + k * fmatch, search_bins=1)
                named_lines.append(
                    {"n": k, "nominal_hz": float(fc + k * fmatch), "freq_hz": at["freq_hz"],
                     "amplitude": at["amplitude"]}
                )
        fam_lines = [
            {"n": int(k), "freq_hz": float(freqs[i]), "amplitude": float(amps[i])}
            for k, i in sorted(zip(n[used], where))
        ]
        families.append(
            {
                "spacing_hz": s,
                "match": name,
                "match_hz": fmatch,
                "candidates_within_tolerance": within,
                "lines": fam_lines,
                "summed_amplitude": float(sum(ln["amplitude"] for ln in fam_lines)),
                "both_sides": bool(any(ln["n"] < 0 for ln in fam_lines) and any(ln["n"] > 0 for ln in fam_lines)),
                "match_tolerance_hz": float(mtol),
                "named_lines": named_lines,
            }
        )
        remaining[where] = False
    first = families[0] if families else None
    return {
        "carrier_hz": float(fc),
        "carrier_amplitude": float(ac),
        "threshold": float(threshold),
        "resolution_hz": float(res),
        "band_hz": float(band),
        "max_order": int(max_order),
        "families": families,
        "spacing_hz": first["spacing_hz"] if first else None,
        "match": first["match"] if first else None,
        "summed_amplitude": first["summed_amplitude"] if first else 0.0,
        "total_amplitude": float(amps.sum()) if amps.size else 0.0,
        "lines": [{"freq_hz": float(f), "amplitude": float(x)} for f, x in zip(freqs, amps)],
    }


def sideband_amplitude_at(
    spectrum, carrier: float, spacing: float, max_order: int = 5, threshold: float = 0.0
) -> float:
    """Summed line amplitude at carrier +- n spacing, n = 1..max_order (lines above threshold)."""
    total = 0.0
    for n in range(1, max_order + 1):
        for sign in (-1, 1):
            line = line_amplitude(spectrum, carrier + sign * n * spacing, search_bins=1)
            if line["amplitude"] > threshold:
                total += line["amplitude"]
    return total


def name_frequency(
    freq: float,
    carriers: dict,
    candidates: dict,
    tol: float,
    max_carrier: int = 3,
    max_n: int = 3,
    all_names: bool = False,
):
    """Name ``freq`` as ``k carrier + n candidate`` (|k| <= max_carrier, |n| <= max_n).

    ``carriers`` and ``candidates`` map names to frequencies [Hz] (``carriers`` may be empty:
    then only harmonics ``n candidate`` are tried, as in an envelope spectrum). The combination
    nearest to ``freq`` within ``tol`` [Hz] wins, the simplest (smallest k + |n|) on near-ties.
    Returns e.g. ``"f_m + 2 BPFO 1"``, ``"2 f_m"``, ``"3 FTF 1"`` or None; with ``all_names``
    the list of every distinct name within ``tol``, best first, each as ``(name, error_hz)``
    (empty if none), so that a caller can say when a line has more than one explanation.
    """
    best = None
    found: dict[str, tuple] = {}
    options = [(name, f) for name, f in carriers.items()] or [("", 0.0)]
    for cname, fc in options:
        for k in range(0, max_carrier + 1):
            for dname, fd in list(candidates.items()) + [("", 0.0)]:
                for n in range(-max_n, max_n + 1):
                    if (dname == "") != (n == 0):
                        continue
                    if k == 0 and n <= 0:
                        continue
                    f = k * fc + n * fd
                    err = abs(f - freq)
                    if err > tol:
                        continue
                    if k and not cname:
                        continue
                    key = (round(err / max(tol, 1e-300), 1), k + abs(n))
                    parts = []
                    if k:
                        parts.append(f"{k} {cname}" if k > 1 else cname)
                    if n:
                        term = f"{abs(n)} {dname}" if abs(n) > 1 else dname
                        parts.append(("- " if n < 0 else ("+ " if parts else "")) + term)
                    text = " ".join(parts)
                    if text not in found or key < found[text][0]:
                        found[text] = (key, err)
                    if best is None or key < best[0]:
                        best = (key, text)
    if all_names:
        return [(text, float(v[1])) for text, v in sorted(found.items(), key=lambda kv: kv[1][0])]
    return best[1] if best else None


def step_grid_beat(mesh_frequency: float, dt: float, max_denominator: int = 10**7) -> float | None:
    """Frequency [Hz] at which the position of the mesh-stiffness jumps on a fixed step grid repeats.

    With f_m dt = p / q in lowest terms, the jump times (k + phi) / f_m fall at the same place
    within a step every p mesh periods, so the error of a step that straddles a jump is
    modulated at f_m / p: fixed-step RK4 puts numerical sidebands at f_m +- n f_m / p.
    None if f_m dt is not a ratio with denominator <= ``max_denominator``.
    """
    from fractions import Fraction

    x = Fraction(mesh_frequency * dt).limit_denominator(max_denominator)
    if x.numerator == 0 or abs(float(x) - mesh_frequency * dt) > 1e-12 * mesh_frequency * dt:
        return None
    return mesh_frequency / x.numerator


# --- waveforms -----------------------------------------------------------------------------


def local_peaks_per_revolution(
    time: np.ndarray, signal: np.ndarray, period: float, t_start: float = 0.0, prominence: float = 0.1
) -> dict:
    """Local maxima of a waveform per revolution (Fig. 6's "23 local peaks").

    A local maximum counts when its prominence is at least ``prominence`` times the signal's
    range (max - min) in the analysed window, so that ripple riding on a peak is not counted.
    The window is the largest whole number of revolutions from ``t_start`` on.

    Returns
    -------
    dict
        ``per_revolution`` (mean count), ``counts`` (one per revolution), ``revolutions``,
        ``prominence_fraction``. A constant signal has 0 peaks.
    """
    time = np.asarray(time, float)
    signal = np.asarray(signal, float)
    n_rev = int(math.floor((time[-1] - t_start) / period + 1e-9))
    if n_rev < 1:
        return {"per_revolution": None, "counts": [], "revolutions": 0, "prominence_fraction": prominence}
    keep = (time >= t_start - 1e-12) & (time < t_start + n_rev * period - 1e-12)
    t, x = time[keep], signal[keep]
    span = float(x.max() - x.min()) if x.size else 0.0
    if span <= 0.0 or not np.isfinite(span):
        return {"per_revolution": 0.0, "counts": [0] * n_rev, "revolutions": n_rev, "prominence_fraction": prominence}
    idx, _ = find_peaks(x, prominence=prominence * span)
    which = np.floor((t[idx] - t_start) / period + 1e-12).astype(int)
    counts = np.bincount(which, minlength=n_rev)[:n_rev]
    return {
        "per_revolution": float(len(idx) / n_rev),
        "counts": [int(k) for k in counts],
        "revolutions": n_rev,
        "prominence_fraction": prominence,
    }


def dominant_order(spectrum, f_min: float = 1.0) -> dict:
    """The largest spectral line above ``f_min`` [Hz], as frequency and as order of f_r1."""
    f = spectrum.frequency
    mask = f >= f_min
    if not mask.any() or not np.any(spectrum.amplitude[mask] > 0):
        return {"freq_hz": None, "order": None, "amplitude": 0.0}
    i = int(np.flatnonzero(mask)[np.argmax(spectrum.amplitude[mask])])
    line = line_amplitude(spectrum, float(f[i]), search_bins=0)
    return {"freq_hz": line["freq_hz"], "order": line["freq_hz"] / spectrum.input_speed, "amplitude": line["amplitude"]}


def synchronous_residual(
    time: np.ndarray, signal: np.ndarray, period: float, t_start: float = 0.0, samples_per_period: int = 512
) -> float | None:
    """RMS of the part of a signal that is not periodic with ``period``, over its RMS about the mean.

    The signal is interpolated onto ``samples_per_period`` points per period over the whole
    periods after ``t_start``, averaged period by period (synchronous average), and the residual
    taken. 0 for a signal periodic in ``period``; about 1 for one with nothing periodic in it.
    None if fewer than two periods or a constant signal.
    """
    time = np.asarray(time, float)
    signal = np.asarray(signal, float)
    n = int(math.floor((time[-1] - t_start) / period + 1e-9))
    if n < 2:
        return None
    grid = t_start + np.arange(n * samples_per_period) * (period / samples_per_period)
    x = np.interp(grid, time, signal).reshape(n, samples_per_period)
    x = x - x.mean()
    total = float(np.sqrt(np.mean(x * x)))
    if total <= 0:
        return None
    resid = x - x.mean(axis=0)
    return float(np.sqrt(np.mean(resid * resid)) / total)


# --- trends, orbits, convergence -------------------------------------------------------------


def star_discrepancy(points) -> float:
    """Star discrepancy D* of points in [0, 1) (wrapped into it).

    With it, Koksma's inequality bounds the error of an average of samples of a function of
    bounded variation V: |mean f(x_i) - integral of f over [0, 1)| <= V D*.
    """
    x = np.sort(np.mod(np.asarray(points, float).ravel(), 1.0))
    n = x.size
    if n == 0:
        return 1.0
    i = np.arange(1, n + 1)
    return float(max(np.max(i / n - x), np.max(x - (i - 1) / n)))


def classify_trend(values, rel_tol: float = 0.005) -> str:
    """``"rising"``, ``"falling"``, ``"flat"`` or ``"mixed"`` for a sequence (e.g. over speed).

    Steps smaller than ``rel_tol`` times the largest |value| count as no change: all steps up
    (each larger than that) is rising, all down falling, all negligible flat, anything else
    mixed.
    """
    v = np.asarray(values, float)
    if v.size < 2 or not np.all(np.isfinite(v)):
        return "mixed"
    tol = rel_tol * float(np.max(np.abs(v)))
    d = np.diff(v)
    if np.all(np.abs(d) <= tol):
        return "flat"
    if np.all(d > tol):
        return "rising"
    if np.all(d < -tol):
        return "falling"
    return "mixed"


def orbit_axes(x: np.ndarray, y: np.ndarray) -> dict:
    """Principal axes of an orbit (x(t), y(t)) about its mean.

    Returns the semi-axes ``major``, ``minor`` (sqrt(2) times the standard deviations along
    the principal directions: the semi-axes of a sinusoidal ellipse), ``ratio`` = major /
    minor (None if minor is 0), ``angle_deg`` of the major axis from x in (-90, 90], and
    ``long_axis`` ``"x"`` or ``"y"`` (whichever the major axis is closer to).
    """
    xy = np.vstack([np.asarray(x, float), np.asarray(y, float)])
    xy = xy - xy.mean(axis=1, keepdims=True)
    cov = xy @ xy.T / xy.shape[1]
    w, vec = np.linalg.eigh(cov)
    w = np.clip(w, 0.0, None)
    major, minor = math.sqrt(2.0 * w[1]), math.sqrt(2.0 * w[0])
    vx, vy = vec[0, 1], vec[1, 1]
    angle = math.degrees(math.atan2(vy, vx))
    if angle <= -90.0:
        angle += 180.0
    elif angle > 90.0:
        angle -= 180.0
    ratio = major / minor if minor > 1e-300 and minor > major * 1e-12 else None
    return {
        "major": major,
        "minor": minor,
        "ratio": ratio,
        "angle_deg": angle,
        "long_axis": "y" if abs(angle) > 45.0 else "x",
        "std_x": float(np.sqrt(cov[0, 0])),
        "std_y": float(np.sqrt(cov[1, 1])),
    }


def observed_order(steps, errors, floor: float = 0.0) -> dict:
    """Convergence order from errors at decreasing steps.

    Returns ``pairwise`` orders log(e_i / e_{i+1}) / log(h_i / h_{i+1}) for consecutive levels,
    and ``fitted``, the least-squares slope of log e against log h over the levels whose error
    is above ``floor`` (None with fewer than two).
    """
    h = np.asarray(steps, float)
    e = np.asarray(errors, float)
    pairwise = []
    for i in range(len(h) - 1):
        if e[i] > floor and e[i + 1] > floor:
            pairwise.append(float(math.log(e[i] / e[i + 1]) / math.log(h[i] / h[i + 1])))
        else:
            pairwise.append(None)
    ok = e > floor
    fitted = None
    if ok.sum() >= 2:
        fitted = float(np.polyfit(np.log(h[ok]), np.log(e[ok]), 1)[0])
    return {"pairwise": pairwise, "fitted": fitted}


# --- diagnostics: named frequencies, envelopes, spectral kurtosis -----------------------------

#: Channel units by name prefix, for files whose metadata has no ``channels`` table (longest
#: prefix first). See :mod:`exudyn_gearbox.results` for the channels a run writes.
UNIT_BY_PREFIX = (
    ("v_theta", "rad/s"),
    ("v_", "m/s"),
    ("a_r", "m/s^2"),
    ("theta", "rad"),
    ("misalignment", "rad"),
    ("mesh_stiffness", "N/m"),
    ("mesh_force", "N"),
    ("mesh_phase", "-"),
    ("delta_a", "m"),
    ("F_", "N"),
    ("x_", "m"),
    ("y_", "m"),
)

#: Solvers with a variable step: no step-grid beat.
VARIABLE_STEP_SOLVERS = ("radau", "bdf")


def channel_unit(metadata: dict, name: str) -> tuple[str, str]:
    """Unit of channel ``name`` and where it came from: ``(unit, "metadata" | "name prefix" | "unknown")``.

    A file that stores ``metadata["channels"][name]["unit"]`` is believed; otherwise the unit
    follows the channel-name prefix (:data:`UNIT_BY_PREFIX`); otherwise ``("", "unknown")``.
    """
    table = (metadata or {}).get("channels")
    if isinstance(table, dict) and isinstance(table.get(name), dict) and "unit" in table[name]:
        return str(table[name]["unit"]), "metadata"
    for prefix, unit in UNIT_BY_PREFIX:
        if name.startswith(prefix):
            return unit, "name prefix"
    return "", "unknown"


def candidate_frequencies(f_r1: float, f_r2: float, bearing_freqs: list[dict], two_bsf: bool = False) -> dict:
    """Named frequencies [Hz] a line or a sideband spacing may match: shaft speeds and bearing lines.

    ``bearing_freqs`` is one ``{ftf, bpfo, bpfi, bsf}`` dict [Hz] per bearing (the run's
    ``metadata["bearing_frequencies_hz"]``). Bearings with identical frequencies (1 and 2, 3 and
    4 in the shipped sets) are merged into one name such as ``"BPFO 1,2"``. With ``two_bsf``
    each bearing also gets ``"2 BSF j"``: a ball defect strikes both races once per ball
    revolution, so its repetition rate is 2 BSF.
    """
    out = {"f_r1": float(f_r1), "f_r2": float(f_r2)}
    merged: dict[tuple[str, float], list[int]] = {}
    keys = ("ftf", "bpfo", "bpfi", "bsf") + (("2bsf",) if two_bsf else ())
    for j, freqs in enumerate(bearing_freqs):
        for key in keys:
            f = 2.0 * freqs["bsf"] if key == "2bsf" else freqs[key]
            merged.setdefault((key, round(f, 9)), []).append(j + 1)
    for (key, f), labels in merged.items():
        label = "2 BSF" if key == "2bsf" else key.upper()
        out[f"{label} {','.join(str(j) for j in labels)}"] = float(f)
    return out


def characteristic_frequencies(metadata: dict) -> dict:
    """The named frequencies of a saved run, from its metadata [Hz].

    Returns ``{"carriers": {"f_m": ...}, "candidates": {...}, "step_grid_beat_hz": ...}``:
    ``candidates`` holds f_r1, f_r2, every bearing's FTF, BPFO, BPFI, BSF and 2 BSF
    (:func:`candidate_frequencies`) and, for a fixed-step solver, ``"step-grid beat"``
    (:func:`step_grid_beat` of f_m and ``dt_s``). Whatever the metadata lacks is left out, so
    a hand-made result with no metadata gives empty dicts.
    """
    meta = metadata or {}
    f_m = meta.get("mesh_frequency_hz")
    f_r1 = meta.get("input_speed_hz")
    f_r2 = meta.get("output_speed_hz")
    carriers = {"f_m": float(f_m)} if f_m else {}
    cands: dict = {}
    if f_r1 and f_r2:
        cands = candidate_frequencies(f_r1, f_r2, meta.get("bearing_frequencies_hz") or [], two_bsf=True)
    elif f_r1:
        cands = {"f_r1": float(f_r1)}
    beat = None
    dt = meta.get("dt_s")
    if f_m and dt and str(meta.get("solver", "rk4")) not in VARIABLE_STEP_SOLVERS:
        beat = step_grid_beat(float(f_m), float(dt))
        if beat is not None:
            cands["step-grid beat"] = float(beat)
    return {"carriers": carriers, "candidates": cands, "step_grid_beat_hz": beat}


def unresolved_pairs(named: dict, resolution: float, min_bins: float = LINE_SEPARATION_BINS) -> list[dict]:
    """Pairs of named frequencies closer than ``min_bins`` bins of ``resolution`` [Hz].

    Two Hann-windowed lines closer than about 2.5 bins merge into one maximum (the main lobe is
    +-2 bins wide), so a spectrum of that resolution cannot tell them apart; the pair needs a
    record of at least ``min_bins / separation`` seconds. Equal frequencies are skipped (they
    are one line with two names, merged by :func:`candidate_frequencies`).

    Returns ``[{"a", "a_hz", "b", "b_hz", "separation_hz", "needed_duration_s"}]``.
    """
    items = sorted(named.items(), key=lambda kv: kv[1])
    out = []
    for i, (na, fa) in enumerate(items):
        for nb, fb in items[i + 1 :]:
            d = abs(fb - fa)
            if d > 1e-9 * max(abs(fa), abs(fb), 1.0) and d < min_bins * resolution:
                out.append(
                    {"a": na, "a_hz": float(fa), "b": nb, "b_hz": float(fb), "separation_hz": float(d),
                     "needed_duration_s": float(min_bins / d)}
                )
    return out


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


# --- one channel of a saved run: the ``analyze`` command -----------------------------------

#: Output format of :func:`diagnose` (``analyze --json``); documented in ``docs/analysis.md``.
DIAGNOSIS_SCHEMA = "exudyn_gearbox.analyze/1"


def _drop_leakage(lines: list[dict], resolution: float) -> list[dict]:
    """Drop lines that are Hann side lobes of a stronger line (the rule of :func:`find_lines`)."""
    if not lines:
        return []
    order = sorted(range(len(lines)), key=lambda i: -lines[i]["amplitude"])
    f = np.array([lines[i]["freq_hz"] for i in order])
    a = np.array([lines[i]["amplitude"] for i in order])
    keep = np.ones(f.size, dtype=bool)
    for j in range(1, f.size):
        stronger = a[:j] > a[j]
        if not stronger.any():
            continue
        d = np.abs(f[j] - f[:j][stronger]) / resolution
        with np.errstate(divide="ignore", invalid="ignore"):
            lobe = 3.0 * a[:j][stronger] / (math.pi * d * (d * d - 1.0))
        if np.any((d <= 2.0) | (a[j] < lobe)):
            keep[j] = False
    return [lines[order[j]] for j in range(f.size) if keep[j]]


def _named_lines(lines, carriers, candidates, tol, unit, f_r1, harmonics: int = 0) -> list[dict]:
    """Lines with their causes (:func:`name_frequency`, carriers up to the line's frequency).

    With ``harmonics`` > 0 (envelope spectra), a line is first named as a harmonic
    ``n candidate`` (n <= harmonics) and only failing that as a combination with a carrier: a
    repetition rate shows as a long harmonic series, which a combination of up to three
    candidates with f_m would otherwise explain by chance.
    """
    out = []
    for ln in lines:
        f_c = max(carriers.values()) if carriers else 0.0
        max_k = max(3, int(ln["freq_hz"] / f_c) + 1) if f_c > 0 else 3
        names = []
        if harmonics:
            names = name_frequency(ln["freq_hz"], {}, candidates, tol, max_n=harmonics, all_names=True)
        if not names:
            names = name_frequency(ln["freq_hz"], carriers, candidates, tol, max_carrier=max_k, max_n=3,
                                   all_names=True)
        out.append(
            {
                "frequency_hz": ln["freq_hz"],
                "amplitude": ln["amplitude"],
                "unit": unit,
                "cause": names[0][0] if names else None,
                "cause_error_hz": names[0][1] if names else None,
                "alternatives": [n for n, _ in names[1:]],
                "order": ln["freq_hz"] / f_r1 if f_r1 else None,
                "floor": ln.get("floor"),
            }
        )
    return out


def parse_band(text: str) -> tuple[float, float] | str:
    """``"auto"`` or ``"LOW-HIGH"`` [Hz] -> ``"auto"`` or (low, high); ValueError if neither."""
    text = text.strip()
    if text == "auto":
        return "auto"
    lo_text, sep, hi_text = text.partition("-")
    try:
        if not sep:
            raise ValueError
        lo, hi = float(lo_text), float(hi_text)
    except ValueError:
        raise ValueError(f"{text!r}: expected 'auto' or LOW-HIGH in Hz, e.g. 3000-5000") from None
    if not (math.isfinite(lo) and math.isfinite(hi) and lo < hi):
        raise ValueError(f"{text!r}: LOW must be below HIGH (Hz)")
    return lo, hi


def diagnose(
    result,
    channel: str = "a_r1",
    envelope=None,
    t_start: float | None = None,
    n_lines: int = 20,
    p_fa: float = 1e-3,
) -> dict:
    """Lines, sideband families and (optionally) the envelope lines of one channel of a result.

    Parameters
    ----------
    result : SimulationResult
        Any saved result; the named frequencies come from its metadata
        (:func:`characteristic_frequencies`) and are simply absent if it has none.
    channel : str
        The analysed channel.
    envelope : None, "auto" or (low, high)
        Band [Hz] of the squared envelope spectrum; ``"auto"``: the :func:`fast_kurtogram`'s
        most impulsive band at least twice as wide as the highest named bearing or shaft
        frequency (so that line and its sidebands fit into the envelope spectrum).
    t_start : float, optional
        Start of the analysed window [s]; default :func:`exudyn_gearbox.signal.default_transient`.
    n_lines : int
        The ``n_lines`` largest lines are listed (spectrum and envelope spectrum each).
    p_fa : float
        False-alarm probability per spectrum of the line detector (:func:`find_lines`).

    Returns
    -------
    dict
        The ``analyze --json`` object, schema :data:`DIAGNOSIS_SCHEMA` (``docs/analysis.md``).
    """
    from exudyn_gearbox.errors import GearboxError
    from exudyn_gearbox.signal import amplitude_spectrum, default_transient

    meta = result.metadata or {}
    if channel not in result.channels:
        raise GearboxError(f"no channel {channel!r}")
    t_end = float(result.time[-1])
    t_start = default_transient(t_end) if t_start is None else float(t_start)
    fs = result.sample_rate
    unit, unit_source = channel_unit(meta, channel)
    spec = amplitude_spectrum(result, channel, t_start=t_start)
    res = spec.resolution
    keep = result.time >= t_start - 1e-12
    x = np.asarray(result[channel][keep], float)
    freqs = characteristic_frequencies(meta)
    carriers, cands = freqs["carriers"], freqs["candidates"]
    f_r1 = meta.get("input_speed_hz")
    tol = 0.5 * res
    named = dict(carriers, **cands)
    f_lo = 2.5 * res  # above the DC bin's leakage
    lines = find_lines(spec, f_lo, fs / 2.0, p_fa=p_fa)
    lines = sorted(_drop_leakage(lines, res), key=lambda ln: -ln["amplitude"])[:n_lines]
    out = {
        "schema": DIAGNOSIS_SCHEMA,
        "channel": channel,
        "unit": unit,
        "unit_source": unit_source,
        "sample_rate_hz": float(fs),
        "t_start_s": float(spec.t_start),
        "t_end_s": t_end,
        "window": spec.window,
        "frequency_resolution_hz": float(res),
        "detection": {"p_fa": p_fa, "factor": detection_factor(int(np.count_nonzero(spec.frequency >= f_lo)), p_fa),
                      "floor": "running median over +-50 bins", "name_tolerance_hz": tol},
        "characteristic_frequencies_hz": named,
        "unresolved": unresolved_pairs(named, res),
        "lines": _named_lines(lines, carriers, cands, tol, unit, f_r1),
        "sidebands": [],
        "envelope": None,
    }
    f_m = carriers.get("f_m")
    for k in (1, 2):
        if not f_m or k * f_m + 0.45 * f_m >= fs / 2.0:
            continue
        sb = identify_sidebands(spec, k * f_m, cands, max_order=5, band=0.45 * f_m)
        out["sidebands"].append(
            {
                "carrier": "f_m" if k == 1 else f"{k} f_m",
                "carrier_hz": sb["carrier_hz"],
                "carrier_amplitude": sb["carrier_amplitude"],
                "threshold": sb["threshold"],
                "families": [
                    {
                        "spacing_hz": fam["spacing_hz"],
                        "cause": fam["match"],
                        "cause_hz": fam["match_hz"],
                        "also_within_tolerance": [c for c in fam["candidates_within_tolerance"] if c != fam["match"]],
                        "both_sides": fam["both_sides"],
                        "summed_amplitude": fam["summed_amplitude"],
                        "lines": [{"n": ln["n"], "frequency_hz": ln["freq_hz"], "amplitude": ln["amplitude"]}
                                  for ln in fam["lines"]],
                        "named_lines": [{"n": ln["n"], "frequency_hz": ln["nominal_hz"], "amplitude": ln["amplitude"]}
                                        for ln in fam["named_lines"]],
                    }
                    for fam in sb["families"]
                ],
            }
        )
    if envelope is not None:
        kurtogram = None
        if isinstance(envelope, str):
            if envelope != "auto":
                envelope = parse_band(envelope)
        if envelope == "auto":
            if x.size < 512:
                raise GearboxError(f"only {x.size} samples after the transient: the kurtogram needs >= 512; "
                                   "give the band (LOW-HIGH) or a shorter transient")
            faults = [f for name, f in cands.items() if name != "step-grid beat"]
            min_bw = 2.0 * max(faults) if faults else 0.0
            kg = fast_kurtogram(x, fs, min_bandwidth=min_bw)
            kurtogram = dict(kg["best"], min_bandwidth_hz=min_bw, levels=len(kg["levels"]))
            band = kg["best"]["band_hz"]
        else:
            band = (float(envelope[0]), float(envelope[1]))
            if not 0.0 < band[0] < band[1] < fs / 2.0:
                raise GearboxError(
                    f"envelope band {band[0]:g}-{band[1]:g} Hz: must lie inside (0, fs/2 = {fs / 2:g}) Hz"
                )
        es = envelope_spectrum(x, fs, band, squared=True, channel=channel, input_speed=float(f_r1 or 1.0),
                               t_start=float(spec.t_start))
        e_hi = min(band[1] - band[0], fs / 2.0)
        elines = find_lines(es, f_lo, e_hi, p_fa=p_fa)
        elines = sorted(_drop_leakage(elines, es.resolution), key=lambda ln: -ln["amplitude"])[:n_lines]
        e_unit = f"({unit})^2" if unit else ""
        power = spec.amplitude[1:] ** 2
        in_band = (spec.frequency[1:] >= band[0]) & (spec.frequency[1:] <= band[1])
        fraction = float(power[in_band].sum() / power.sum()) if power.sum() > 0 else 0.0
        out["envelope"] = {
            "band_hz": [float(band[0]), float(band[1])],
            "band_source": "kurtogram" if kurtogram else "given",
            "kurtogram": kurtogram,
            "squared": True,
            "band_power_fraction": fraction,
            "unit": e_unit,
            "frequency_resolution_hz": float(es.resolution),
            "search_hz": [f_lo, e_hi],
            "lines": _named_lines(elines, carriers, cands, tol, e_unit, f_r1, harmonics=10),
        }
        out["_envelope_spectrum"] = es
    out["_spectrum"] = spec
    return out


def public(diagnosis: dict) -> dict:
    """The JSON-serialisable part of a :func:`diagnose` result (drops the spectra objects)."""
    return {k: v for k, v in diagnosis.items() if not k.startswith("_")}


def _tex_unit(unit: str) -> str:
    return unit.replace("^2", "$^2$") if unit else "unit unknown"


def plot_diagnosis(result, diagnosis: dict, path, force: bool = False, dpi: int = 120):
    """Figure of a :func:`diagnose` result: time signal, spectrum, squared envelope spectrum.

    The named frequencies of the run are marked (harmonics of f_m on the spectrum, shaft and
    bearing frequencies on the envelope spectrum), the detected lines dotted. Drawn on a
    :class:`matplotlib.figure.Figure` (no global backend switch) and written atomically: to a
    temporary file in the target folder, then renamed. Returns the path.
    """
    from pathlib import Path

    from matplotlib.figure import Figure

    from exudyn_gearbox.errors import GearboxError

    path = Path(path)
    if not path.parent.is_dir():
        raise GearboxError(f"plot folder {str(path.parent)!r} does not exist")
    if path.exists() and not force:
        raise GearboxError(f"plot file {str(path)!r} exists; use --force to overwrite it")
    d = diagnosis
    ch, unit = d["channel"], d["unit"]
    named = d["characteristic_frequencies_hz"]
    spec = d["_spectrum"]
    env = d.get("envelope")
    rows = 3 if env else 2
    fig = Figure(figsize=(12, 3.4 * rows))
    # fixed margins (a constrained layout would lay all text out twice: half the drawing time)
    fig.subplots_adjust(left=0.08, right=0.78, top=1 - 0.15 / rows, bottom=0.25 / rows, hspace=0.5)
    grid = fig.add_gridspec(rows, 2, width_ratios=(3, 1), wspace=0.12)
    axes = [fig.add_subplot(grid[0, 0]), fig.add_subplot(grid[0, 1])]
    axes += [fig.add_subplot(grid[i, :]) for i in range(1, rows)]
    # time signal: the whole record, and a zoom on the last mesh periods (or 1 % of the record)
    t, y = result.time, result[ch]
    ax = axes[0]
    ax.plot(t, y, lw=0.4, color="C0")
    ax.axvspan(float(t[0]), d["t_start_s"], color="0.85")
    ax.set_xlabel("time [s]")
    ax.set_ylabel(f"{ch} [{_tex_unit(unit)}]")
    ax.set_xlim(float(t[0]), float(t[-1]))
    ax.set_title(f"{ch}, sampled at {d['sample_rate_hz']:.6g} Hz; analysed {d['t_start_s']:.3g} ... "
                 f"{d['t_end_s']:.3g} s", fontsize=10)
    ax.grid(alpha=0.3)
    f_m = named.get("f_m")
    span = 5.0 / f_m if f_m else 0.01 * (float(t[-1]) - float(t[0]))
    zoom = t >= float(t[-1]) - span
    ax = axes[1]
    ax.sharey(axes[0])
    ax.tick_params(axis="y", labelleft=False)
    ax.plot(t[zoom], y[zoom], lw=0.8, color="C0", label=ch)
    ax.axvspan(float(t[0]), d["t_start_s"], color="0.85", label="start-up transient\n(not analysed)")
    ax.set_xlim(float(t[zoom][0]), float(t[-1]))
    ax.set_xlabel("time [s]")
    ax.set_title("last 5 mesh periods" if f_m else "last 1 % of the record", fontsize=10)
    ax.grid(alpha=0.3)
    ax.tick_params(axis="x", labelsize=8)
    ax.legend(loc="upper left", bbox_to_anchor=(1.03, 1.0), fontsize=8)
    # spectrum
    ax = axes[2]
    amp = np.maximum(spec.amplitude, 1e-300)
    top = max([ln["frequency_hz"] for ln in d["lines"]] + [0.0])
    f_max = min(d["sample_rate_hz"] / 2.0, max(1.1 * top, (env["band_hz"][1] * 1.1) if env else 0.0, 1.0))
    shown = spec.frequency <= f_max
    ax.semilogy(spec.frequency[shown], amp[shown], lw=0.6, color="C0", label="amplitude spectrum")
    ax.set_title(f"amplitude spectrum ({d['window'].capitalize()} window, "
                 f"{d['frequency_resolution_hz']:.4g} Hz bins)", fontsize=10)
    if f_m:
        for k in range(1, int(f_max // f_m) + 1):
            ax.axvline(k * f_m, color="0.4", ls=":", lw=0.8, label=f"k f$_m$, f$_m$ = {f_m:.5g} Hz"
                       if k == 1 else None)
    if env:
        lo, hi = env["band_hz"]
        ax.axvspan(lo, hi, color="C1", alpha=0.15, label="envelope band"
                   + (" (kurtogram)" if env["band_source"] == "kurtogram" else ""))
    if d["lines"]:
        ax.plot([ln["frequency_hz"] for ln in d["lines"]], [ln["amplitude"] for ln in d["lines"]], "v",
                color="C3", ms=4, label=f"{len(d['lines'])} largest lines")
    ax.set_xlim(0, f_max)
    floor = np.median(amp[shown]) if shown.any() else 1.0
    ax.set_ylim(max(floor / 10.0, amp[shown].max() * 1e-7), amp[shown].max() * 3.0)
    ax.set_xlabel("frequency [Hz]")
    ax.set_ylabel(f"amplitude [{_tex_unit(unit)}]")
    ax.grid(alpha=0.3, which="both", lw=0.4)
    ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=8)
    # envelope spectrum
    if env:
        ax = axes[3]
        es = d["_envelope_spectrum"]
        markers = {k: v for k, v in named.items() if k != "f_m"}
        faults = [v for v in markers.values()]
        e_max = min(env["search_hz"][1], max(3.5 * max(faults), 5.0 * es.resolution) if faults else env["search_hz"][1])
        sel = (es.frequency <= e_max) & (es.frequency >= env["search_hz"][0])
        ax.plot(es.frequency[sel], es.amplitude[sel], lw=0.7, color="C0", label="squared envelope spectrum")
        styles = ["-", "--", "-.", ":"]
        for i, (name, f) in enumerate(sorted(markers.items(), key=lambda kv: kv[1])):
            if f <= e_max:
                ax.axvline(f, color=f"C{(i % 9) + 1}", ls=styles[(i // 9) % 4], lw=1.0, alpha=0.85,
                           label=f"{name} {f:.4g} Hz")
        seen = [ln for ln in env["lines"] if ln["frequency_hz"] <= e_max]
        if seen:
            ax.plot([ln["frequency_hz"] for ln in seen], [ln["amplitude"] for ln in seen], "v",
                    color="k", ms=4, label="detected lines")
        ax.set_xlim(0, e_max)
        if sel.any():
            ax.set_ylim(0, 1.15 * float(es.amplitude[sel].max()))
        ax.set_xlabel("frequency [Hz]")
        ax.set_ylabel(f"SES amplitude [{_tex_unit(env['unit'])}]")
        lo, hi = env["band_hz"]
        title = f"squared envelope spectrum of {ch} band-passed to {lo:.5g}-{hi:.5g} Hz"
        if env["kurtogram"]:
            k = env["kurtogram"]
            title += f" (fast kurtogram: level {k['level']:.3g}, kurtosis {k['kurtosis']:.3g})"
        outside = [ln for ln in env["lines"] if ln["frequency_hz"] > e_max][:3]
        if outside:
            title += "\nlargest lines beyond the view: " + ", ".join(
                f"{ln['frequency_hz']:.5g} Hz ({ln['cause'] or 'unidentified'})" for ln in outside)
        ax.set_title(title, fontsize=10)
        ax.grid(alpha=0.3)
        ax.legend(loc="center left", bbox_to_anchor=(1.01, 0.5), fontsize=7)
    from exudyn_gearbox.files import write_atomically

    return write_atomically(path, lambda fh: fig.savefig(fh, format=path.suffix.lstrip(".").lower(), dpi=dpi),
                            force=True, option="--plot")
