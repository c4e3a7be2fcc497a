"""Paper case, Fig. 11: the orbit of the bearing-1 outer ring at every speed (axes, irregularity)."""

from __future__ import annotations

import math

import matplotlib.pyplot as plt

from exudyn_gearbox import analysis
from exudyn_gearbox.report import paper_values
from exudyn_gearbox.report.cases._common import checks_sentence, fmt, save, verdict
from exudyn_gearbox.report.cases.speed_runs import speed_runs, speed_tasks
from exudyn_gearbox.report.protocol import CaseResult, Figure, Table

ID = "fig11"
TITLE = "Fig. 11: orbit of the bearing-1 outer ring"
PAPER = True


def run(ctx):
    return speed_tasks(ctx)


def evaluate(ctx, outputs) -> CaseResult:
    runs = speed_runs(ctx, outputs)
    speeds = sorted({s for s, _ in runs})
    table_rows, metrics = [], {}
    for s_hz in speeds:
        run_ = runs[(s_hz, "full")]
        ax_ = run_["orbit_axes"]
        irr = run_["orbit_irregularity"]
        metrics[f"{s_hz:g}"] = {"axis_ratio": ax_["ratio"], "long_axis": ax_["long_axis"],
                                "major_axis_angle_deg": ax_["angle_deg"], "std_x_m": ax_["std_x"],
                                "std_y_m": ax_["std_y"], "irregularity": irr}
        table_rows.append((f"{s_hz:g} Hz", fmt(ax_["std_x"] * 1e6), fmt(ax_["std_y"] * 1e6), fmt(ax_["ratio"], 4),
                           fmt(ax_["angle_deg"], 4), ax_["long_axis"], fmt(irr, 3)))
    long_y = all(m["long_axis"] == "y" for m in metrics.values())
    irr_trend = analysis.classify_trend([metrics[f"{s:g}"]["irregularity"] or 0.0 for s in speeds])
    checks = {"long axis along y at every speed": long_y, "irregularity rises with speed": irr_trend == "rising"}
    ratios = ", ".join(f"{s:g} Hz {fmt(metrics[f'{s:g}']['axis_ratio'], 3)}" for s in speeds)
    summary = f"long axis along {'y' if long_y else 'not always y'}; axis ratio {ratios}; irregularity {irr_trend}"
    findings = [
        "Axes from the principal components of (x_p1, y_p1) about their mean over the whole window after the "
        "transient; the axis ratio is major / minor semi-axis.",
        "Irregularity: RMS of the part of y_p1 that is not periodic with the input-shaft revolution (synchronous "
        "average over whole revolutions removed), divided by the RMS of y_p1 about its mean "
        "(exudyn_gearbox.analysis.synchronous_residual).",
        checks_sentence(checks),
    ]
    table = Table("Orbit axes (coupled)", ("speed", "std x [µm]", "std y [µm]", "axis ratio",
                                           "major-axis angle from x [deg]", "long axis", "irregularity [-]"),
                  table_rows, (0, 5))
    return CaseResult(ID, TITLE, paper_values.FIG11.get("claim", ""), verdict(list(checks.values())), summary,
                      findings, [table], metrics={"orbits": metrics, "checks": checks})


def render(ctx, outputs, result) -> list[Figure]:
    runs = speed_runs(ctx, outputs)
    speeds = sorted({s for s, _ in runs})
    n = len(speeds)
    cols = 2 if n > 1 else 1
    fig, axes = plt.subplots(int(math.ceil(n / cols)), cols, figsize=(9, 4.2 * math.ceil(n / cols)), squeeze=False)
    for a, s_hz in zip(axes.ravel(), speeds):
        run_ = runs[(s_hz, "full")]
        ax_ = run_["orbit_axes"]
        a.plot(run_["orbit"]["x_p1"] * 1e6, run_["orbit"]["y_p1"] * 1e6, lw=0.3, color="C0")
        a.set_aspect("equal", adjustable="datalim")
        a.set_xlabel("x$_{p1}$ [µm]")
        a.set_ylabel("y$_{p1}$ [µm]")
        a.set_title(f"f$_{{r1}}$ = {s_hz:g} Hz: axis ratio {fmt(ax_['ratio'], 3)}, long axis {ax_['long_axis']}",
                    fontsize=9)
        a.grid(alpha=0.3)
    for a in axes.ravel()[n:]:
        a.set_visible(False)
    fig.suptitle("Orbit of the bearing-1 outer ring over the last 5 revolutions (equal axis scales)", fontsize=10)
    fig.tight_layout()
    return [Figure(save(fig, ctx.out_dir, "fig11_orbits.png"),
                   f"Outer-ring orbits at the {n} speeds (coupled).")]
