"""Waveforms, trends, orbits and convergence: local peaks per revolution, dominant order,
synchronous residual, star discrepancy, trend classes (Tables 3, 4), orbit axes (Fig. 11) and
the observed order of convergence.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.signal import find_peaks

from exudyn_gearbox.analysis.lines import line_amplitude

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
