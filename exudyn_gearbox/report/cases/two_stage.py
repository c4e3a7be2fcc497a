"""Generic case (issue 24): the shipped two-stage gearbox, a gear train from a parameter file.

The ``two_stage`` set (``exudyn_gearbox/parameters/sets/two_stage.toml``; shafts input, middle
and output, meshes stage1 g1 -> g2 and stage2 g3 -> g4, two 6304 bearings per shaft) is the
fixed reference, whatever set the report runs on, as the ROSS benchmark of the shafts case is.

Expected before running:

1. **Both mesh frequencies.** On the resonators of a bearing of each shaft (``a_r1`` input,
   ``a_r3`` middle, ``a_r5`` output) the lines at f_m(stage1) = 690 Hz and f_m(stage2) =
   195.9 Hz stand at least :data:`LINE_FACTOR` times above the median amplitude within
   +-:data:`FLOOR_BAND_HZ` of them: each mesh's stiffness varies at its own f_m and both
   reach every bearing through the shafts.
2. **Sidebands at the middle shaft's speed come from what turns with it.** The set has no
   error that turns with a shaft (its transmission error is periodic in the mesh cycle). With
   ISO 1328 grade-6 errors on stage 2 (runout and pitch errors of g3, on the middle shaft, and
   of g4), the first sidebands f_m(stage2) +- f_r(middle) (sum of both) are at least
   :data:`SIDEBAND_GAIN` times those of the set without errors, on each of the three signals.
3. **Torque balance.** The mean tooth force of each mesh after the transient equals the torque
   balance (:func:`~exudyn_gearbox.parameters.train_kinematics.mean_mesh_forces`; stage 2:
   T_load / r_b(g4), stage 1: T_load r_b(g3) / (r_b(g4) r_b(g2))) to :data:`FORCE_TOLERANCE`.
4. **Modes on both backends.** The natural frequencies below :data:`MODES_BELOW_HZ` of the
   model linearised at its static equilibrium agree between the numpy and the Exudyn backend
   to :data:`MODE_TOLERANCE`.
"""

from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np

from exudyn_gearbox.report.cases._common import checks_sentence, fmt, run_failed, save, truncate, verdict
from exudyn_gearbox.report.protocol import CaseResult, Figure, Table, Task

ID = "two_stage"
TITLE = "Two-stage gearbox: both meshes, sidebands at the middle shaft, torque balance, modes"
PAPER = False
CLAIM = ("issue 24: a gear train from a parameter file runs on both backends; its spectra show both meshes, "
         "its mean tooth forces follow the torque balance")
SET = "two_stage"
SIGNALS = ("a_r1", "a_r3", "a_r5")
"""A resonator on a bearing of each shaft: input (1), middle (3), output (5)."""
ERRORS = {"meshes.stage2.errors.iso1328_grade": 6}
LINE_FACTOR = 100.0
"""A mesh line counts as standing out at 100 times the local median: the lines of the set are
10^3 to 10^4 times it, leakage of a Hann window is below 1e-4 of a line four bins away."""
FLOOR_BAND_HZ = 20.0
SIDEBAND_GAIN = 2.0
"""Errors that turn with the middle shaft at least double its sidebands of f_m(stage2)."""
FORCE_TOLERANCE = 0.01
"""1 %: the issue's bound; the mean of a vibrating force over 1 s after the transient differs
from its static value by the mean of the nonlinear part, small at this load."""
MODES_BELOW_HZ = 3000.0
MODE_TOLERANCE = 1e-4
"""Exudyn linearises by finite differences: its matrices differ from the numpy backend's
analytic ones by about 1e-6 relative (``compare``), which moves eigenfrequencies by as much;
1e-4 leaves two decades."""
T_END = 2.0
"""[s]: 1.5 s after the transient, bins of 0.67 Hz. The lines near f_m(stage2) lie 2.42 Hz
(f_r(output)) and 8.52 Hz (f_r(middle)) apart; a Hann line is 4 bins wide, so the bins must be
well below 2.42 / 2 Hz. A first version of this case analysed 1 s (bins of 1 Hz): there the
f_r(output) lines leaked into the f_r(middle) sidebands of a_r5 (sideband gain 1.87 against
4.1 at 0.67 Hz bins)."""
TRANSIENT = 0.5
F_MAX = 2500.0


def _frequencies():
    """(mesh name -> f_m, shaft name -> |speed|) [Hz] from the registry, and the torque balance's
    mean tooth force per mesh [N]."""
    from exudyn_gearbox.frequencies import named_frequencies
    from exudyn_gearbox.parameters import load_run
    from exudyn_gearbox.parameters.train_kinematics import mean_mesh_forces

    train = load_run(SET).params
    registry = named_frequencies(train)
    f_m = {e.part: e.hz for e in registry.select("mesh", paper=False)}
    f_r = {e.part: e.hz for e in registry.select("shaft", paper=False)}
    return f_m, f_r, mean_mesh_forces(train)


def run_two_stage(overrides: dict, t_end: float) -> dict:
    """One run of the set (numpy backend), reduced: spectra of :data:`SIGNALS` up to
    :data:`F_MAX` and the mean tooth forces after :data:`TRANSIENT`."""
    from exudyn_gearbox.parameters import load_run
    from exudyn_gearbox.signal import amplitude_spectrum
    from exudyn_gearbox.simulation import simulate, with_overrides

    result = simulate(with_overrides(load_run(SET), overrides, t_end=t_end), backend="numpy")
    after = result.time >= TRANSIENT
    spectra = {name: truncate(amplitude_spectrum(result, name, t_start=TRANSIENT), F_MAX) for name in SIGNALS}
    forces = {m: float(np.mean(result[f"mesh_force_{m}"][after])) for m in ("stage1", "stage2")}
    return {"spectra": spectra, "mean_forces": forces}


def run_modes() -> dict:
    """Natural frequencies [Hz] of the set on both backends."""
    from exudyn_gearbox.modal import modes
    from exudyn_gearbox.model.system import build_system
    from exudyn_gearbox.parameters import load_run

    system = build_system(load_run(SET).params)
    return {backend: [m.frequency_hz for m in modes(system, backend).modes] for backend in ("numpy", "exudyn")}


def run(ctx) -> list[Task]:
    return [Task(("two_stage", "healthy"), run_two_stage, ({}, T_END), 4.0),
            Task(("two_stage", "errors"), run_two_stage, (ERRORS, T_END), 4.0),
            Task(("two_stage", "modes"), run_modes, (), 6.0)]


def _line(spec, f: float) -> float:
    from exudyn_gearbox.analysis.lines import line_amplitude

    return float(line_amplitude(spec, f)["amplitude"])


def _floor(spec, f: float) -> float:
    """Median amplitude within +-FLOOR_BAND_HZ of f, the bins of the line itself left out."""
    near = (np.abs(spec.frequency - f) < FLOOR_BAND_HZ) & (np.abs(spec.frequency - f) > 3 * spec.resolution)
    return float(np.median(spec.amplitude[near]))


def evaluate(ctx, outputs) -> CaseResult:
    keys = [("two_stage", "healthy"), ("two_stage", "errors"), ("two_stage", "modes")]
    failed = run_failed(outputs, keys)
    if failed:
        return CaseResult.not_available(ID, TITLE, failed)
    healthy, errors, modal = (outputs[k] for k in keys)
    f_m, f_r, forces_expected = _frequencies()
    line_rows, line_ok, metrics_lines = [], [], {}
    for name in SIGNALS:
        spec = healthy["spectra"][name]
        row = [name]
        for mesh in ("stage1", "stage2"):
            amp, floor = _line(spec, f_m[mesh]), _floor(spec, f_m[mesh])
            line_ok.append(amp >= LINE_FACTOR * floor)
            metrics_lines[f"{name} f_m({mesh})"] = {"amplitude": amp, "floor": floor}
            row += [fmt(amp, 4), fmt(amp / floor, 3)]
        line_rows.append(tuple(row))
    side_rows, side_ok, metrics_side = [], [], {}
    f2, fmid = f_m["stage2"], f_r["middle"]
    for name in SIGNALS:
        pair = [sum(_line(run_["spectra"][name], f2 + s * fmid) for s in (-1, 1)) for run_ in (healthy, errors)]
        gain = pair[1] / pair[0] if pair[0] > 0 else float("inf")
        side_ok.append(gain >= SIDEBAND_GAIN)
        metrics_side[name] = {"without_errors": pair[0], "with_errors": pair[1], "gain": gain}
        side_rows.append((name, fmt(pair[0], 3), fmt(pair[1], 3), fmt(gain, 3)))
    force_rows, force_ok, metrics_forces = [], [], {}
    for mesh in ("stage1", "stage2"):
        got, want = healthy["mean_forces"][mesh], forces_expected[mesh]
        rel = got / want - 1.0
        force_ok.append(abs(rel) <= FORCE_TOLERANCE)
        metrics_forces[mesh] = {"simulated_n": got, "torque_balance_n": want, "relative_difference": rel}
        force_rows.append((mesh, fmt(got, 6), fmt(want, 6), f"{rel:+.2e}"))
    fn = [f for f in modal["numpy"] if f < MODES_BELOW_HZ]
    fe = [f for f in modal["exudyn"] if f < MODES_BELOW_HZ]
    n = min(len(fn), len(fe))
    worst = max((abs(a / b - 1.0) for a, b in zip(fn[:n], fe[:n])), default=float("inf"))
    modes_ok = len(fn) == len(fe) and n > 0 and worst <= MODE_TOLERANCE
    mode_rows = [(str(k + 1), fmt(a, 6), fmt(b, 6), f"{a / b - 1.0:+.1e}") for k, (a, b) in enumerate(zip(fn, fe))]
    checks = {
        f"both mesh lines at least {LINE_FACTOR:g} x the local floor on {', '.join(SIGNALS)}": all(line_ok),
        f"ISO 6 errors on stage 2 raise the f_m(stage2) +- f_r(middle) sidebands at least {SIDEBAND_GAIN:g} x":
            all(side_ok),
        f"mean tooth forces within {FORCE_TOLERANCE:.0%} of the torque balance": all(force_ok),
        f"modes below {MODES_BELOW_HZ:g} Hz agree between numpy and Exudyn to {MODE_TOLERANCE:g}": modes_ok,
    }
    summary = (f"f_m {f_m['stage1']:.5g} Hz and {f_m['stage2']:.5g} Hz on every signal; sideband gain with errors "
               + ", ".join(f"{k} {fmt(v['gain'], 3)}" for k, v in metrics_side.items())
               + f"; tooth forces {fmt(metrics_forces['stage1']['relative_difference'] * 100, 2)} % and "
               f"{fmt(metrics_forces['stage2']['relative_difference'] * 100, 2)} % off the torque balance; "
               f"{n} modes below {MODES_BELOW_HZ:g} Hz, backends within {worst:.1e}")
    findings = [
        f"Shaft speeds {', '.join(f'{k} {v:.4g} Hz' for k, v in f_r.items())}; f_m(stage1) {f_m['stage1']:.5g} Hz, "
        f"f_m(stage2) {f_m['stage2']:.5g} Hz (docs/gear_trains.md).",
        f"Runs: numpy backend, {T_END:g} s at the set's step, analysed from {TRANSIENT:g} s (Hann window); the "
        f"errors run sets {', '.join(f'{k} = {v}' for k, v in ERRORS.items())}.",
        checks_sentence(checks),
    ]
    tables = [
        Table("Mesh lines (without errors): amplitude [m/s^2] and its ratio to the median within "
              f"+-{FLOOR_BAND_HZ:g} Hz", ("signal", "f_m(stage1)", "ratio", "f_m(stage2)", "ratio"), line_rows),
        Table("First sidebands f_m(stage2) +- f_r(middle), sum of both [m/s^2]",
              ("signal", "without errors", "ISO 6 on stage 2", "gain"), side_rows),
        Table("Mean tooth force after the transient [N]", ("mesh", "simulated", "torque balance", "relative"),
              force_rows),
        Table(f"Natural frequencies below {MODES_BELOW_HZ:g} Hz [Hz]", ("mode", "numpy", "Exudyn", "relative"),
              mode_rows),
    ]
    metrics = {"lines": metrics_lines, "sidebands": metrics_side, "mean_forces": metrics_forces,
               "modes": {"numpy_hz": fn, "exudyn_hz": fe, "worst_relative": worst}, "checks": checks}
    return CaseResult(ID, TITLE, CLAIM, verdict(list(checks.values())), summary, findings, tables, metrics=metrics,
                      data={"f_m": f_m, "f_r": f_r})


def render(ctx, outputs, result) -> list[Figure]:
    if result.verdict == "not available":
        return []
    healthy, errors = outputs[("two_stage", "healthy")], outputs[("two_stage", "errors")]
    f_m, f_r = result.data["f_m"], result.data["f_r"]
    fig, axes = plt.subplots(len(SIGNALS), 1, figsize=(9, 2.6 * len(SIGNALS)), sharex=True)
    for ax, name in zip(axes, SIGNALS):
        spec = healthy["spectra"][name]
        ax.semilogy(spec.frequency, spec.amplitude, lw=0.6, color="C0")
        for mesh, color in (("stage1", "C3"), ("stage2", "C2")):
            for k in range(1, int(F_MAX // f_m[mesh]) + 1):
                ax.axvline(k * f_m[mesh], color=color, ls=":", lw=0.8,
                           label=f"k f_m({mesh}), f_m = {f_m[mesh]:.5g} Hz" if k == 1 else None)
        ax.set_ylabel(f"{name} [m/s$^2$]")
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=8, loc="upper right")
    axes[-1].set_xlabel("frequency [Hz]")
    fig.suptitle("Two-stage gearbox without errors: spectra of a bearing resonator on each shaft", fontsize=10)
    fig.tight_layout()
    spectra = save(fig, ctx.out_dir, "two_stage_spectra.png")

    f2, fmid = f_m["stage2"], f_r["middle"]
    fig, axes = plt.subplots(1, len(SIGNALS), figsize=(12, 3.6), sharey=False)
    for ax, name in zip(axes, SIGNALS):
        for run_, label, color in ((healthy, "without errors", "C0"), (errors, "ISO 6 on stage 2", "C1")):
            spec = run_["spectra"][name]
            near = np.abs(spec.frequency - f2) <= 3.5 * fmid
            ax.semilogy(spec.frequency[near], spec.amplitude[near], lw=0.9, color=color, label=label)
        for s in (-2, -1, 1, 2):
            ax.axvline(f2 + s * fmid, color="0.4", ls=":", lw=0.8,
                       label="f_m(stage2) + k f_r(middle)" if s == -2 else None)
        ax.axvline(f2, color="C2", ls="--", lw=0.8, label="f_m(stage2)")
        ax.set_title(name, fontsize=9)
        ax.set_xlabel("frequency [Hz]")
        ax.grid(alpha=0.3)
    axes[0].set_ylabel("amplitude [m/s$^2$]")
    axes[0].legend(fontsize=7, loc="lower left")
    fig.suptitle(f"Sidebands of f_m(stage2) = {f2:.5g} Hz at the middle shaft's speed ({fmid:.4g} Hz)", fontsize=10)
    fig.tight_layout()
    sidebands = save(fig, ctx.out_dir, "two_stage_sidebands.png")
    return [Figure(spectra, "Spectra of the resonators on the input (a_r1), middle (a_r3) and output (a_r5) "
                            "shafts, with the harmonics of both mesh frequencies."),
            Figure(sidebands, "The stage-2 mesh line and its sidebands at the middle shaft's speed, without errors "
                              "and with ISO 1328 grade-6 errors on stage 2.")]
