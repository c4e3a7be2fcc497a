"""Paper case, Fig. 6: Delta a, theta and k_t over one revolution, coupled against decoupled;
local peaks per revolution against the pinion's tooth number, the mean stiffness."""

from __future__ import annotations

import matplotlib.pyplot as plt

from exudyn_gearbox import analysis
from exudyn_gearbox.report import paper_values
from exudyn_gearbox.report.cases._common import candidate_frequencies, checks_sentence, fmt, save, verdict
from exudyn_gearbox.report.cases.speed_runs import speed_tasks
from exudyn_gearbox.report.protocol import CaseResult, Figure, Table

ID = "fig6"
TITLE = "Fig. 6: internal excitation over one revolution"
PAPER = True


def run(ctx):
    return [t for t in speed_tasks(ctx) if t.key[1] == ctx.base_speed]


def needs(ctx):
    return [("speed", ctx.base_speed, "full"), ("speed", ctx.base_speed, "none")]


def evaluate(ctx, outputs) -> CaseResult:
    coupled, decoupled = (outputs[k] for k in needs(ctx))
    paper = paper_values.FIG6
    claimed = paper["peaks_per_revolution"]
    f_r1 = coupled["f_r1"]
    pk = {name: coupled["peaks"][name]["per_revolution"] for name in ("delta_a", "misalignment", "mesh_stiffness")}
    pk_d = decoupled["peaks"]["mesh_stiffness"]["per_revolution"]
    mean_c = coupled["mean"]["mesh_stiffness"]
    mean_d = decoupled["mean"]["mesh_stiffness"]
    rel = (mean_c - mean_d) / mean_d
    feedback = coupled["stiffness_feedback_rms"] / coupled["stiffness_variation_rms"]
    smooth = coupled["stiffness_feedback_smooth_rms"] / coupled["stiffness_variation_rms"]
    shift_periods = coupled["jump_shift_mean_s"] * coupled["f_m"]
    dom = coupled["dominant"]
    cands = candidate_frequencies(coupled)
    res = coupled["spectrum"].resolution
    names = {ch: analysis.name_frequency(dom[ch]["freq_hz"], {"f_m": coupled["f_m"]}, cands, tol=0.5 * res)
             if dom[ch]["freq_hz"] else None for ch in ("delta_a", "misalignment")}
    checks = {
        f"Delta a has {claimed} peaks/rev": pk["delta_a"] is not None and abs(pk["delta_a"] - claimed) < 0.5,
        f"theta has {claimed} peaks/rev": pk["misalignment"] is not None and abs(pk["misalignment"] - claimed) < 0.5,
        "coupled k_t lower on average (by > 0.1 %)": rel < -1e-3,
        "coupled k_t has more local peaks per revolution": (pk["mesh_stiffness"] or 0) > (pk_d or 0) + 0.5,
        "coupled k_t less periodic (smooth change > 1 % of the k_t variation, or contact changes "
        "shifted by > 1 % of a mesh period)": smooth > 0.01 or shift_periods > 0.01,
    }
    summary = (
        f"Δa has {fmt(pk['delta_a'], 3)} and θ {fmt(pk['misalignment'], 3)} local peaks per "
        f"revolution (paper: {claimed}); mean k_t coupled {fmt(mean_c, 6)} N/m vs decoupled "
        f"{fmt(mean_d, 6)} N/m ({rel * 100:+.2g} %, paper: coupled lower)"
    )
    findings = [
        f"Peaks are local maxima with a prominence of at least "
        f"{coupled['peaks']['delta_a']['prominence_fraction'] * 100:.0f} % of the signal's range, counted over "
        f"{coupled['peaks']['delta_a']['revolutions']} whole revolutions after the transient "
        f"({coupled['transient_s']:.3g} s, signal.default_transient) and averaged.",
        f"Dominant line of Δa: {fmt(dom['delta_a']['freq_hz'], 6)} Hz = order "
        f"{fmt(dom['delta_a']['order'], 4)} = {names['delta_a'] or 'no simple combination'}; of θ: "
        f"{fmt(dom['misalignment']['freq_hz'], 6)} Hz = order {fmt(dom['misalignment']['order'], 4)} = "
        f"{names['misalignment'] or 'no simple combination'} (f_m is order {coupled['teeth_pinion']}). The number "
        "of local peaks per revolution follows the dominant order, not the tooth number.",
        f"The feedback of Δa and θ changes k_t by {fmt(coupled['stiffness_feedback_rms'], 3)} N/m RMS against the "
        f"nominal k_t(phase) of the same instants, {feedback * 100:.2g} % of the nominal k_t's RMS variation "
        f"({fmt(coupled['stiffness_variation_rms'], 3)} N/m). Of this, the smooth part (changed tooth compliance and "
        f"contact positions) is {fmt(coupled['stiffness_feedback_smooth_rms'], 3)} N/m RMS ({smooth * 100:.2g} %); "
        f"the rest comes from the {coupled['stiffness_jump_sample_fraction'] * 100:.2g} % of the samples that fall "
        "between a nominal and a shifted single/double-contact change, which corresponds to a mean shift of "
        f"{fmt(coupled['jump_shift_mean_s'] * 1e6, 2)} µs per change ({shift_periods * 100:.2g} % of a mesh period). "
        f"Peaks of k_t per revolution: coupled {fmt(pk['mesh_stiffness'], 3)}, decoupled {fmt(pk_d, 3)}.",
        f"The decoupled mean {fmt(mean_d, 7)} N/m equals the nominal table mean "
        f"{fmt(decoupled['nominal_mean_stiffness'], 7)} N/m within the sampling error of a time average of samples "
        f"(Koksma bound: total variation of k_t over a mesh period times the star discrepancy of the sampled "
        f"phases, {fmt(decoupled['mean_stiffness_sampling_error'], 2)} N/m).",
        checks_sentence(checks),
    ]
    rows = [
        ("local peaks per revolution of Δa", claimed, fmt(pk["delta_a"], 4),
         fmt(decoupled["peaks"]["delta_a"]["per_revolution"], 4)),
        ("local peaks per revolution of θ", claimed, fmt(pk["misalignment"], 4),
         fmt(decoupled["peaks"]["misalignment"]["per_revolution"], 4)),
        ("local peaks per revolution of k_t", "more when coupled", fmt(pk["mesh_stiffness"], 4), fmt(pk_d, 4)),
        ("mean k_t [N/m]", "coupled lower", fmt(mean_c, 7), fmt(mean_d, 7)),
        ("RMS Δa [m]", "", fmt(coupled["rms"]["delta_a"]), fmt(decoupled["rms"]["delta_a"])),
        ("RMS θ [rad]", "", fmt(coupled["rms"]["misalignment"]), fmt(decoupled["rms"]["misalignment"])),
    ]
    metrics = {
        "delta_a_peaks_per_rev": pk["delta_a"],
        "misalignment_peaks_per_rev": pk["misalignment"],
        "stiffness_peaks_per_rev_coupled": pk["mesh_stiffness"],
        "stiffness_peaks_per_rev_decoupled": pk_d,
        "mean_stiffness_coupled_n_per_m": mean_c,
        "mean_stiffness_decoupled_n_per_m": mean_d,
        "mean_stiffness_nominal_table_n_per_m": decoupled["nominal_mean_stiffness"],
        "mean_stiffness_sampling_error_n_per_m": decoupled["mean_stiffness_sampling_error"],
        "mean_stiffness_relative_difference": rel,
        "stiffness_feedback_rms_n_per_m": coupled["stiffness_feedback_rms"],
        "stiffness_feedback_fraction": feedback,
        "stiffness_feedback_smooth_fraction": smooth,
        "contact_change_shift_mean_s": coupled["jump_shift_mean_s"],
        "contact_change_shift_mean_periods": shift_periods,
        "delta_a_dominant_order": dom["delta_a"]["order"],
        "misalignment_dominant_order": dom["misalignment"]["order"],
        "delta_a_dominant_line": names["delta_a"],
        "misalignment_dominant_line": names["misalignment"],
        "speed_hz": coupled["speed_hz"],
        "checks": checks,
    }
    return CaseResult(ID, TITLE, paper.get("claim", ""), verdict(list(checks.values())), summary, findings,
                      [Table(f"At f_r1 = {f_r1:g} Hz", ("quantity", "paper", "coupled", "decoupled"), rows)],
                      metrics=metrics)


def render(ctx, outputs, result) -> list[Figure]:
    coupled, decoupled = (outputs[k] for k in needs(ctx))
    f_r1, z1 = coupled["f_r1"], coupled["teeth_pinion"]
    fig, axes = plt.subplots(4, 1, figsize=(9, 10), sharex=True, gridspec_kw={"height_ratios": (1, 1, 1, 0.7)})
    spec = (("delta_a", 1e6, "Δa [µm]"), ("misalignment", 1e6, "θ [µrad]"),
            ("mesh_stiffness", 1e-8, "k$_t$ [10$^8$ N/m]"))
    for ax, (name, scale, label) in zip(axes[:3], spec):
        for run_, style, text in ((decoupled, dict(color="C1", lw=1.0), "decoupled (Sawalhi-type)"),
                                  (coupled, dict(color="C0", lw=0.8, ls="--"), "coupled")):
            ax.plot(run_["one_rev"]["time"] * f_r1, run_["one_rev"][name] * scale, label=text, **style)
        ax.set_ylabel(label)
        ax.grid(alpha=0.3)
        for m in range(1, z1):
            ax.axvline(m / z1, color="0.85", lw=0.5, zorder=0)
    n = min(len(coupled["one_rev"]["time"]), len(decoupled["one_rev"]["time"]))
    dk = coupled["one_rev"]["mesh_stiffness"][:n] - decoupled["one_rev"]["mesh_stiffness"][:n]
    axes[3].plot(coupled["one_rev"]["time"][:n] * f_r1, dk * 1e-6, color="C2", lw=0.8)
    axes[3].set_ylabel("k$_t$ coupled -\ndecoupled [10$^6$ N/m]")
    axes[3].grid(alpha=0.3)
    axes[0].legend(loc="upper right", fontsize=8, framealpha=0.9)
    axes[-1].set_xlabel("input-shaft revolution after the transient [rev] (grey lines: mesh periods)")
    axes[-1].set_xlim(0, 1)
    fig.suptitle(f"One input-shaft revolution at f$_{{r1}}$ = {f_r1:g} Hz "
                 f"(t = {coupled['transient_s']:.3g} ... {coupled['transient_s'] + 1 / f_r1:.3g} s)")
    fig.tight_layout()
    return [Figure(save(fig, ctx.out_dir, "fig6_one_revolution.png"),
                   "Δa, θ and k_t over one input-shaft revolution after the transient, coupled against decoupled.")]
