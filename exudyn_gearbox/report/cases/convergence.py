"""Generic case: observed convergence orders of plain and mesh-aligned RK4, decoupled and coupled,
at the set's own operating point (zero initial state, numpy backend)."""

from __future__ import annotations

from functools import partial

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.ticker import NullFormatter

from exudyn_gearbox import analysis
from exudyn_gearbox.report.cases._common import checks_sentence, fmt, save, train_skip, verdict
from exudyn_gearbox.report.protocol import CaseResult, Figure, Table

ID = "convergence"
TITLE = "Convergence of the time integration"
PAPER = False
CHANNELS = ("a_r1", "y_pin")
STYLES = {("none", "rk4"): ("C1", "o-"), ("none", "rk4-aligned"): ("C0", "s-"),
          ("full", "rk4"): ("C3", "o--"), ("full", "rk4-aligned"): ("C2", "s--")}
FLOOR = 1e-12


def not_applicable(ctx) -> str | None:
    """Why the case does not run on the report's set: a gear train of several meshes (one
    mesh keeps today's channels and runs rk4-aligned)."""
    if getattr(ctx.params, "planetary", ()):
        return train_skip(ctx, "its reference and half its series are rk4-aligned, which a planetary stage's "
                          "several meshes cannot run, and its signal y_pin is the paper's pinion")
    if len(getattr(ctx.params, "meshes", ())) <= 1:
        return None
    return train_skip(ctx, "its reference and half its series are rk4-aligned, which a train of several meshes "
                      "cannot run (the plan carries one tooth-contact set), and its signal y_pin is the paper's "
                      "pinion")


def run(ctx):
    from exudyn_gearbox.report.protocol import Task

    st = ctx.settings
    ref_dt = st.conv_dts[-1] / st.conv_ref_factor
    sample_dt = st.conv_dts[0]
    tasks = []
    for coupling in st.conv_couplings:
        tasks.append(Task(("conv", coupling, "ref"), run_level,
                          (ctx.run, coupling, "rk4-aligned", ref_dt, st.conv_t_end, sample_dt),
                          st.conv_t_end / ref_dt * 8e-6 + 0.3))
        for method in st.conv_methods:
            for dt in st.conv_dts:
                tasks.append(Task(("conv", coupling, method, dt), run_level,
                                  (ctx.run, coupling, method, dt, st.conv_t_end, sample_dt),
                                  st.conv_t_end / dt * 8e-6 + 0.3))
    return tasks


def run_level(setup, coupling: str, method: str, dt: float, t_end: float, sample_dt: float) -> dict:
    """One level of the run setup ``setup``: a_r1 and y_pin on the common ``sample_dt`` grid
    (``{"error"}`` on failure)."""
    from exudyn_gearbox.simulation import with_overrides
    from exudyn_gearbox.sweep.engine import run_case

    p = with_overrides(setup, t_end=t_end, dt=dt, coupling=coupling, method=method)
    res = run_case(p, CHANNELS, 1.0 / sample_dt, "numpy", reduce=partial(_keep, coupling, method, dt))
    if "error" in res:
        return {"error": res["error"]}
    return res["reduced"] | {"wall_time_s": res["wall_time_s"]}


def _keep(coupling, method, dt, r) -> dict:
    return {"coupling": coupling, "method": method, "dt": float(dt), "time": r.time.copy(),
            **{ch: r[ch].copy() for ch in CHANNELS}}


def convergence_errors(levels: list[dict], reference: dict) -> dict:
    """Max-norm errors of a_r1 and y_pin against the reference, relative to the reference's max."""
    out = {}
    for lv in levels:
        n = min(len(lv["time"]), len(reference["time"]))
        out[lv["dt"]] = {ch: float(np.max(np.abs(lv[ch][:n] - reference[ch][:n])) / np.max(np.abs(reference[ch][:n])))
                         for ch in CHANNELS}
    return out


def _asymptotic(pairwise: list) -> float | None:
    """Mean of the last two available pairwise orders (the finest levels)."""
    vals = [p for p in pairwise if p is not None][-2:]
    return float(np.mean(vals)) if vals else None


def orders(ctx, outputs) -> tuple[dict, dict, list]:
    """(series name -> errors and orders, coupling -> reference dt, table rows)."""
    refs = {k[1]: v for k, v in outputs.items() if k[0] == "conv" and k[2] == "ref"}
    series = {}
    for k, v in outputs.items():
        if k[0] == "conv" and k[2] != "ref":
            series.setdefault((k[1], k[2]), []).append(v)
    rows, out = [], {}
    for key in sorted(series):
        levels = sorted(series[key], key=lambda c: -c["dt"])
        errs = convergence_errors(levels, refs[key[0]])
        dts = [lv["dt"] for lv in levels]
        e = [errs[d]["a_r1"] for d in dts]
        ey = [errs[d]["y_pin"] for d in dts]
        order = analysis.observed_order(dts, e, floor=FLOOR)
        order_y = analysis.observed_order(dts, ey, floor=FLOOR)
        mode = "coupled" if key[0] == "full" else "decoupled"
        out[f"{mode}_{key[1]}"] = {
            "fitted_a_r1": order["fitted"], "pairwise_a_r1": order["pairwise"],
            "asymptotic_a_r1": _asymptotic(order["pairwise"]), "fitted_y_pin": order_y["fitted"],
            "pairwise_y_pin": order_y["pairwise"], "asymptotic_y_pin": _asymptotic(order_y["pairwise"]),
            "dt": dts, "error_a_r1": e, "error_y_pin": ey, "key": key}
        for d, ea, eyv, po, poy in zip(dts, e, ey, [None] + order["pairwise"], [None] + order_y["pairwise"]):
            rows.append((f"{mode}, {key[1]}", f"{d:.4g}", fmt(eyv, 3), fmt(poy, 3), fmt(ea, 3), fmt(po, 3)))
    return out, {k: v["dt"] for k, v in refs.items()}, rows


def evaluate(ctx, outputs) -> CaseResult:
    found, ref_dt, rows = orders(ctx, outputs)

    def o(k, ch="y_pin"):
        return found.get(k, {}).get(f"asymptotic_{ch}")

    plain = [o("decoupled_rk4"), o("coupled_rk4")]
    aligned_d, aligned_c = o("decoupled_rk4-aligned"), o("coupled_rk4-aligned")
    checks = {
        "plain rk4 about first order (y_pin, finest levels < 2)": all(p is not None and p < 2.0 for p in plain),
        "rk4-aligned fourth order, decoupled (y_pin, finest levels > 3.5)": aligned_d is not None and aligned_d > 3.5,
    }
    summary = (f"observed order at the finest levels, y_pin (a_r1): rk4 decoupled {fmt(plain[0], 2)} "
               f"({fmt(o('decoupled_rk4', 'a_r1'), 2)}), coupled {fmt(plain[1], 2)} "
               f"({fmt(o('coupled_rk4', 'a_r1'), 2)}); rk4-aligned decoupled {fmt(aligned_d, 2)} "
               f"({fmt(o('decoupled_rk4-aligned', 'a_r1'), 2)}), coupled {fmt(aligned_c, 2)} "
               f"({fmt(o('coupled_rk4-aligned', 'a_r1'), 2)})")
    findings = [
        f"Numpy backend, zero initial state, {ctx.params.operating.input_speed:g} Hz (the set's operating point); "
        "each level halves the step; the error is the largest difference of y_pin and of a_r1 from the reference on "
        "the coarsest level's time grid, divided by the reference's largest value. The reference for each coupling "
        "mode is rk4-aligned at the finest step shown in the figure title. The order is given at the finest levels "
        "(mean of the last two pairwise orders), where the error is in its asymptotic regime; at coarse steps the "
        "smooth fourth-order error of RK4 dominates both methods, so a straight fit over all levels would mix the "
        "two regimes (fitted slopes are in metrics.json).",
        "Claim checked (docs/model.md, Numerics): fixed-step RK4 straddling the mesh-stiffness jumps is only about "
        "first-order accurate; splitting the steps where the contact set changes (located with the current Δa) "
        "restores fourth order on the displacements.",
        "a_r1 converges more slowly than y_pin with rk4-aligned at the finest steps. It is an acceleration, computed "
        "from forces with non-smooth terms besides the mesh jumps: the balls entering and leaving contact (clearance, "
        "load-deflection exponent 1.5), which the alignment does not treat. In a check while writing this case "
        "(default set, decoupled, dt = 1.25e-6 s) the largest a_r1 error fell at mesh phase 0.21, away from both "
        "mesh jumps, at the time where the errors of the bearing-1 force and of the outer-ring motion peak.",
        checks_sentence(checks),
    ]
    metrics = {
        "orders": {k: {"y_pin": v["asymptotic_y_pin"], "a_r1": v["asymptotic_a_r1"],
                       "y_pin_fitted": v["fitted_y_pin"], "a_r1_fitted": v["fitted_a_r1"]}
                   for k, v in found.items()},
        "details": {k: {kk: vv for kk, vv in v.items() if kk != "key"} for k, v in found.items()},
        "reference_dt": ref_dt, "checks": checks}
    return CaseResult(ID, TITLE, "the paper gives no accuracy statement for its fixed-step Runge-Kutta run; the "
                      "project claims first order for plain RK4 across the stiffness jumps and fourth order for "
                      "mesh-aligned steps (decoupled)", verdict(list(checks.values())), summary, findings,
                      [Table("Errors and pairwise orders (the order of a level is taken with the next coarser one)",
                             ("series", "dt [s]", "error y_pin", "order", "error a_r1", "order"), rows)],
                      metrics=metrics)


def render(ctx, outputs, result) -> list[Figure]:
    found, ref_dt, _ = orders(ctx, outputs)
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.8), sharex=True)
    all_dts = []
    for name, v in found.items():
        color, style = STYLES.get(v["key"], ("k", "o-"))
        label = name.replace("_", ", ", 1)
        all_dts += v["dt"]
        for a_, vals, o_ in ((axes[0], v["error_y_pin"], v["asymptotic_y_pin"]),
                             (axes[1], v["error_a_r1"], v["asymptotic_a_r1"])):
            a_.loglog(v["dt"], np.maximum(vals, FLOOR), style, color=color,
                      label=f"{label}: order {fmt(o_, 2)} (finest levels)")
    t_end = ctx.settings.conv_t_end
    if all_dts:
        h = np.array(sorted(set(all_dts)))
        for a_, key in ((axes[0], "error_y_pin"), (axes[1], "error_a_r1")):
            top = max(max(v[key]) for v in found.values())
            a_.loglog(h, top * (h / h.max()) ** 1, ":", color="0.5", lw=1, label="slope 1")
            a_.loglog(h, top * 0.1 * (h / h.max()) ** 4, "-.", color="0.5", lw=1, label="slope 4")
    for a_, what, text in ((axes[0], "y$_{pin}$", "pinion displacement"), (axes[1], "a$_{r1}$", "the paper's signal")):
        if all_dts:
            ticks = sorted(set(all_dts))
            a_.set_xticks(ticks)
            a_.set_xticklabels([f"{t:.3g}" for t in ticks], fontsize=8)
            a_.xaxis.set_minor_formatter(NullFormatter())
        a_.set_xlabel("step dt [s]")
        a_.set_ylabel(f"max |{what} - reference| / max |reference| [-]")
        a_.grid(alpha=0.3, which="both")
        a_.legend(fontsize=7, loc="lower right")
        a_.set_title(f"{what} ({text})", fontsize=10)
    fig.suptitle(f"Convergence over {t_end:.3g} s at {ctx.params.operating.input_speed:g} Hz from the zero state; "
                 f"reference rk4-aligned at dt = {min(ref_dt.values()) if ref_dt else 0:.3g} s", fontsize=10)
    fig.tight_layout()
    return [Figure(save(fig, ctx.out_dir, "convergence.png"),
                   "Error against step, log-log, with slopes 1 and 4 for reference.")]
