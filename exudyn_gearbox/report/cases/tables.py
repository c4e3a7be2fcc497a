"""Paper case, Tables 3 and 4: RMS of Delta a and theta and line amplitudes of a_r1 over speed,
their trends against the trends the paper states."""

from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.ticker import FuncFormatter, NullFormatter

from exudyn_gearbox import analysis
from exudyn_gearbox.report import paper_values
from exudyn_gearbox.report.cases._common import SIGNAL_BEARING, fmt, save
from exudyn_gearbox.report.cases.speed_runs import speed_runs, speed_tasks
from exudyn_gearbox.report.protocol import CaseResult, Figure, Table

ID = "tables"
TITLE = "Tables 3 and 4: RMS and line amplitudes over speed"
PAPER = True
PRIMARY = ("delta_a", "misalignment", "fm", "2fm", "fo1", "2fo1")
LABELS = {"delta_a": "RMS Δa [m]", "misalignment": "RMS θ [rad]", "fm": "a_r1 at f_m [m/s²]",
          "2fm": "a_r1 at 2 f_m [m/s²]", "fo1": "a_r1 at BPFO 1 [m/s²]", "2fo1": "a_r1 at 2 BPFO 1 [m/s²]",
          "ftf": "a_r1 at FTF 1 (Eq. 7) [m/s²]", "2ftf": "a_r1 at 2 FTF 1 [m/s²]"}
SHORT = {"delta_a": "RMS Δa", "misalignment": "RMS θ", "fm": "f_m line", "2fm": "2 f_m line",
         "fo1": "BPFO 1 line", "2fo1": "2 BPFO 1 line"}


def run(ctx):
    return speed_tasks(ctx)


def _magnitude_text(model: dict, paper: dict) -> str:
    """How the model's f_m amplitude at the lowest speed compares with the printed Table 4 value."""
    pm = paper.get("fm")
    if not pm or not model.get("fm") or not pm[0]:
        return ""
    ratio = model["fm"][0] / pm[0]
    if 0.3 <= ratio <= 3.0:
        return (f"At the lowest speed the model's f_m amplitude is {ratio:.2g} times the printed value: the same "
                "order of magnitude if Table 4 is in m/s^2.")
    return (f"At the lowest speed the model's f_m amplitude is {ratio:.3g} times the printed value, so the printed "
            "numbers cannot be m/s^2 of the same signal with these parameters (or the paper's model differs in "
            "amplitude); magnitudes are not compared.")


def series(ctx, outputs):
    """(speeds, Table 3 entries, Table 4 entries, model series, paper series)."""
    runs = speed_runs(ctx, outputs)
    speeds = sorted({s for s, _ in runs})
    t3, t4 = {}, {}
    for s_hz in speeds:
        run_ = runs[(s_hz, "full")]
        spec = run_["spectrum"]
        bf = run_["bearing_frequencies"][SIGNAL_BEARING]
        t3[f"{s_hz:g}"] = {"delta_a_rms": run_["rms"]["delta_a"], "misalignment_rms": run_["rms"]["misalignment"]}

        def amp(f, spec=spec):
            return analysis.line_amplitude(spec, f)["amplitude"]

        t4[f"{s_hz:g}"] = {"fm": amp(run_["f_m"]), "2fm": amp(2 * run_["f_m"]), "bearing": amp(bf["bpfo"]),
                           "2bearing": amp(2 * bf["bpfo"]), "ftf": amp(bf["ftf"]), "2ftf": amp(2 * bf["ftf"]),
                           "bearing_line": "BPFO of bearing 1", "bpfo_hz": bf["bpfo"], "ftf_hz": bf["ftf"]}
    col = {"delta_a": (t3, "delta_a_rms"), "misalignment": (t3, "misalignment_rms"), "fm": (t4, "fm"),
           "2fm": (t4, "2fm"), "fo1": (t4, "bearing"), "2fo1": (t4, "2bearing"), "ftf": (t4, "ftf"),
           "2ftf": (t4, "2ftf")}
    model = {k: [t[f"{s:g}"][c] for s in speeds] for k, (t, c) in col.items()}
    t3p, t4p = paper_values.TABLE3, paper_values.TABLE4
    paper = {k: t3p.get(k) for k in ("delta_a", "misalignment")}
    paper.update({k: t4p.get(k) for k in ("fm", "2fm", "fo1", "2fo1")})
    paper["ftf"], paper["2ftf"] = t4p.get("fo1"), t4p.get("2fo1")
    return speeds, t3, t4, model, paper


def evaluate(ctx, outputs) -> CaseResult:
    speeds, t3, t4, model_series, paper_series = series(ctx, outputs)
    trends = paper_values.CLAIMED_TRENDS
    claimed = dict(trends)
    claimed["ftf"], claimed["2ftf"] = trends.get("fo1"), trends.get("2fo1")
    trend_rows, agree = [], {}
    for key in ("delta_a", "misalignment", "fm", "2fm", "fo1", "2fo1", "ftf", "2ftf"):
        mt = analysis.classify_trend(model_series[key])
        pt = claimed.get(key)
        agree[key] = pt is not None and mt == pt
        trend_rows.append([LABELS[key]] + [fmt(v) for v in model_series[key]]
                          + ["; ".join(fmt(v) for v in paper_series[key]) if paper_series[key] else "n/a",
                             mt, pt or "n/a", "yes" if agree[key] else "no"])
    n_agree = sum(agree[k] for k in PRIMARY)
    verdict = "reproduced" if n_agree == len(PRIMARY) else ("partly" if n_agree else "not reproduced")
    summary = f"{n_agree} of 6 claimed trends agree: " + ", ".join(
        f"{SHORT[k]} {analysis.classify_trend(model_series[k])}"
        f" ({'agrees' if agree[k] else 'paper: ' + str(claimed.get(k))})" for k in PRIMARY)
    findings = [
        "Table 3 is printed with the unit m/s^2 for a distance and an angle, which cannot be right; its true unit is "
        "not stated, so only the trends are compared. The model's values are in m and rad (RMS about zero, after the "
        "transient). Table 4 prints no unit; the model's amplitudes are m/s^2, window-corrected line amplitudes of the "
        "Hann spectrum (exudyn_gearbox.analysis.line_amplitude). " + _magnitude_text(model_series, paper_series),
        "The paper's 'f_o1' is its Eq. 7 frequency, the cage frequency FTF. The bearing line compared here is BPFO of "
        "bearing 1 (a healthy bearing's varying compliance shows at BPFO); the FTF rows give what Eq. 7 computes.",
        "Trend: all steps up (each more than 0.5 % of the largest value) is rising, all down falling, otherwise mixed.",
    ]
    n = len(speeds)
    header = (["quantity"] + [f"{s:g} Hz" for s in speeds]
              + ["paper (30/40/50/60 Hz)", "model trend", "paper trend", "agree"])
    metrics = {"table3": t3, "table4": t4, "trends_agree": agree,
               "trends_model": {k: analysis.classify_trend(v) for k, v in model_series.items()}}
    return CaseResult(ID, TITLE, "with rising speed the RMS of Δa and θ rises (Table 3); the f_m line and the "
                      "bearing line f_o1 rise, 2 f_m and 2 f_o1 fall (Table 4)", verdict, summary, findings,
                      [Table("Coupled model at each speed, beside the printed numbers", tuple(header), trend_rows,
                             (0, n + 1, n + 2, n + 3, n + 4))], metrics=metrics)


def render(ctx, outputs, result) -> list[Figure]:
    speeds, _, _, model_series, paper_series = series(ctx, outputs)
    fig, axes = plt.subplots(2, 3, figsize=(10, 6))
    for a, key in zip(axes.ravel(), PRIMARY):
        mv = np.array(model_series[key], float)
        a.plot(speeds, mv / mv[0] if mv[0] else mv, "o-", color="C0", label="model (coupled)")
        if paper_series[key]:
            pv = np.array(paper_series[key], float)
            a.plot(speeds, pv / pv[0], "s--", color="C3", label="paper (printed)")
        a.set_yscale("log")
        plain = FuncFormatter(lambda v, _pos: f"{v:g}")
        a.yaxis.set_major_formatter(plain)
        lo, hi = a.get_ylim()
        # label the minor ticks only when the axis spans less than a decade
        a.yaxis.set_minor_formatter(plain if hi / lo < 10 else NullFormatter())
        a.tick_params(axis="y", which="minor", labelsize=7)
        a.set_title(LABELS[key].replace("[m/s²]", "").replace("[m]", "").replace("[rad]", ""), fontsize=9)
        a.set_xlabel("f$_{r1}$ [Hz]")
        a.set_ylabel(f"relative to {speeds[0]:g} Hz [-]")
        a.grid(alpha=0.3)
        a.set_xticks(speeds)
    axes[0, 0].legend(fontsize=8)
    fig.suptitle("Trends over speed, each series divided by its value at the lowest speed, log scale "
                 "(the bearing line is BPFO 1)", fontsize=10)
    fig.tight_layout()
    return [Figure(save(fig, ctx.out_dir, "tables_trends.png"),
                   "Trends of the model and of the paper over speed, normalised.")]
