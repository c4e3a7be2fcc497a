"""Localized bearing faults and their expected signatures, checked on simulated signals.

Each fault case states its expected signature before anything runs (:data:`EXPECTED`); the
check then reads the squared envelope spectrum (SES, :func:`~exudyn_gearbox.analysis.envelope_spectrum`)
of the resonator acceleration of the faulty bearing and the spacing of the impulses in its
envelope:

* outer-race spall: SES lines at BPFO and its harmonics; impulses 1 / BPFO apart;
* inner-race spall: SES lines at BPFI with sidebands BPFI +- f_r, and f_r itself (the spall
  turns through the load zone once per revolution); impulses 1 / BPFI apart;
* ball spall: SES lines at 2 BSF (the spall meets both races once per spin) with sidebands
  2 BSF +- FTF, and FTF (the ball is carried round by the cage); impulses 1 / (2 BSF) apart.
* cracked tooth (:data:`CRACK_EXPECTED`, :func:`evaluate_crack`): the mesh stiffness drops
  once per revolution of the cracked gear, while the pair with the cracked tooth is in mesh
  (dips 1 / f_r apart, lines at f_r, 2 f_r, 3 f_r in the spectrum of k_t); the spectrum of the
  resonator acceleration gets the families f_m +- k f_r (k = 1, 2, 3); and the crack's part of
  the signal (the cracked run minus the healthy one) is an impulse train 1 / f_r apart.

A line counts as present when it stands :func:`~exudyn_gearbox.analysis.detection_factor`
(false-alarm probability 1e-3 over the band's bins) above the SES's local median floor.

Operating point. With the paper's transmission-error amplitude (e_m = 20 um, Eq. 23) the
dynamic mesh force exceeds the static one, the bearings' load reverses at f_m and the rings
rattle through their clearance: inner-race and ball spalls are then buried under the
rattling (measured: no line at BPFI or 2 BSF stands out). The fault cases therefore run at
``te_amplitude`` = 1 um by default (:func:`fault_parameters`), where the load zone stays
loaded; the outer-race spall shows at either setting.
"""

from __future__ import annotations

import dataclasses
import math
import re

import numpy as np

EXPECTED = {
    "outer": {"lines": ("bpfo", "2*bpfo", "3*bpfo"), "impulse_rate": "bpfo",
              "text": "SES lines at BPFO, 2 BPFO, 3 BPFO; impulses 1/BPFO apart"},
    "inner": {"lines": ("bpfi", "bpfi-fr", "bpfi+fr", "fr"), "impulse_rate": "bpfi",
              "text": "SES lines at BPFI, BPFI - f_r, BPFI + f_r and f_r; impulses 1/BPFI apart"},
    "ball": {"lines": ("2*bsf", "2*bsf-ftf", "2*bsf+ftf", "ftf"), "impulse_rate": "2*bsf",
             "text": "SES lines at 2 BSF, 2 BSF - FTF, 2 BSF + FTF and FTF; impulses 1/(2 BSF) apart"},
}
"""Expected signature of each fault location, stated before the simulation is checked."""

CRACK_EXPECTED = {
    "stiffness_lines": ("f_r", "2*f_r", "3*f_r"),
    "lines": ("f_m-f_r", "f_m+f_r", "f_m-2*f_r", "f_m+2*f_r", "f_m-3*f_r", "f_m+3*f_r"),
    "text": ("k_t dips once per revolution of the cracked gear (1/f_r apart) and has lines at f_r, 2 f_r, "
             "3 f_r; a_r1 has lines at f_m +- f_r, f_m +- 2 f_r, f_m +- 3 f_r, each above the detection "
             "threshold and >= 10 x the healthy run's; the crack's part of a_r1 (cracked minus healthy run) "
             "is an impulse train 1/f_r apart"),
}
"""Expected signature of a cracked tooth (f_r: the speed of the cracked gear's shaft), stated
before the simulation is checked."""

CRACK_RISE = 10.0
"""Smallest rise of a crack line over the healthy run's [-]: the healthy model has no
once-per-revolution mechanism, its lines at f_m +- k f_r are leakage and numerics."""

SPALL = {"width": 1.0e-3, "depth": 5.0e-6, "profile": "rectangular"}
"""Default spall of the fault cases: 1 mm wide, 5 um deep (a small, early spall)."""


def line_frequency(name: str, bearing: int, metadata: dict, shaft: str = "f_r1") -> float:
    """Frequency [Hz] of ``"[k*]name[+-[j*]name]"`` (names ftf, bpfo, bpfi, bsf of bearing
    ``bearing``, and fr, the speed ``shaft`` of its shaft: ``"f_r1"`` or ``"f_r2"``) from a
    run's metadata, read by the sweep features' ``line:`` grammar
    (:func:`exudyn_gearbox.sweep.features.parse_line`)."""
    from exudyn_gearbox.sweep.features import parse_line

    label = str(bearing)
    text = re.sub(r"[a-z]+", lambda m: shaft if m.group(0) == "fr" else f"{m.group(0)}_{label}", name)
    return parse_line(text).value(metadata)


def bearing_lines(metadata: dict, bearing: int) -> dict:
    """``{"ftf", "bpfo", "bpfi", "bsf"}`` [Hz] of bearing ``bearing`` from a run's registry of
    named frequencies (:func:`exudyn_gearbox.frequencies.registry_of_metadata`)."""
    from exudyn_gearbox.frequencies import BEARING_LINES, registry_of_metadata

    registry = registry_of_metadata(metadata)
    return {line: registry[f"{line}_{bearing}"] for line in BEARING_LINES}


def fault_parameters(setup, location: str | None, bearing: int = 1, angle: float | None = None,
                     te_amplitude: float | None = 1e-6, t_end: float = 1.2, **spall):
    """The run setup ``setup`` with a spall on bearing ``bearing`` (1-based; None: healthy), at
    the fault cases' operating point (``te_amplitude`` [m], None keeps the set's; ``t_end`` [s]).

    The outer-race spall is put at the azimuth of the bearing's static load (``angle`` None),
    where the balls carry load as they pass; inner and ball spalls start at angle 0."""
    from exudyn_gearbox.parameters.core import BearingDefect
    from exudyn_gearbox.simulation import with_overrides

    changes = {} if te_amplitude is None else {"gear.te_amplitude": te_amplitude}
    setup = with_overrides(setup, changes, t_end=t_end)
    if location is None:
        return setup
    if angle is None:
        angle = load_azimuth(setup.params, bearing) if location == "outer" else 0.0
    defect = BearingDefect(location=location, angle=angle, ball=0, **dict(SPALL, **spall))
    bearings = list(setup.params.bearings)
    bearings[bearing - 1] = dataclasses.replace(bearings[bearing - 1], defect=defect)
    return dataclasses.replace(setup, params=dataclasses.replace(setup.params, bearings=tuple(bearings)))


def load_azimuth(params, bearing: int = 1) -> float:
    """Azimuth [rad] of the ball-contact force on the outer ring of ``bearing`` at the static
    equilibrium: the centre of its load zone."""
    from exudyn_gearbox.model.equations import auxiliary_outputs
    from exudyn_gearbox.model.linearization import static_equilibrium
    from exudyn_gearbox.model.system import build_system

    system = build_system(params)
    t0, q0 = static_equilibrium(system)
    aux = auxiliary_outputs(system, t0, q0, np.zeros_like(q0))
    return math.atan2(aux[f"F_y{bearing}"], aux[f"F_x{bearing}"])


def impulse_spacing(x: np.ndarray, fs: float, band: tuple[float, float], rate_hz: float) -> dict:
    """Spacing of the impulses in the envelope of ``x`` in ``band`` [s] against 1 / ``rate_hz``.

    The spacing is the lag of the largest autocorrelation of the envelope (mean removed) within
    0.5 to 1.5 expected spacings: a periodic impulse train puts its maximum there at the train's
    period, whatever modulates the impulses' strength (the load zone, for an inner-race spall).
    ``prominence`` is that autocorrelation over the largest at lags beyond 1.5 spacings up to 4.
    """
    from exudyn_gearbox.analysis.envelope import analytic_band

    env = np.abs(analytic_band(x, fs, band))
    env = env - env.mean()
    n = env.size
    spec = np.fft.rfft(env, 2 * n)
    ac = np.fft.irfft(spec * np.conj(spec))[:n]
    ac = ac / ac[0]
    expected = fs / rate_hz
    lo, hi = int(0.5 * expected), min(n - 1, int(math.ceil(1.5 * expected)))
    lag = lo + int(np.argmax(ac[lo:hi + 1]))
    spacing = lag / fs
    return {"spacing_s": spacing, "expected_spacing_s": 1.0 / rate_hz,
            "relative_error": abs(spacing * rate_hz - 1.0), "autocorrelation": float(ac[lag])}


def envelope_of(result, channel: str, band=(2000.0, 6000.0), t_start: float = 0.2):
    """Squared envelope spectrum of ``channel`` in ``band`` [Hz] after ``t_start`` [s]."""
    from exudyn_gearbox.analysis.envelope import envelope_spectrum
    from exudyn_gearbox.frequencies import registry_of_metadata

    keep = result.time >= t_start - 1e-12
    return envelope_spectrum(np.asarray(result[channel][keep]), result.sample_rate, band, channel=channel,
                             input_speed=registry_of_metadata(result.metadata)["f_r1"], t_start=t_start)


def evaluate(result, location: str, bearing: int = 1, shaft: str = "f_r1", band=(2000.0, 6000.0),
             t_start: float = 0.2, healthy_ses=None) -> dict:
    """Check the expected signature of ``location`` on ``result``, the resonator acceleration
    ``a_r<bearing>`` (``shaft``: the speed of its shaft, as :func:`line_frequency`;
    ``healthy_ses``: :func:`envelope_of` the same run without the spall, for
    the rise of each line).

    Returns
    -------
    dict
        ``expected`` (text), ``lines`` (per expected line: ``name``, ``nominal_hz``,
        ``freq_hz``, ``amplitude``, ``floor``, ``snr``, ``detected``, ``rise_over_healthy``),
        ``threshold`` (the detection factor), ``impulses`` (:func:`impulse_spacing`),
        ``pass`` (every line detected and the impulse spacing within 2 %) and ``ses``.
    """
    from exudyn_gearbox.analysis.lines import detection_factor, line_amplitude, local_floor

    channel = f"a_r{bearing}"
    meta = result.metadata
    ses = envelope_of(result, channel, band, t_start)
    f_max = 6.0 * max(bearing_lines(meta, bearing).values())
    n_bins = int(np.count_nonzero((ses.frequency > 0) & (ses.frequency <= f_max)))
    threshold = detection_factor(n_bins, 1e-3)
    floor = local_floor(ses.amplitude, 50)
    spec = EXPECTED[location]
    lines = []
    for name in spec["lines"]:
        f0 = line_frequency(name, bearing, meta, shaft)
        line = line_amplitude(ses, f0)
        i = int(round(line["freq_hz"] / ses.resolution))
        snr = line["amplitude"] / float(floor[i])
        rise = None
        if healthy_ses is not None:
            rise = line["amplitude"] / max(line_amplitude(healthy_ses, f0)["amplitude"], 1e-300)
        lines.append({"name": name, "nominal_hz": f0, "freq_hz": line["freq_hz"],
                      "amplitude": line["amplitude"], "floor": float(floor[i]), "snr": snr,
                      "detected": bool(snr >= threshold), "rise_over_healthy": rise})
    keep = result.time >= t_start - 1e-12
    impulses = impulse_spacing(np.asarray(result[channel][keep]), result.sample_rate, band,
                               line_frequency(spec["impulse_rate"], bearing, meta, shaft))
    ok = all(ln["detected"] for ln in lines) and impulses["relative_error"] < 0.02
    return {"location": location, "expected": spec["text"], "lines": lines, "threshold": threshold,
            "impulses": impulses, "unit": f"({result.unit(channel)})^2", "pass": bool(ok), "ses": ses}


def run_fault_cases(setup, bearing: int = 1, locations=("outer", "inner", "ball"), progress=None,
                    **options) -> dict:
    """Simulate the healthy case and each fault on bearing ``bearing`` of the run setup
    ``setup`` and evaluate them.

    ``options`` go to :func:`fault_parameters` (``te_amplitude``, ``t_end``, spall keys).
    Returns ``{location: evaluation}`` (:func:`evaluate`) plus ``"healthy"`` (the healthy
    run's evaluation against each location's lines, for comparison).
    """
    from exudyn_gearbox.backends import numpy_backend
    from exudyn_gearbox.model.system import build_system
    from exudyn_gearbox.outputs import OutputSpec

    healthy_setup = fault_parameters(setup, None, bearing, **{k: v for k, v in options.items()
                                                                 if k in ("te_amplitude", "t_end")})
    spec = OutputSpec((f"a_r{bearing}",))
    healthy_system = build_system(healthy_setup.params, duration=healthy_setup.solver.t_end)
    f_r = healthy_system.shaft_speed_of_bearing(bearing - 1)
    shaft = "f_r1" if f_r == healthy_system.input_speed else "f_r2"
    healthy = numpy_backend.simulate(healthy_system, healthy_setup.solver, outputs=spec)
    healthy_ses = envelope_of(healthy, f"a_r{bearing}")
    out = {}
    for k, location in enumerate(locations):
        p = fault_parameters(setup, location, bearing, **options)
        run = numpy_backend.simulate(build_system(p.params, duration=p.solver.t_end), p.solver, outputs=spec)
        out[location] = evaluate(run, location, bearing, shaft, healthy_ses=healthy_ses)
        out[location]["healthy"] = evaluate(healthy, location, bearing, shaft)
        if progress:
            progress((k + 1) / len(locations))
    out["frequencies"] = dict(bearing_lines(healthy.metadata, bearing), fr=f_r)
    return out


def crack_parameters(setup, member: str = "pinion", tooth: int = 0, depth_fraction: float = 0.5,
                     angle_deg: float = 45.0, t_end: float = 1.0):
    """The run setup ``setup`` with a root crack of ``depth_fraction`` of the deepest the model represents
    (:func:`~exudyn_gearbox.physics.tooth_crack.max_crack_depth`) at ``angle_deg``, run for
    ``t_end`` [s]; ``depth_fraction`` None: healthy (the same run length)."""
    from exudyn_gearbox.physics.tooth_crack import max_crack_depth
    from exudyn_gearbox.simulation import with_overrides

    if depth_fraction is None:
        return with_overrides(setup, {}, t_end=t_end)
    params = setup.params
    q_max = max_crack_depth(params.gear, member, math.radians(angle_deg), params.options.tooth_model)
    return with_overrides(setup, {"gear.crack.member": member, "gear.crack.tooth": tooth,
                                   "gear.crack.depth": depth_fraction * q_max,
                                   "gear.crack.angle_deg": angle_deg}, t_end=t_end)


def _lines_of(spectrum, names, shaft: str, metadata: dict, healthy=None) -> list[dict]:
    """Amplitude, local floor, SNR and rise over ``healthy`` of each named line (``f_r``: the
    speed ``shaft``) in an amplitude spectrum."""
    from exudyn_gearbox.analysis.lines import line_amplitude, local_floor
    from exudyn_gearbox.sweep.features import parse_line

    floor = local_floor(spectrum.amplitude, 50)
    out = []
    for name in names:
        f0 = parse_line(name.replace("f_r", shaft)).value(metadata)
        line = line_amplitude(spectrum, f0)
        i = min(int(round(line["freq_hz"] / spectrum.resolution)), floor.size - 1)
        rise = None
        if healthy is not None:
            rise = line["amplitude"] / max(line_amplitude(healthy, f0)["amplitude"], 1e-300)
        out.append({"name": name.replace("f_r", shaft), "nominal_hz": f0, "freq_hz": line["freq_hz"],
                    "amplitude": line["amplitude"], "floor": float(floor[i]),
                    "snr": line["amplitude"] / float(floor[i]), "rise_over_healthy": rise})
    return out


def stiffness_dips(k_cracked: np.ndarray, k_healthy: np.ndarray, fs: float, mesh_hz: float) -> dict:
    """Times between the drops of the mesh stiffness that the crack makes [s].

    The deficit k_healthy - k_cracked (same time grid) is above half its largest value only
    while the pair with the cracked tooth is in mesh; the starts of those intervals (gaps of
    more than half a mesh period) are one drop each. Returns their ``spacings_s``, the
    ``median_spacing_s`` and the largest relative ``deficit`` (over the healthy k_t).
    """
    deficit = np.asarray(k_healthy, float) - np.asarray(k_cracked, float)
    idx = np.nonzero(deficit > 0.5 * deficit.max())[0]
    if idx.size == 0:
        return {"spacings_s": [], "median_spacing_s": math.nan, "deficit": 0.0}
    starts = idx[np.r_[True, np.diff(idx) > 0.5 * fs / mesh_hz]]
    spacings = np.diff(starts) / fs
    median = float(np.median(spacings)) if spacings.size else math.nan
    return {"spacings_s": spacings.tolist(), "median_spacing_s": median,
            "deficit": float(np.max(deficit / np.asarray(k_healthy, float)))}


def evaluate_crack(result, healthy, shaft: str = "f_r1", channel: str = "a_r1", t_start: float = 0.2,
                   band=(2000.0, 6000.0)) -> dict:
    """Check :data:`CRACK_EXPECTED` on a cracked run against the healthy run of the same length.

    ``shaft``: the speed of the cracked gear's shaft (``"f_r1"`` pinion, ``"f_r2"`` gear). Both
    results need ``channel`` and ``mesh_stiffness``. Lines count as present at
    :func:`~exudyn_gearbox.analysis.detection_factor` (false-alarm probability 1e-3 over the
    bins up to 3 f_m) above the local median floor and :data:`CRACK_RISE` above the healthy run.

    Returns
    -------
    dict
        ``expected``, ``lines`` (of ``channel``) and ``stiffness_lines`` (of k_t), each with
        ``detected``; ``threshold``; ``dips`` (:func:`stiffness_dips`); ``impulses``
        (:func:`impulse_spacing` of the cracked minus the healthy ``channel`` in ``band``);
        ``pass``.
    """
    from exudyn_gearbox.analysis.lines import detection_factor
    from exudyn_gearbox.frequencies import registry_of_metadata

    meta = result.metadata
    registry = registry_of_metadata(meta)
    f_r, f_m = registry[shaft], registry["f_m"]
    spec, spec_h = result.spectrum(channel, t_start=t_start), healthy.spectrum(channel, t_start=t_start)
    threshold = detection_factor(int(np.count_nonzero(spec.frequency <= 3.0 * f_m)), 1e-3)
    lines = _lines_of(spec, CRACK_EXPECTED["lines"], shaft, meta, spec_h)
    k_lines = _lines_of(result.spectrum("mesh_stiffness", t_start=t_start), CRACK_EXPECTED["stiffness_lines"],
                        shaft, meta, healthy.spectrum("mesh_stiffness", t_start=t_start))
    for ln in lines + k_lines:
        ln["detected"] = bool(ln["snr"] >= threshold and ln["rise_over_healthy"] >= CRACK_RISE)
    keep = result.time >= t_start - 1e-12
    dips = stiffness_dips(result["mesh_stiffness"][keep], healthy["mesh_stiffness"][keep], result.sample_rate, f_m)
    dips["relative_error"] = abs(dips["median_spacing_s"] * f_r - 1.0)
    residual = np.asarray(result[channel][keep]) - np.asarray(healthy[channel][keep])
    impulses = impulse_spacing(residual, result.sample_rate, band, f_r)
    ok = (all(ln["detected"] for ln in lines + k_lines) and dips["relative_error"] < 0.02
          and impulses["relative_error"] < 0.02)
    return {"location": "crack", "expected": CRACK_EXPECTED["text"].replace("f_r", shaft), "lines": lines,
            "stiffness_lines": k_lines, "threshold": threshold, "dips": dips, "impulses": impulses,
            "unit": result.unit(channel), "pass": bool(ok)}


def run_crack_case(setup, member: str = "pinion", t_end: float = 1.0, **crack) -> dict:
    """Simulate the healthy and the cracked gearbox of the run setup ``setup`` (``crack``:
    :func:`crack_parameters`'s keys)
    and evaluate the crack's signature (:func:`evaluate_crack`) on ``a_r1``."""
    from exudyn_gearbox.backends import numpy_backend
    from exudyn_gearbox.model.system import build_system
    from exudyn_gearbox.outputs import OutputSpec

    spec = OutputSpec(("a_r1", "mesh_stiffness"))
    runs = {}
    for label, fraction in (("healthy", None), ("crack", crack.pop("depth_fraction", 0.5))):
        p = crack_parameters(setup, member, depth_fraction=fraction, t_end=t_end, **crack)
        runs[label] = numpy_backend.simulate(build_system(p.params, duration=p.solver.t_end), p.solver,
                                             outputs=spec)
    t_start = 0.2 if t_end > 0.5 else 0.4 * t_end
    out = evaluate_crack(runs["crack"], runs["healthy"], "f_r1" if member == "pinion" else "f_r2",
                         t_start=t_start)
    out["depth_m"] = runs["crack"].metadata.get("parameters", {}).get("gear", {}).get("crack", {}).get("depth")
    return out
