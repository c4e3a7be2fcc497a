"""Generic case (issue 26): planetary stages, the shipped ``lin_parker_1999`` and ``planetary`` sets.

Both sets are the fixed reference, whatever set the report runs on (as the two-stage case's
set is). ``planetary`` (``exudyn_gearbox/parameters/sets/planetary.toml``): three planets, teeth
z_s / z_p / z_r = 28 / 32 / 92, potential-energy meshes, Hertz bearings, ring held, sun 30 Hz,
120 N m on the carrier: f_c = 7 Hz, f_m = z_r f_c = 644 Hz, f_pp = N f_c = 21 Hz. The model is
written in the frame turning with the carrier (docs/planetary.md).

Expected before running:

1. **Lin & Parker's frequencies.** ``lin_parker_1999`` at standstill (``modes --speed-hz 0``)
   on the numpy and on the Exudyn backend has each frequency of their Table 1 (Lin & Parker
   1999, J. Vib. Acoust. 121:316-321; :data:`LP_ROTATIONAL` once, :data:`LP_TRANSLATIONAL`
   twice) within :data:`MODE_TOLERANCE`, as often as they list it and of their class
   (rotational, translational): the issue's done-means.
2. **Mesh phasing (Parker 2000, J. Sound Vib. 236:561-573).** With N equally spaced planets
   the sun's net mesh torque carries harmonic l f_m only where l z_s / N is an integer, its net
   mesh force (in the carrier frame) only where l z_s / N is an integer +- 1
   (:func:`~exudyn_gearbox.analysis.planetary_loads.phasing_rule`). z_s = 28: for N = 3 (28/3)
   the torque at l = 3, 6 and the force at l = 1, 2, 4, 5; for N = 4 (z_s / N = 7, in phase)
   the torque at every l and no force; for N = 5 (28/5) the torque at l = 5, the force at
   l = 2, 3 and nothing at l = 1, 4, 6. Both loads in newtons (the torque as T / r_b,sun, the
   net tangential tooth force), each harmonic l = 1..6 of each run is present or suppressed as
   the rule says: the smallest present harmonic is at least 1 / :data:`SUPPRESSION` times the
   largest suppressed one. Why a ratio and 10: the rule is exact for a cyclically symmetric
   stage of identical meshes, so a suppressed harmonic has no floor of its own; what this model
   adds beyond the rule's derivation (each mesh's Delta a and misalignment from its own
   planet's motion, the members' and planets' Hertz bearings with their ball positions) leaves
   a residue, measured by the lead at 0.006-0.008 N without the Delta a feedback and up to
   0.04 N with it (0.15 s run); the harmonics the rule allows are set by the mesh force's own
   spectrum and start at 0.37 N (the force at l = 1, N = 3). A factor 10 (20 dB) between the
   weakest allowed and the strongest forbidden harmonic tells the two classes apart on any
   spectrum; measured (2026-12-24, quick build): 68.5 (N = 3), 170 (N = 4), 20.9 (N = 5).
3. **Planet-pass sidebands in the fixed sensor's signal** ``sensor_stage`` (the ring-planet
   mesh forces weighted by a Hann window of each planet's angle from a sensor on the ring,
   half-width 90 deg: McFadden & Smith 1985; :mod:`~exudyn_gearbox.analysis.planet_pass`).
   At l f_m + k f_c the planets' phases cancel unless (l z_r + k) mod N = 0: the lines come in
   the family k = k0 + j N (l = 1: k0 = 1, lines at k = 1, -2, 4, -5; l = 2: k0 = 2, at k = -1,
   2, -4, 5), spaced by f_pp and asymmetric about l f_m, which itself (k = 0) is not among
   them. Each is N |c_k| A_l (c_k the window's Fourier coefficient, A_l one planet's ring-mesh
   line at l f_m): c_1 = 0.212 and c_2 = 0.125, so the first pair of each family (|k| <= 2)
   holds nearly all of it (c_4 = 0, c_5 = 0.006). Checked for l = 1 and 2: the first pair
   within :data:`SIDEBAND_TOLERANCE` of N |c_k| A_l, and every line of |k| <= N outside the
   family (l f_m among them) below :data:`SIDEBAND_SUPPRESSION` times the pair's smaller line.
   What stands at those positions is not the meshes': the planets' Hertz bearings modulate
   their mesh forces at their ball pass over the pin (Z f_cage = 89.07 Hz with the planet as
   the turning outer ring; its 7th harmonic, 623.5 Hz, stands beside f_m in a planet's
   ring-mesh force, 0.13 N against f_m's 0.82 N, in the carrier frame), and these lines,
   shifted by k f_c in the sensor, fall within a bin of the grid: the largest, at k = -1, is
   0.046 N, 1/5.6 of the pair's smaller line; with linear spring
   planet bearings (3e8 N/m) every excluded line within +-N f_c drops below 0.0065 N (at f_m:
   0.0048 N against a pair of 0.42 and 0.71 N, 1/87). The bound 1/3 is twice the planet
   bearings' level. The first pair agrees with N |c_k| A_l to 1 % (measured); 10 % is about what a
   planet-bearing line of the excluded lines' size would shift the weaker line by if it fell
   on its bin.
4. **Torque balance.** The mean sun-planet and ring-planet mesh force of every planet equals
   T_sun / (N r_b,sun) within :data:`FORCE_TOLERANCE` (T_sun = T_load f_c / f_s = 120 x 28 /
   120 = 28 N m, r_b,sun = m z_s cos(alpha) / 2 = 32.89 mm: 283.8 N; a planet's moment balance
   makes its two forces equal): the mean over whole mesh periods of a steady vibration is its
   static value but for the mean of the nonlinear parts, small at this load.
5. **Planet counts.** The same teeth assemble with 3, 4 and 5 equally spaced planets
   ((28 + 92) / N an integer; five do not overlap): each runs, and its mean mesh forces are
   T_sun / (N r_b,sun) (283.8, 212.8, 170.3 N) within :data:`FORCE_TOLERANCE`; its phasing is
   expectation 2's. (The project's sweep machinery runs the same axis,
   ``planetary.stage.planets = [3, 4, 5]``: ``tests/unit/test_planetary_sweep.py``.)

The spectra analyse whole carrier periods after :data:`TRANSIENT` (:data:`PERIODS` of them, one
for the planet-count runs), Hann-windowed: every line l f_m + k f_c then sits on a bin, whose
Hann amplitude is exact (no scalloping), and lines of neighbouring k lie n bins apart, beyond a
bin-centred line's main lobe (+-1 bin) for n >= 2. (In one period, n = 1, a line at l f_m +- f_c
would add half of itself to the l f_m bin: the planet-count runs' harmonics of the sun's loads
may hold that, which the ratios of expectation 2 include.)
"""

from __future__ import annotations

import math

import matplotlib.pyplot as plt
import numpy as np

from exudyn_gearbox.report.cases._common import checks_sentence, fmt, run_failed, save, verdict
from exudyn_gearbox.report.protocol import CaseResult, Figure, Table, Task

ID = "planetary"
TITLE = "Planetary stage: Lin & Parker's modes, mesh phasing, planet-pass sidebands, torque balance"
PAPER = False
CLAIM = ("issue 26: a planetary stage with the paper's mesh and bearing physics reproduces Lin & Parker's modes, "
         "Parker's mesh-phasing rule, the planet-pass sidebands of a fixed sensor and the torque balance")
SET = "planetary"
LP_SET = "lin_parker_1999"
LP_ROTATIONAL = (1475.7, 1930.3, 2658.3, 7462.8, 11775.3)
"""[Hz] Lin & Parker (1999), Table 1, three planets: the rotational modes (once each)."""
LP_TRANSLATIONAL = (743.2, 1102.4, 1896.0, 2276.4, 6986.3, 9647.9)
"""[Hz] the same table's translational modes (each twice)."""
MODE_TOLERANCE = 1e-3
"""The issue's 0.1 %: the paper prints 0.1 Hz and the set's inertias have 5 digits (about 5e-5)."""
HARMONICS = tuple(range(1, 7))
SUPPRESSION = 0.1
"""A harmonic the rule forbids is below 1/10 of the smallest it allows (module docstring, 2)."""
SIDEBAND_TOLERANCE = 0.10
SIDEBAND_SUPPRESSION = 1.0 / 3.0
"""The lines outside the family within +-N f_c stay below a third of the first pair's smaller
line: they are the planet bearings' lines (module docstring, 3), measured at 1/7 of it."""
FORCE_TOLERANCE = 0.01
"""The issue's 1 %."""
PLANETS = (3, 4, 5)
TRANSIENT = 0.1
"""[s] after the static start: the mesh forces' standard deviation is steady from 0.07 s on."""
COUNT_TRANSIENT = 0.05
"""[s] of the planet-count runs (N = 4, 5), which analyse one carrier period."""
PERIODS = {"quick": 3, "full": 6}
"""Carrier periods analysed by the main run (bins f_c / n: 2.33 and 1.17 Hz)."""
SAMPLE_RATE = 1.0e6
"""[Hz] of the stored mesh forces: every step of the set's 1e-6 s. The forces jump where tooth
pairs come and go, so their spectra fall off slowly (as 1 / f); kept at every tenth step their
aliases raised the suppressed harmonics of the sun's net torque about fourfold (0.02-0.025
against 0.005-0.007 N for N = 3)."""
F_MAX = 4200.0
"""[Hz] of the loads' spectra kept (6 f_m = 3864 Hz)."""
K_BAND = 9
"""The sensor's spectrum is kept within +-K_BAND f_c of l f_m (the figure)."""


def stage_numbers(planets: int | None = None) -> dict:
    """The ``planetary`` set's numbers the checks use, from its parameters (with ``planets``
    planets): teeth, carrier and sun speeds [Hz] (Willis, ring held), f_m [Hz], r_b,sun [m],
    T_sun = T_load f_c / f_s [N m], the expected mean mesh force T_sun / (N r_b,sun) [N], the
    sensor's half-width [rad]."""
    from exudyn_gearbox.parameters import load_run

    train = load_run(SET).params
    stage = train.planetary[0]
    gears = {g.name: g for g in train.gears}
    z_s, z_r = gears[stage.sun].teeth, gears[stage.ring].teeth
    n = planets or stage.planets
    f_s = train.operating.input_speed
    f_c = f_s * z_s / (z_s + z_r)
    sun = gears[stage.sun]
    r_b = sun.module * z_s * math.cos(sun.pressure_angle) / 2.0
    t_sun = train.operating.load_torque * f_c / f_s
    return {"z_s": z_s, "z_r": z_r, "z_p": stage.planet.teeth, "planets": n, "f_s": f_s, "f_c": f_c,
            "f_m": z_r * f_c, "r_b_sun": r_b, "t_sun": t_sun, "mean_force": t_sun / (n * r_b),
            "half_width": stage.sensor_half_width}


def _spectrum(time: np.ndarray, x: np.ndarray):
    """Hann amplitude spectrum of ``x`` (the samples of whole carrier periods)."""
    from exudyn_gearbox.results import SimulationResult
    from exudyn_gearbox.signal import amplitude_spectrum

    return amplitude_spectrum(SimulationResult(time, {"x": x}), "x", t_start=float(time[0]))


def grid_line(spec, f: float) -> float:
    """The amplitude of ``spec`` at the bin nearest ``f`` [Hz]: a line of the grid l f_m + k f_c
    of a window of whole carrier periods sits on a bin, where the Hann amplitude is exact."""
    return float(spec.amplitude[int(round(f / spec.resolution))])


def run_stage(planets: int, periods: int, transient: float, sensor: bool) -> dict:
    """One run of the ``planetary`` set with ``planets`` planets (numpy backend) for
    ``transient`` + ``periods`` carrier periods, reduced to the window of whole periods after the
    transient: the sun's net mesh torque / r_b,sun and force spectra up to :data:`F_MAX` and
    their lines at l f_m, each planet's mean mesh forces [N]; with ``sensor``, the ring-mesh
    lines A_l at l f_m (mean over the planets) and the sensor's spectrum near f_m and 2 f_m."""
    from exudyn_gearbox.analysis.planetary_loads import member_mesh_loads
    from exudyn_gearbox.outputs import OutputSpec
    from exudyn_gearbox.parameters import load_run
    from exudyn_gearbox.simulation import simulate, system_for, with_overrides

    num = stage_numbers(planets)
    i0, count = round(transient * SAMPLE_RATE), round(periods / num["f_c"] * SAMPLE_RATE)
    t_end = (i0 + count) / SAMPLE_RATE  # a whole number of samples (and of steps)
    base = load_run(SET)
    overrides = {"solver.t_end": t_end}
    if planets != base.params.planetary[0].planets:
        overrides["planetary.stage.planets"] = planets
    setup = with_overrides(base, overrides)
    forces = [f"mesh_force_stage_{m}{n}" for m in ("sun", "ring") for n in range(1, planets + 1)]
    result = simulate(setup, backend="numpy", outputs=OutputSpec(tuple(forces + ["sensor_stage"] * sensor),
                                                                 SAMPLE_RATE))
    system = system_for(setup.params, t_end)
    window = slice(i0, i0 + count)  # whole carrier periods (to half a sample)
    time = result.time[window]
    loads = member_mesh_loads(system, result, "sun")
    out = {"planets": planets, "t_window": [float(time[0]), float(time[-1])], "lines": {}, "spectra": {},
           "mean_forces": {name: float(np.mean(result[name][window])) for name in forces}}
    for name, x in (("torque", loads["torque"] / num["r_b_sun"]), ("force_x", loads["force_x"]),
                    ("force_y", loads["force_y"])):
        spec = _spectrum(time, x[window])
        out["lines"][name] = [grid_line(spec, lh * num["f_m"]) for lh in HARMONICS]
        keep = spec.frequency <= F_MAX
        out["spectra"][name] = (spec.frequency[keep].copy(), spec.amplitude[keep].copy())
    if sensor:
        rings = [_spectrum(time, result[f"mesh_force_stage_ring{n}"][window]) for n in range(1, planets + 1)]
        out["ring_lines"] = {lh: float(np.mean([grid_line(s, lh * num["f_m"]) for s in rings])) for lh in (1, 2)}
        spec = _spectrum(time, result["sensor_stage"][window])
        out["sensor"] = {}
        for lh in (1, 2):
            f0 = lh * num["f_m"]
            near = np.abs(spec.frequency - f0) <= (K_BAND + 0.5) * num["f_c"]
            out["sensor"][lh] = {"lines": {k: grid_line(spec, f0 + k * num["f_c"]) for k in range(-K_BAND, K_BAND + 1)},
                                 "frequency": spec.frequency[near].copy(), "amplitude": spec.amplitude[near].copy()}
        out["sensor_resolution_hz"] = float(spec.resolution)
    return out


def run_modes() -> dict:
    """(frequency [Hz], description) of ``lin_parker_1999``'s modes at standstill on both backends."""
    from exudyn_gearbox.modal import modes, standstill_system
    from exudyn_gearbox.parameters import load_run

    system = standstill_system(load_run(LP_SET).params)
    return {b: [(m.frequency_hz, m.description) for m in modes(system, b).modes] for b in ("numpy", "exudyn")}


def _periods(ctx) -> int:
    return PERIODS["quick" if ctx.settings.quick else "full"]


def run(ctx) -> list[Task]:
    n = _periods(ctx)
    main = Task(("planetary", "run", n), run_stage, (PLANETS[0], n, TRANSIENT, True), 4.0 + 4.0 * n)
    counts = [Task(("planetary", "planets", p), run_stage, (p, 1, COUNT_TRANSIENT, False), 6.0) for p in PLANETS[1:]]
    return [main, *counts, Task(("planetary", "modes"), run_modes, (), 2.0)]


def _keys(ctx) -> list[tuple]:
    return [("planetary", "run", _periods(ctx)), *[("planetary", "planets", p) for p in PLANETS[1:]],
            ("planetary", "modes")]


def check_modes(modal: dict) -> tuple[list, float, bool]:
    """Table rows, the worst relative difference and the verdict of expectation 1: each of Lin &
    Parker's frequencies found on both backends as often as they list it, of their class."""
    rows, worst, ok = [], 0.0, True
    for cls, freqs, count in (("rotational", LP_ROTATIONAL, 1), ("translational", LP_TRANSLATIONAL, 2)):
        for f in freqs:
            row = [fmt(f, 6), f"{cls} (x{count})"]
            for backend in ("numpy", "exudyn"):
                near = [(g, d) for g, d in modal[backend] if abs(g / f - 1.0) <= MODE_TOLERANCE]
                ok &= len(near) == count and all(d.startswith(f"{cls}:") for _, d in near)
                rel = max((abs(g / f - 1.0) for g, _ in near), default=float("inf"))
                worst = max(worst, rel)
                row += [" / ".join(f"{g:.2f}" for g, _ in near) or "none", f"{rel:.1e}"]
            rows.append(tuple(row))
    return rows, worst, ok


def check_phasing(run_: dict, z_s: int) -> dict:
    """Expectation 2 on one run: the smallest harmonic the rule allows against the largest it
    forbids, both loads in newtons."""
    from exudyn_gearbox.analysis.planetary_loads import phasing_rule

    n = run_["planets"]
    present, absent = [], []
    for load, lines in run_["lines"].items():
        for lh, amp in zip(HARMONICS, lines):
            allowed = phasing_rule(z_s, n, lh)["torque" if load == "torque" else "force"]
            (present if allowed else absent).append(amp)
    low, high = min(present), max(absent)
    return {"planets": n, "smallest_present_n": low, "largest_suppressed_n": high, "ratio": low / high,
            "ok": bool(high <= SUPPRESSION * low)}


def check_sidebands(run_: dict, num: dict) -> dict:
    """Expectation 3 for l = 1, 2: the family's first pair against N |c_k| A_l, the other lines
    within +-N f_c against the pair's smaller line."""
    from exudyn_gearbox.analysis.planet_pass import expected_sideband, in_sideband_family

    n, z_r, out = num["planets"], num["z_r"], {}
    for lh in (1, 2):
        lines = run_["sensor"][lh]["lines"]
        family = sorted((k for k in lines if in_sideband_family(z_r, n, lh, k)), key=lambda k: (abs(k), k))
        pair = family[:2]
        a_l = run_["ring_lines"][lh]
        predicted = {k: expected_sideband(z_r, n, lh, k, num["half_width"], a_l) for k in family}
        rel = {k: lines[k] / predicted[k] - 1.0 for k in pair}
        others = {k: lines[k] for k in lines if abs(k) <= n and k not in family}
        worst_other = max(others, key=others.get)
        top2 = sorted((k for k in lines if abs(k) <= n), key=lambda k: -lines[k])[:2]
        out[lh] = {"k0": (-lh * z_r) % n, "family": family, "pair": pair, "mesh_line_n": a_l,
                   "measured": {k: lines[k] for k in family}, "predicted": predicted, "pair_relative": rel,
                   "largest_other_k": worst_other, "largest_other_n": others[worst_other],
                   "carrier_line_n": lines[0], "suppression": others[worst_other] / min(lines[k] for k in pair),
                   "two_largest_k": top2, "spacing_hz": abs(top2[0] - top2[1]) * num["f_c"],
                   "ok": bool(all(abs(r) <= SIDEBAND_TOLERANCE for r in rel.values())
                              and others[worst_other] <= SIDEBAND_SUPPRESSION * min(lines[k] for k in pair))}
    return out


def check_forces(run_: dict, expected: float) -> dict:
    """Expectations 4 and 5 on one run: every planet's mean sun- and ring-mesh force against the
    torque balance."""
    rel = {name: f / expected - 1.0 for name, f in run_["mean_forces"].items()}
    worst = max(rel, key=lambda k: abs(rel[k]))
    return {"planets": run_["planets"], "torque_balance_n": expected, "mean_forces_n": run_["mean_forces"],
            "worst": worst, "worst_relative": rel[worst], "ok": bool(abs(rel[worst]) <= FORCE_TOLERANCE)}


def evaluate(ctx, outputs) -> CaseResult:
    keys = _keys(ctx)
    failed = run_failed(outputs, keys)
    if failed:
        return CaseResult.not_available(ID, TITLE, failed)
    main, modal = outputs[keys[0]], outputs[keys[-1]]
    runs = [main, *(outputs[k] for k in keys[1:-1])]
    num = stage_numbers()
    mode_rows, mode_worst, modes_ok = check_modes(modal)
    phasing = [check_phasing(r, num["z_s"]) for r in runs]
    sidebands = check_sidebands(main, num)
    forces = [check_forces(r, stage_numbers(r["planets"])["mean_force"]) for r in runs]
    checks = {
        f"Lin & Parker's Table 1 frequencies within {MODE_TOLERANCE:.1%} on numpy and Exudyn, as often as listed "
        "and of their class": modes_ok,
        f"mesh phasing (Parker 2000): every harmonic l = 1-6 of the sun's net torque and force present or "
        f"suppressed as the rule says (suppressed below {SUPPRESSION:g} x the smallest present), N = 3, 4, 5":
            all(p["ok"] for p in phasing),
        f"planet-pass sidebands at f_m + (k0 + j N) f_c, first pair within {SIDEBAND_TOLERANCE:.0%} of N |c_k| A_l, "
        f"the other lines within +-N f_c (f_m itself among them) below {SIDEBAND_SUPPRESSION:.2g} x the pair; "
        "the same at 2 f_m": all(s["ok"] for s in sidebands.values()),
        f"torque balance: every planet's mean sun- and ring-mesh force T_sun / (N r_b,sun) within "
        f"{FORCE_TOLERANCE:.0%} (N = 3)": forces[0]["ok"],
        f"3, 4 and 5 planets run, mean mesh forces within {FORCE_TOLERANCE:.0%} of T_sun / (N r_b,sun)":
            all(f["ok"] for f in forces),
    }
    s1, s2 = sidebands[1], sidebands[2]
    summary = (f"Lin & Parker's frequencies within {mode_worst:.1e}; phasing: smallest allowed / largest forbidden "
               + ", ".join(f"N = {p['planets']}: {p['ratio']:.3g}" for p in phasing)
               + "; sensor: " + " and ".join(f"f_m {k:+d} f_c {fmt(s1['measured'][k], 3)} N" for k in s1["pair"])
               + f" (spacing {s1['spacing_hz']:.4g} Hz), f_m itself "
               f"{fmt(s1['carrier_line_n'], 2)} N; mean mesh forces within "
               + ", ".join(f"{f['worst_relative'] * 100:+.2g} %" for f in forces) + " of the torque balance")
    def listed(sb):
        return ", ".join(f"k = {k:+d}: {sb['measured'][k]:.3g} / {sb['predicted'][k]:.3g}"
                         for k in sb["family"] if abs(k) <= 8)

    findings = [
        f"Set {SET}: z_s / z_p / z_r = {num['z_s']} / {num['z_p']} / {num['z_r']}, sun {num['f_s']:g} Hz, carrier "
        f"{num['f_c']:g} Hz, f_m = {num['f_m']:g} Hz, f_pp = {num['planets'] * num['f_c']:g} Hz; T_sun = "
        f"{num['t_sun']:.4g} N m, r_b,sun = {num['r_b_sun'] * 1e3:.4g} mm.",
        f"Runs: numpy backend at the set's step; N = 3 analysed {main['t_window'][0]:.3g}-{main['t_window'][1]:.4g} s "
        f"({_periods(ctx)} carrier periods, Hann, bins {main['sensor_resolution_hz']:.3g} Hz), N = 4 and 5 one "
        f"period after {COUNT_TRANSIENT:g} s; the sun's net mesh loads in the carrier frame "
        "(analysis/planetary_loads.py).",
        f"Sensor lines (l f_m + k f_c, measured / N |c_k| A_l): l = 1 (A_1 = {s1['mesh_line_n']:.4g} N) "
        + listed(s1)
        + f"; l = 2 (A_2 = {s2['mesh_line_n']:.4g} N) "
        + listed(s2)
        + f". Largest line outside the family within +-N f_c: l = 1 at k = {s1['largest_other_k']:+d}, "
        f"{s1['largest_other_n']:.3g} N; l = 2 at k = {s2['largest_other_k']:+d}, {s2['largest_other_n']:.3g} N "
        "(the planet bearings' ball-pass lines, module docstring).",
        checks_sentence(checks),
    ]
    phasing_rows = []
    from exudyn_gearbox.analysis.planetary_loads import phasing_rule

    for r in runs:
        for i, lh in enumerate(HARMONICS):
            rule = phasing_rule(num["z_s"], r["planets"], lh)
            phasing_rows.append((str(r["planets"]), str(lh), "yes" if rule["torque"] else "no",
                                 fmt(r["lines"]["torque"][i], 3), "yes" if rule["force"] else "no",
                                 fmt(r["lines"]["force_x"][i], 3), fmt(r["lines"]["force_y"][i], 3)))
    side_rows = [(f"{lh} f_m" if lh > 1 else "f_m", f"{k:+d}", fmt(lh * num["f_m"] + k * num["f_c"], 6),
                  "yes" if k in sidebands[lh]["family"] else "no", fmt(main["sensor"][lh]["lines"][k], 3),
                  fmt(sidebands[lh]["predicted"].get(k, 0.0), 3))
                 for lh in (1, 2) for k in range(-num["planets"] - 2, num["planets"] + 3)]
    force_rows = [(str(f["planets"]), fmt(f["torque_balance_n"], 6),
                   fmt(min(f["mean_forces_n"].values()), 6), fmt(max(f["mean_forces_n"].values()), 6),
                   f"{f['worst_relative']:+.2e}") for f in forces]
    tables = [
        Table(f"Lin & Parker (1999) Table 1 against {LP_SET} at standstill [Hz]",
              ("Lin & Parker", "class", "numpy", "rel.", "Exudyn", "rel."), mode_rows, (1, 2, 4)),
        Table("The sun's net mesh loads at l f_m [N] (torque as T / r_b,sun; force in the carrier frame) and Parker's "
              "rule", ("N", "l", "torque by rule", "torque", "force by rule", "force x", "force y"), phasing_rows,
              (0, 2, 4)),
        Table("Sensor lines at l f_m + k f_c [N]: measured and N |c_k| A_l",
              ("harmonic", "k", "frequency [Hz]", "in the family", "measured", "expected"), side_rows, (0, 1, 3)),
        Table("Mean mesh forces [N] against the torque balance T_sun / (N r_b,sun)",
              ("N", "torque balance", "smallest", "largest", "worst relative"), force_rows),
    ]
    metrics = {"modes": {"worst_relative": mode_worst, "numpy_hz": [g for g, _ in modal["numpy"]],
                         "exudyn_hz": [g for g, _ in modal["exudyn"]]},
               "phasing": phasing, "sidebands": {str(k): v for k, v in sidebands.items()},
               "mean_forces": forces, "numbers": num, "checks": checks}
    return CaseResult(ID, TITLE, CLAIM, verdict(list(checks.values())), summary, findings, tables,
                      metrics=_jsonable(metrics), data={"num": num, "sidebands": sidebands})


def _jsonable(x):
    """``x`` with integer dict keys as strings (JSON)."""
    if isinstance(x, dict):
        return {str(k): _jsonable(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_jsonable(v) for v in x]
    if isinstance(x, (np.floating, np.integer, np.bool_)):
        return x.item()
    return x


def render(ctx, outputs, result) -> list[Figure]:
    from exudyn_gearbox.analysis.planetary_loads import phasing_rule

    if result.verdict == "not available":
        return []
    keys = _keys(ctx)
    runs = [outputs[k] for k in keys[:-1]]
    num, sidebands = result.data["num"], result.data["sidebands"]
    fig, axes = plt.subplots(len(runs), 2, figsize=(12, 2.9 * len(runs)), sharex=True)
    for row, r in zip(axes, runs):
        for ax, loads, rule_key, title in ((row[0], ("torque",), "torque", "net mesh torque / r_b,sun"),
                                           (row[1], ("force_x", "force_y"), "force", "net mesh force")):
            for load, color in zip(loads, ("C0", "C1")):
                f, a = r["spectra"][load]
                ax.semilogy(f[1:], a[1:], lw=0.6, color=color, alpha=0.9 if color == "C0" else 0.6,
                            label=load.replace("_", " ") if len(loads) > 1 else None)
            amps = np.max([r["lines"][load] for load in loads], axis=0)
            for lh, amp in zip(HARMONICS, amps):
                allowed = phasing_rule(num["z_s"], r["planets"], lh)[rule_key]
                ax.plot(lh * num["f_m"], amp, "o" if allowed else "x", ms=8, mfc="none", mew=1.6,
                        color="C2" if allowed else "C3")
                ax.annotate(f"{lh}", (lh * num["f_m"], amp), textcoords="offset points", xytext=(5, 4), fontsize=8)
            ax.plot([], [], "o", mfc="none", color="C2", label="l f_m: present by the rule")
            ax.plot([], [], "x", color="C3", label="l f_m: absent by the rule")
            ax.set_title(f"N = {r['planets']}: sun's {title} (z_s / N = {num['z_s']}/{r['planets']})", fontsize=9)
            ax.set_ylabel("amplitude [N]")
            ax.set_ylim(bottom=1e-4)
            ax.grid(alpha=0.3)
        row[1].legend(fontsize=7, loc="lower right", ncol=2)
    for ax in axes[-1]:
        ax.set_xlabel("frequency [Hz] (carrier frame)")
        ax.set_xlim(0.0, F_MAX)
    fig.suptitle(f"Mesh phasing on the sun (Parker 2000): harmonics l = 1-6 of f_m = {num['f_m']:g} Hz", fontsize=10)
    fig.tight_layout()
    phasing = save(fig, ctx.out_dir, "planetary_phasing.png")

    main = outputs[keys[0]]
    fig, axes = plt.subplots(1, 2, figsize=(12, 4.4))
    for ax, lh in zip(axes, (1, 2)):
        s, sb = main["sensor"][lh], sidebands[lh]
        f0 = lh * num["f_m"]
        ax.semilogy(s["frequency"], s["amplitude"], lw=0.8, color="C0", label="sensor_stage")
        for k in range(-K_BAND, K_BAND + 1):
            ax.axvline(f0 + k * num["f_c"], color="C2" if k in sb["family"] else "0.8", lw=0.8,
                       ls="-" if k in sb["family"] else ":")
        fam = [k for k in sb["family"] if sb["predicted"][k] > 0]
        ax.plot([f0 + k * num["f_c"] for k in fam], [sb["predicted"][k] for k in fam], "v", color="C3", ms=7,
                label="N |c_k| A_l (expected)")
        ax.axvline(f0, color="k", ls="--", lw=0.9, label=f"{lh} f_m" if lh > 1 else "f_m")
        for k in sb["pair"]:
            ax.annotate(f"k = {k:+d}", (f0 + k * num["f_c"], sb["measured"][k]), textcoords="offset points",
                        xytext=(6, 2), fontsize=8)
        ax.plot([], [], color="C2", lw=0.8,
                label=f"family k = {sb['k0']} + {num['planets']} j (spacing f_pp = {num['planets'] * num['f_c']:g} Hz)")
        ax.plot([], [], color="0.8", lw=0.8, ls=":", label="other k f_c")
        ax.set_ylim(bottom=1e-4, top=3.0 * max(s["amplitude"].max(), max(sb["predicted"].values())))
        ax.set_xlabel("frequency [Hz] (fixed frame)")
        name = f"{lh} f_m" if lh > 1 else "f_m"
        ax.set_title(f"near {name} = {f0:g} Hz: lines at {name} + k f_c, f_c = {num['f_c']:g} Hz", fontsize=9)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7, loc="lower left")
    axes[0].set_ylabel("amplitude [N]")
    fig.suptitle(f"Fixed sensor on the ring (McFadden & Smith 1985): planet-pass sidebands, N = {num['planets']}, "
                 f"bins {main['sensor_resolution_hz']:.3g} Hz", fontsize=10)
    fig.tight_layout()
    side = save(fig, ctx.out_dir, "planetary_sidebands.png")
    return [Figure(phasing, "Spectra of the sun's net mesh torque (as T / r_b,sun) and force in the carrier frame "
                            "with 3, 4 and 5 planets; the harmonics of f_m marked as Parker's rule has them: circles "
                            "present, crosses absent."),
            Figure(side, "Spectrum of the fixed ring sensor near f_m and 2 f_m: the lines of the family f_m + (k0 + "
                         "3 j) f_c (green) carry the signal, with the amplitudes N |c_k| A_l expected from the "
                         "window (triangles); f_m itself and the other k f_c (dotted) do not.")]
