"""Generic case: the set's potential-energy mesh stiffness against ISO 6336-1 (method B), and
the fixed reference benchmark against ROSS's potential-energy curve of its own 62/62 test pair
(:mod:`exudyn_gearbox.report.mesh_benchmark`, unchanged whatever the set)."""

from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np

from exudyn_gearbox.report.cases._common import checks_sentence, fmt, save, set_pair, verdict
from exudyn_gearbox.report.protocol import CaseResult, Figure, Table

ID = "mesh_stiffness"
TITLE = "Mesh stiffness against ISO 6336-1 and a published potential-energy result"
PAPER = False


def not_applicable(ctx) -> str | None:
    """A planetary stage of constant mesh stiffness has no potential-energy table to compare."""
    stages = getattr(ctx.params, "planetary", ())
    if stages and stages[0].mesh_model != "pem":
        return (f"not run on {ctx.label}: its planetary meshes have constant stiffness (mesh_model = "
                f"{stages[0].mesh_model!r}); the internal-gear table against ISO 6336-1 is docs/mesh_stiffness.md's")
    return None


def run(ctx):
    return []


def evaluate(ctx, outputs) -> CaseResult:
    from exudyn_gearbox.model.system import build_system
    from exudyn_gearbox.physics.iso6336 import iso6336_stiffness
    from exudyn_gearbox.report.mesh_benchmark import compare_with_reference

    params = ctx.params
    gear, of_mesh = set_pair(params)  # a gear train: its first mesh, whose table is the system's mesh_table
    table = build_system(params).mesh_table
    phase = np.linspace(0.0, 2.0, 2001)
    k = table.stiffness(phase)
    pairs = table.contact_pairs(phase)
    iso = iso6336_stiffness(gear)
    summ = table.nominal_summary()
    single = k[pairs == 1]
    k_single_max = float(single.max()) if single.size else float("nan")
    c_single = iso.get("single_stiffness_n_per_m")
    c_mesh = iso.get("mesh_stiffness_n_per_m")
    r_single = k_single_max / c_single if c_single else None
    r_mesh = summ["mean_n_per_m"] / c_mesh if c_mesh else None
    rows = [
        ("mean mesh stiffness [N/m]", fmt(summ["mean_n_per_m"], 5), "c_γ b", fmt(c_mesh, 5), fmt(r_mesh, 3)),
        ("largest single-pair stiffness [N/m]", fmt(k_single_max, 5), "c' b", fmt(c_single, 5), fmt(r_single, 3)),
        ("min / max [N/m]", f"{summ['min_n_per_m']:.4g} / {summ['max_n_per_m']:.4g}", "", "", ""),
    ]
    for key, value in iso.items():
        if key not in ("single_stiffness_n_per_m", "mesh_stiffness_n_per_m") and isinstance(value, (int, float)):
            rows.append((f"ISO: {key}", "", "", fmt(value, 5), ""))
    bench = compare_with_reference()
    ref, geo = bench["reference"], bench["geometry"]
    pair = ref["pair"]
    pair_name = f"{pair['teeth_pinion']}/{pair['teeth_gear']}"
    bench_rows = [(f"{ref['source']}: the reference", fmt(ref["mean_n_per_m"], 5), fmt(ref["min_n_per_m"], 5),
                   fmt(ref["max_n_per_m"], 5), "1", "")]
    for tm, m in bench["models"].items():
        bench_rows.append((f"this project, tooth_model = {tm!r}", fmt(m["mean_n_per_m"], 5), fmt(m["min_n_per_m"], 5),
                           fmt(m["max_n_per_m"], 5), fmt(m["ratio_mean"], 4),
                           f"{m['pointwise_ratio_min']:.4f} – {m['pointwise_ratio_max']:.4f}"))
    tables = [
        Table(f"This pair ({gear.teeth_pinion}/{gear.teeth_gear}{', ' + of_mesh if of_mesh else ''}): "
              "potential-energy table against "
              "ISO 6336-1 (method B)", ("quantity", "model", "ISO symbol", "ISO 6336-1", "model / ISO"), rows, (0, 2)),
        Table(f"Another pair ({pair_name}, ROSS's own test case): this project against ROSS's potential-energy mesh "
              "stiffness", ("curve", "mean [N/m]", "min [N/m]", "max [N/m]", "mean / reference",
                            "pointwise ratio over the cycle"), bench_rows, (0, 5)),
    ]
    ok_iso = r_mesh is not None and 0.5 <= r_mesh <= 2.0 and r_single is not None and 0.5 <= r_single <= 2.0
    checks = {"same order as ISO 6336-1 (ratio in [0.5, 2])": ok_iso}
    checks.update({f"ROSS pair: {name}": ok for name, ok in bench["checks"].items()})
    root = bench["models"]["root"]
    summary = (
        f"mean {summ['mean_n_per_m']:.4g} N/m vs ISO c_γ b {fmt(c_mesh, 4)} N/m (ratio {fmt(r_mesh, 3)}); "
        f"largest single-pair {k_single_max:.4g} N/m vs ISO c' b {fmt(c_single, 4)} N/m (ratio "
        f"{fmt(r_single, 3)}); {pair_name} pair against ROSS: mean ratio {fmt(root['ratio_mean'], 4)}, "
        f"pointwise {fmt(root['pointwise_ratio_min'], 4)}–{fmt(root['pointwise_ratio_max'], 4)}, "
        f"contact ratio {geo['contact_ratio_model']:.6f} vs {geo['contact_ratio_reference']:.6f}"
    )
    findings = [
        "ISO 6336-1 method B gives a single stiffness c' and a mesh stiffness c_γ per unit face width from an "
        "empirical polynomial; it is a design-code estimate, not a potential-energy integral, so agreement in the "
        "order of magnitude (ratio within 0.5-2) is the criterion here.",
        "No paper's tabulated potential-energy values were reachable (docs/mesh_stiffness.md, section 9). The "
        f"published comparison is with ROSS ({ref['citation']}), an independently written potential-energy "
        f"implementation, on the {pair_name} pair of its own test suite (a fixed reference, whatever the report's "
        "set); the stored curve comes from running ROSS (validation/ross_mesh_stiffness_reference.py), after "
        "checking that the run reproduces the values ROSS's test asserts.",
        f"ROSS models {ref['model']}. This project clamps the involute at the root circle (default) or the base "
        "circle; the two bracket a filleted tooth (more and less material at the root), and the ratio to ROSS "
        "stays constant over the cycle, i.e. the contact geometry and the load sharing agree and the difference "
        f"is the fillet's extra compliance ({(root['ratio_mean'] - 1) * 100:.1f} % on the mean).",
        checks_sentence(checks),
    ]
    metrics = {"available": True, "mean_n_per_m": summ["mean_n_per_m"], "single_max_n_per_m": k_single_max,
               "iso6336": iso, "ratio_mean_to_c_gamma": r_mesh, "ratio_single_to_c_prime": r_single,
               "published": {key: value for key, value in bench.items() if key != "curves"}, "checks": checks}
    return CaseResult(ID, TITLE, "the paper computes k_t by the potential-energy method (Eq. 11-25) and gives no "
                      "check; the project checks its table against ISO 6336-1 and a published potential-energy "
                      "implementation on another pair", verdict(list(checks.values())), summary, findings, tables,
                      metrics=metrics, data={"phase": phase, "k": k, "summary": summ, "c_mesh": c_mesh,
                                             "c_single": c_single, "bench": bench})


def render(ctx, outputs, result) -> list[Figure]:
    d = result.data
    phase, k, summ, c_mesh, c_single, bench = (d[n] for n in ("phase", "k", "summary", "c_mesh", "c_single", "bench"))
    gear, _ = set_pair(ctx.params)
    z1, z2 = gear.teeth_pinion, gear.teeth_gear
    fig, ax = plt.subplots(figsize=(8.5, 4.2))
    ax.plot(phase, k * 1e-8, color="C0", lw=1.2, label="potential-energy table (Δa = 0, θ = 0)")
    ax.axhline(summ["mean_n_per_m"] * 1e-8, color="C0", ls=":", lw=1, label=f"its mean {summ['mean_n_per_m']:.4g} N/m")
    if c_mesh:
        ax.axhline(c_mesh * 1e-8, color="C3", ls="--", lw=1, label=f"ISO 6336-1 c$_γ$ b = {c_mesh:.4g} N/m")
    if c_single:
        ax.axhline(c_single * 1e-8, color="C2", ls="--", lw=1, label=f"ISO 6336-1 c' b = {c_single:.4g} N/m")
    ax.set_xlabel("mesh phase [mesh periods]")
    ax.set_ylabel("k$_t$ [10$^8$ N/m]")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, loc="lower right")
    ax.set_ylim(bottom=0)
    ax.set_xlim(0, 2)
    ax.set_title(f"Nominal mesh stiffness of the {z1}/{z2} pair over two mesh periods", fontsize=10)
    fig.tight_layout()
    fig_iso = save(fig, ctx.out_dir, "mesh_stiffness_iso.png")
    ref, curves = bench["reference"], bench["curves"]
    pair = ref["pair"]
    pair_name = f"{pair['teeth_pinion']}/{pair['teeth_gear']}"
    fig, ax = plt.subplots(figsize=(8.5, 4.2))
    ax.plot(curves["phase"], curves["reference"] * 1e-8, color="k", lw=2.2, label=ref["source"])
    styles = {"root": ("C0", "-", "this project, tooth clamped at the root circle (default)"),
              "base": ("C1", "--", "this project, tooth clamped at the base circle (as printed)")}
    for tm, m in bench["models"].items():
        color, ls, label = styles.get(tm, ("C2", "-.", tm))
        ax.plot(curves["phase"], curves[tm] * 1e-8, color=color, ls=ls, lw=1.2,
                label=f"{label}: mean = {m['ratio_mean']:.3f} × ROSS")
    ax.set_xlabel("mesh phase [mesh periods]")
    ax.set_ylabel("k$_t$ [10$^8$ N/m]")
    ax.set_xlim(0, 1)
    ax.set_ylim(bottom=0)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, loc="lower left")
    ax.set_title(f"{pair_name} pair, m = {pair['module'] * 1e3:g} mm, b = {pair['face_width'] * 1e3:g} mm: "
                 "this project against ROSS", fontsize=10)
    fig.tight_layout()
    fig_ross = save(fig, ctx.out_dir, "mesh_stiffness_ross.png")
    return [Figure(fig_iso, "Nominal k_t over two mesh periods against the ISO 6336-1 values."),
            Figure(fig_ross, f"The {pair_name} pair of ROSS's test suite over one mesh period: ROSS (trochoidal "
                   "fillet) against this project's two tooth models.")]
