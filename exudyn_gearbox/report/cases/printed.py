"""Paper case: the printed parameter set against the corrected default set: eigenvalues of each
correction alone, RK4's stability limit, a short Radau run of the printed set."""

from __future__ import annotations

import time as _time

import matplotlib.pyplot as plt
import numpy as np

from exudyn_gearbox.report import paper_values
from exudyn_gearbox.report.cases._common import eigenvalues, fmt, save
from exudyn_gearbox.report.protocol import CaseResult, Figure, Table, Task

ID = "printed"
TITLE = "Printed against default parameters"
PAPER = True
KEY = ("printed",)
DEFAULT = "default (all corrections)"


def run(ctx):
    st = ctx.settings
    return [Task(KEY, run_printed, (st.printed_t_end, st.dt), 2.0 + st.printed_t_end * 700.0)]


def printed_variants(printed, default) -> dict:
    """The printed set, each single correction applied to it, and the default set."""
    from dataclasses import replace

    def bearings_with(src_bearings, **fields):
        return tuple(replace(b, **fields) for b in src_bearings)

    damp = {f: getattr(default.bearings[0], f) for f in ("damping_inner_x", "damping_inner_y", "damping_outer_x",
                                                          "damping_outer_y", "damping_resonator")}
    return {
        "printed": printed,
        "printed + bearing damping 1.8e3": replace(printed, bearings=bearings_with(printed.bearings, **damp)),
        "printed + torsional damping 5": replace(printed, shafts=replace(
            printed.shafts, torsional_damping_input=default.shafts.torsional_damping_input,
            torsional_damping_output=default.shafts.torsional_damping_output)),
        "printed + bearing-4 resonator on y": replace(printed, options=replace(
            printed.options, resonator_directions=printed.options.resonator_directions[:3] + ("y",))),
        DEFAULT: default,
    }


def _variant(p, dt) -> dict:
    from exudyn_gearbox.model.stability import stability_check
    from exudyn_gearbox.model.system import build_system

    entry = {"bearing_damping": p.bearings[0].damping_inner_x, "torsional_damping": p.shafts.torsional_damping_input,
             "resonator_4": p.options.resonator_directions[3]}
    try:
        system = build_system(p)
        entry.update(stability_check(system, dt))
        lam = eigenvalues(system)
        entry["eigenvalues"] = lam
        nz = lam[np.abs(lam) > 1e-6 * np.max(np.abs(lam))]
        entry["min_damping_ratio"] = float(np.min(-nz.real / np.abs(nz)))
        entry["overdamped_count"] = int(np.sum(np.abs(lam.imag) < 1e-9 * np.abs(lam)))
    except Exception as exc:  # noqa: BLE001 - the row says what failed
        entry["error"] = f"{type(exc).__name__}: {exc}"
    return entry


def run_printed(t_end: float, dt: float = 1e-5) -> dict:
    """The shipped printed set against the shipped default: eigenvalues, a short Radau run."""
    from exudyn_gearbox.errors import StiffSystemError
    from exudyn_gearbox.parameters import load_run
    from exudyn_gearbox.simulation import simulate, with_overrides

    printed, default = load_run("printed"), load_run("default")
    start = _time.perf_counter()
    out: dict = {"variants": {name: _variant(p, dt)
                              for name, p in printed_variants(printed.params, default.params).items()},
                 "t_end": t_end, "dt": dt}
    runs = {}
    for label, p in (("printed (radau)", with_overrides(printed, t_end=t_end, dt=dt, method="radau")),
                     ("default (rk4)", with_overrides(default, t_end=t_end, dt=dt, method="rk4"))):
        try:
            t0 = _time.perf_counter()
            r = simulate(p, backend="numpy")
            runs[label] = {"wall_time_s": _time.perf_counter() - t0, "time": r.time.copy(), "a_r1": r["a_r1"].copy(),
                           "y_pin": r["y_pin"].copy(), "steps": r.metadata.get("steps"),
                           "rhs_evaluations": r.metadata.get("rhs_evaluations")}
        except Exception as exc:  # noqa: BLE001
            runs[label] = {"error": f"{type(exc).__name__}: {exc}"}
    try:
        simulate(with_overrides(printed, t_end=dt * 10, dt=dt, method="rk4"))
        out["rk4_refusal"] = None
    except StiffSystemError as exc:
        out["rk4_refusal"] = str(exc)
    except Exception as exc:  # noqa: BLE001
        out["rk4_refusal"] = f"{type(exc).__name__}: {exc}"
    out["runs"] = runs
    out["wall_time_s"] = _time.perf_counter() - start
    return out


def evaluate(ctx, outputs) -> CaseResult:
    pr = outputs[KEY]
    dt = pr["dt"]
    rows = []
    for name, v in pr["variants"].items():
        head = (name, fmt(v["bearing_damping"]), fmt(v["torsional_damping"]), v["resonator_4"])
        if "error" in v:
            rows.append(head + ("error", v["error"], "", "", ""))
            continue
        rows.append(head + (fmt(v["max_abs_eigenvalue"], 4), fmt(v["max_stable_dt"], 3),
                            "yes" if v["stable"] else "no", fmt(v.get("min_damping_ratio"), 3),
                            str(v.get("overdamped_count", ""))))
    runs = pr.get("runs", {})
    pv, dv = pr["variants"].get("printed", {}), pr["variants"].get(DEFAULT, {})
    rad, rk = runs.get("printed (radau)", {}), runs.get("default (rk4)", {})
    summary = (
        f"printed set: max |λ| = {fmt(pv.get('max_abs_eigenvalue'), 3)} 1/s, RK4 needs dt < "
        f"{fmt(pv.get('max_stable_dt'), 3)} s (paper used 1e-5 s); default: {fmt(dv.get('max_abs_eigenvalue'), 3)} "
        f"1/s, dt < {fmt(dv.get('max_stable_dt'), 3)} s; Radau on the printed set took "
        f"{fmt(rad.get('wall_time_s'), 3)} s for {pr['t_end']:.3g} s simulated"
    )
    est_2s = rad.get("wall_time_s", float("nan")) * 2.0 / pr["t_end"] if rad.get("wall_time_s") else None
    findings = [
        "Each correction applied alone to the printed set (rows 2-4) shows which one decides the stiffness: the "
        "torsional damping c_f = 5e5 N m s/rad puts a real eigenvalue near c_f (1/I_f1 + 1/I_pin), and the bearing "
        "damping 1.8e5 N s/m puts real eigenvalues near c/m on the light rings; the bearing-4 resonator direction "
        "does not change the eigenvalue magnitudes. An explicit method is stable only for |λ| dt <= 2.78 (RK4 on the "
        "negative real axis).",
        f"Asked to run the printed set with RK4 at dt = {dt:g} s the numpy backend refuses at once: "
        f"{pr.get('rk4_refusal') or 'no refusal (unexpected)'}",
        f"The implicit Radau solver (scipy, rtol 1e-6) handles the printed set: {pr['t_end']:.3g} s took "
        f"{fmt(rad.get('wall_time_s'), 3)} s wall time ({fmt(rad.get('rhs_evaluations'))} right-hand-side calls), "
        f"against {fmt(rk.get('wall_time_s'), 3)} s for RK4 on the default set; a 2 s run would take about "
        f"{fmt(est_2s, 2)} s. The overdamped printed set responds much more sluggishly (right panel).",
    ]
    table = Table(f"Corrections and the linearised system's eigenvalues (stability of RK4 at dt = {dt:g} s)",
                  ("parameter set", "bearing damping c [N s/m]", "torsional damping c_f [N m s/rad]",
                   "resonator 4 on", "max |λ| [1/s]", "largest stable RK4 dt [s]", f"RK4 stable at {dt:g} s",
                   "smallest damping ratio", "real (overdamped) eigenvalues"), rows, (0, 3, 6))
    metrics = {"variants": {k: {kk: vv for kk, vv in v.items() if kk != "eigenvalues"}
                            for k, v in pr["variants"].items()},
               "radau_wall_time_s": rad.get("wall_time_s"), "radau_t_end_s": pr["t_end"],
               "radau_2s_estimate_s": est_2s, "rk4_refusal": pr.get("rk4_refusal")}
    return CaseResult(ID, TITLE, paper_values.NUMERICS.get("claim", ""),
                      "reproduced" if pv.get("stable") else "not reproduced", summary, findings, [table],
                      metrics=metrics)


def render(ctx, outputs, result) -> list[Figure]:
    pr = outputs[KEY]
    dt = pr["dt"]
    fig, axes = plt.subplots(1, 2, figsize=(10.5, 4.6))
    for name, color, marker in (("printed", "C3", "x"), (DEFAULT, "C0", "o")):
        v = pr["variants"].get(name, {})
        lam = v.get("eigenvalues")
        if lam is None:
            continue
        lam = lam[np.abs(lam) > 1e-6 * np.max(np.abs(lam))]
        zeta = np.clip(-lam.real / np.abs(lam), -0.05, 1.0)
        axes[0].scatter(np.abs(lam), zeta, s=16, marker=marker, color=color, alpha=0.8,
                        label=f"{name}: max |λ| = {v['max_abs_eigenvalue']:.3g} 1/s")
    axes[0].axvline(2.78 / dt, color="k", ls="--", lw=0.9, label=f"RK4 limit |λ| = 2.78 / dt at dt = {dt:g} s")
    axes[0].set_xscale("log")
    axes[0].set_xlim(1e2, 1e10)
    axes[0].set_ylim(-0.05, 1.08)
    axes[0].set_xlabel("|λ| [1/s]")
    axes[0].set_ylabel("damping ratio -Re λ / |λ| [-] (1: real, overdamped)")
    axes[0].grid(alpha=0.3, which="major")
    axes[0].legend(fontsize=7, loc="lower right", framealpha=0.9)
    axes[0].set_title("Eigenvalues of the system linearised at static equilibrium", fontsize=10)
    runs = pr.get("runs", {})
    for label, color, ls in (("default (rk4)", "C0", "-"), ("printed (radau)", "C3", "--")):
        run_ = runs.get(label, {})
        if "time" in run_:
            axes[1].plot(run_["time"] * 1e3, run_["a_r1"], color=color, ls=ls, lw=0.8,
                         label=f"{label}, {run_['wall_time_s']:.3g} s wall")
    axes[1].set_xlabel("time [ms]")
    axes[1].set_ylabel("a$_{r1}$ [m/s$^2$]")
    axes[1].grid(alpha=0.3)
    axes[1].legend(fontsize=8, loc="upper right")
    axes[1].set_title(f"Start-up from the zero state, first {pr['t_end'] * 1e3:.3g} ms", fontsize=10)
    fig.tight_layout()
    return [Figure(save(fig, ctx.out_dir, "printed_vs_default.png"),
                   "Eigenvalues of both sets with RK4's stability limit at 1e-5 s, and a short start-up of both sets.")]
