"""Report case: flexible shafts (issue 11, ``docs/shafts.md``).

Everything here is linear or static, so it runs in the report's main process in a few
seconds: the natural frequencies of the rigid (``default``) and beam (``flexible``) models, the
static centre-distance error from the gear centres and from the inner rings with the paper's
and the consistent mesh geometry, a Campbell diagram of the beam model, and the ROSS 2.3.0
MultiRotor comparison of the stored linear
case (``validation/ross_multirotor_reference.py``). The time runs of rigid against beam shafts
come from the report job :func:`exudyn_gearbox.report.shafts_time.run_rigid_vs_beam` (the same
functions as ``validation/shafts_rigid_vs_beam.py``): their RMS of Delta a and theta, the
coupled against the decoupled mean stiffness (the paper's central claim) beside its
quasi-static prediction, and the a_r1 spectra.
"""

from __future__ import annotations

import json
from importlib import resources
from pathlib import Path

from exudyn_gearbox.report.shafts_time import SPECTRUM_MAX_HZ

ROSS_TOLERANCE = 0.02
"""Every mode below 3 kHz within 2 % of ROSS (issue 11)."""
QUASI_STATIC_TOLERANCE = 0.2
"""Allowed relative deviation of the coupled-minus-decoupled mean stiffness from its
quasi-static prediction for the flexible set. The prediction takes Delta a at its static value;
the run's Delta a fluctuates about its mean (RMS about a quarter of the mean for the flexible
set), which shifts the mean of the (curved) k(Delta a) by the order of (RMS / mean)^2, about
6 %, and the dynamic mean of Delta a may differ from the static one by a few per cent."""
PREDICTION_FLOOR = 1e-4
"""Predicted relative stiffness changes below this are not compared (the run's own sampling of
the mesh period, 1e-5 s steps against 1.4 ms, leaves relative differences of this order)."""


def _fmt(x: float, digits: int = 4) -> str:
    return f"{x:.{digits}g}"


def _static(name: str, geometry: str) -> dict:
    """Static Delta a [um] from the gear centres and from the inner-ring means, and theta."""
    from exudyn_gearbox.model.equations import auxiliary_outputs
    from exudyn_gearbox.model.linearization import static_equilibrium
    from exudyn_gearbox.model.system import build_system, centres_angle
    from exudyn_gearbox.parameters import load_parameters, override_parameters
    from exudyn_gearbox.physics.coupling import gear_centre_distance_error

    params = override_parameters(load_parameters(name), {"gear.mesh_geometry": geometry})
    s = build_system(params)
    t, q = static_equilibrium(s)
    x = dict(zip(s.dof_names, q))
    rings = gear_centre_distance_error(
        0.5 * (x["x_s1"] + x["x_s2"]), 0.5 * (x["y_s1"] + x["y_s2"]), 0.5 * (x["x_s3"] + x["x_s4"]),
        0.5 * (x["y_s3"] + x["y_s4"]), s.geometry.center_distance, centres_angle(params, s.geometry))
    aux = auxiliary_outputs(s, t, q, 0 * q)
    return {"delta_a_um": aux["delta_a"] * 1e6, "delta_a_rings_um": float(rings) * 1e6,
            "misalignment_urad": aux["misalignment"] * 1e6}


def ross_comparison() -> dict:
    """This model's modes of the stored ROSS case against ROSS's (frequencies [Hz])."""
    from exudyn_gearbox import modal
    from exudyn_gearbox.model.system import build_system
    from exudyn_gearbox.parameters import load_parameters, override_parameters

    ref = json.loads(resources.files("exudyn_gearbox.report").joinpath(
        "data/ross_multirotor_flexible.json").read_text())
    params = override_parameters(load_parameters(ref["base_set"]), ref["overrides"])
    ours = [m["frequency_hz"] for m in modal.modes(build_system(params))["modes"]
            if m["frequency_hz"] < ref["f_max_hz"]]
    ross = ref["frequency_hz"]
    rel = [a / b - 1 for a, b in zip(ours, ross)] if len(ours) == len(ross) else []
    return {"ross_hz": ross, "model_hz": ours, "rel_diff": rel, "ross_version": ref["ross_version"],
            "max_abs_rel_diff": max(abs(r) for r in rel) if rel else float("nan")}


def plot_spectra(time_runs: dict, path: Path) -> None:
    """a_r1 spectra of the coupled runs, rigid against beam shafts, f_m harmonics marked."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    pairs = (("rigid, paper geometry", "beam, paper geometry"), ("rigid, consistent", "beam, consistent"))
    fig, axes = plt.subplots(2, 1, figsize=(9, 6.5), sharex=True)
    for ax, labels in zip(axes, pairs):
        for label, colour, width in zip(labels[::-1], ("tab:red", "tab:blue"), (0.5, 0.8)):  # rigid on top
            r = time_runs[label]
            ax.semilogy(r["spectrum_hz"], r["spectrum_a_r1"], color=colour, lw=width, label=label)
        f_m = time_runs[labels[0]]["mesh_frequency_hz"]
        for k in range(1, int(SPECTRUM_MAX_HZ // f_m) + 1):
            ax.axvline(k * f_m, color="0.6", lw=0.6, ls="--", zorder=0)
        ax.set_ylabel("a_r1 amplitude [m/s^2]")
        ax.set_ylim(bottom=1e-3)
        ax.legend(loc="upper right", fontsize=8)
        ax.grid(True, which="major", alpha=0.3)
    axes[-1].set_xlabel("frequency [Hz]  (dashed: harmonics of the mesh frequency f_m)")
    axes[-1].set_xlim(0.0, SPECTRUM_MAX_HZ)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def time_run_checks(time_runs: dict) -> dict:
    """The time-run checks, each stated before it is evaluated (docs/shafts.md, section 7)."""
    beam, rigid = time_runs["beam, consistent"], time_runs["rigid, paper geometry"]
    predicted = beam["predicted_rel_change"]
    measured = beam["coupled_minus_decoupled_mean_k_rel"]
    agrees = abs(predicted) > PREDICTION_FLOOR and abs(measured / predicted - 1.0) < QUASI_STATIC_TOLERANCE
    return {
        "beam shafts, consistent geometry: coupled minus decoupled mean stiffness within 20 % of its "
        "quasi-static prediction": bool(agrees),
        "beam shafts: RMS Delta a above the rigid shafts' (paper geometry)":
            bool(time_runs["beam, paper geometry"]["rms_delta_a_um"] > rigid["rms_delta_a_um"]),
    }


def _time_rows(time_runs: dict) -> list:
    rows = []
    for label, r in time_runs.items():
        rows.append((label, f"{_fmt(r['rms_delta_a_um'], 3)} ({_fmt(r['mean_delta_a_um'], 3)})",
                     _fmt(r["static_delta_a_um"], 3), _fmt(r["rms_theta_urad"], 3),
                     _fmt(r["mean_k_n_per_m"], 5), f"{r['coupled_minus_decoupled_mean_k_rel']:+.2e}",
                     f"{r['predicted_rel_change']:+.2e}", _fmt(r["rms_a_r1"], 4),
                     f"{_fmt(r['a_r1_at_fm'], 4)} / {_fmt(r['a_r1_at_2fm'], 3)}"))
    return rows


def case_flexible_shafts(out_dir: Path, time_runs: dict | None = None) -> dict:
    """The report case (same keys as the cases of :mod:`exudyn_gearbox.report.cases`).

    ``time_runs`` is the result of :func:`exudyn_gearbox.report.shafts_time.run_rigid_vs_beam`
    (None: the time-run part is left out).
    """
    from exudyn_gearbox import modal
    from exudyn_gearbox.model.system import build_system
    from exudyn_gearbox.parameters import load_parameters

    title = "Flexible shafts: rigid against beam shafts, consistent mesh geometry, ROSS"
    modes = {name: modal.modes(build_system(load_parameters(name)))["modes"] for name in ("default", "flexible")}
    static = {(name, g): _static(name, g) for name in ("default", "flexible") for g in ("paper", "consistent")}
    ross = ross_comparison()
    campbell = modal.campbell(load_parameters("flexible"), (10.0, 30.0, 50.0, 70.0))
    modal.plot_campbell(campbell, Path(out_dir) / "campbell_flexible.png", max_frequency_hz=3000.0, force=True)
    ok_ross = bool(ross["rel_diff"]) and ross["max_abs_rel_diff"] < ROSS_TOLERANCE
    beam_dominates = static[("flexible", "consistent")]["delta_a_um"] > \
        1.5 * static[("flexible", "consistent")]["delta_a_rings_um"]
    checks = {"ROSS MultiRotor: every mode below 3 kHz within 2 %": ok_ross,
              "beam shafts: Delta a at the gears exceeds that of the rings": bool(beam_dominates)}
    figures = [{"file": "campbell_flexible.png", "caption": "Campbell diagram of the flexible set (beam "
                "shafts): natural frequencies over the input speed, mesh frequency and harmonics (red), "
                "shaft speeds (blue, green)."}]
    if time_runs:
        checks.update(time_run_checks(time_runs))
        plot_spectra(time_runs, Path(out_dir) / "spectra_rigid_vs_beam.png")
        figures.append({"file": "spectra_rigid_vs_beam.png", "caption": "Spectra of a_r1, coupled runs at the "
                        "set's speed: rigid (blue) against beam shafts (red), with the paper's geometry (top) "
                        "and the consistent one (bottom); dashed lines: f_m harmonics."})
    n = 8
    mode_rows = [(str(i + 1), _fmt(modes["default"][i]["frequency_hz"], 5), modes["default"][i]["description"],
                  _fmt(modes["flexible"][i]["frequency_hz"], 5), modes["flexible"][i]["description"])
                 for i in range(n)]
    static_rows = [(f"{'rigid (default)' if name == 'default' else 'beam (flexible)'}, {g}",
                    _fmt(v["delta_a_um"]), _fmt(v["delta_a_rings_um"]), _fmt(v["misalignment_urad"]))
                   for (name, g), v in static.items()]
    ross_rows = [(_fmt(r, 6), _fmt(m, 6), f"{d:+.2e}")
                 for r, m, d in zip(ross["ross_hz"], ross["model_hz"], ross["rel_diff"])]
    tables = [
        {"caption": "Lowest natural frequencies [Hz] at 30 Hz, mesh at its mean (exudyn-gearbox modes)",
         "header": ("mode", "rigid shafts", "description", "beam shafts", "description"),
         "rows": mode_rows, "text_columns": (2, 4)},
        {"caption": "Static equilibrium at 30 N m: centre-distance error from the gear centres and from the "
                    "inner-ring means, misalignment",
         "header": ("model, mesh geometry", "Delta a [um]", "Delta a of the rings [um]", "theta [urad]"),
         "rows": static_rows, "text_columns": (0,)},
        {"caption": f"ROSS {ross['ross_version']} MultiRotor against this model: the flexible set's linear case "
                    "(docs/shafts.md, section 7), modes below 3 kHz",
         "header": ("ROSS [Hz]", "this model [Hz]", "relative difference"), "rows": ross_rows,
         "text_columns": ()},
    ]
    if time_runs:
        tables.append({
            "caption": "Time runs (numpy backend, RK4, after the start-up transient), coupled: RMS (mean) "
                       "and static Delta a, RMS theta, mean mesh stiffness, its relative change against the "
                       "decoupled run (the paper's central claim) and the quasi-static prediction of that "
                       "change, RMS of a_r1 and its amplitudes at f_m and 2 f_m",
            "header": ("variant", "Delta a RMS (mean) [um]", "static Delta a [um]", "theta RMS [urad]",
                       "mean k_t [N/m]", "coupled / decoupled - 1", "quasi-static prediction",
                       "a_r1 RMS [m/s^2]", "a_r1 at f_m / 2 f_m [m/s^2]"),
            "rows": _time_rows(time_runs), "text_columns": (0,)})
    fc = static[("flexible", "consistent")]
    summary = (f"ROSS: {len(ross['rel_diff'])} modes below 3 kHz within {ross['max_abs_rel_diff'] * 100:.2f} %; "
               f"static Delta a with beam shafts and the consistent geometry {fc['delta_a_um']:.3g} um at the gears "
               f"against {fc['delta_a_rings_um']:.3g} um from the rings; with the paper's geometry "
               f"{static[('flexible', 'paper')]['delta_a_um']:.2g} um")
    if time_runs:
        b = time_runs["beam, consistent"]
        summary += (f"; coupled minus decoupled mean stiffness {b['coupled_minus_decoupled_mean_k_rel']:+.2e} with "
                    f"beam shafts and the consistent geometry (quasi-static prediction "
                    f"{b['predicted_rel_change']:+.2e}), "
                    f"{time_runs['rigid, paper geometry']['coupled_minus_decoupled_mean_k_rel']:+.1e} in the paper's "
                    "rigid model")
    findings = [
        "The Timoshenko element converges to the exact pinned-pinned frequencies (tests/unit/test_timoshenko.py; "
        "docs/shafts.md, section 2).",
        "The paper's geometry (line of centres perpendicular to the line of action) has no separating tooth force: "
        "Delta a stays a tenth of a micrometre with rigid and beam shafts alike. Inclined by the pressure angle, "
        "the line of centres gives a static Delta a of several micrometres, most of it shaft bending with beam "
        "shafts.",
        "Time runs (rigid against beam, coupled against decoupled): the last table and the spectra. The "
        "quasi-static prediction of the coupled stiffness change is the mesh-period mean of the stiffness "
        "table at the static Delta a and theta against that at 0: it holds where the shafts isolate the "
        "bearings from the mesh excitation (beam), not with the rigid model's springs, whose large dynamic "
        "bearing forces move the mean Delta a away from its static value in the bearing clearance.",
        "Checks: " + "; ".join(f"{k}: {'yes' if v else 'no'}" for k, v in checks.items()) + ".",
    ]
    verdict = "reproduced" if all(checks.values()) else ("partly" if any(checks.values()) else "not reproduced")
    return {
        "id": "flexible_shafts", "title": title,
        "claim": "issue 11: the centre-distance error that drives the coupling is mostly shaft bending, which the "
                 "rigid model cannot show; the beam model agrees with ROSS's MultiRotor",
        "verdict": verdict, "summary": summary, "findings": findings, "tables": tables,
        "figures": figures,
        "metrics": {"available": True, "modes_hz": {k: [m["frequency_hz"] for m in v] for k, v in modes.items()},
                    "static": {f"{k[0]}:{k[1]}": v for k, v in static.items()}, "ross": ross,
                    "checks": checks,
                    "time_runs": {k: {n: x for n, x in v.items() if not n.startswith("spectrum_")}
                                  for k, v in (time_runs or {}).items()}},
    }
