"""The speed runs shared by the spectra, Fig. 6, Tables 3/4 and Fig. 11 cases.

One run per speed and coupling (``("speed", f_r1, "full" | "none")``) and a mesh-aligned
coupled run per speed (``("aligned", f_r1)``), each simulated by
:func:`exudyn_gearbox.sweep.engine.run_case` and reduced in the worker (:func:`reduce_speed_run`)
to the numbers and short arrays the cases need.
"""

from __future__ import annotations

from functools import partial

import numpy as np

from exudyn_gearbox import analysis
from exudyn_gearbox.report.cases._common import SIGNAL, truncate
from exudyn_gearbox.report.protocol import Task
from exudyn_gearbox.signal import default_transient

SPEC_MESH_HARMONICS = 80 / 23
"""The spectra a worker returns reach 3.48 f_m: the 80 orders of the paper's z1 = 23, short of
the subharmonic line 7 f_m / 2 (which would otherwise enter the strongest-lines table at the
band's edge)."""


def speed_tasks(ctx, aligned: bool = False) -> list[Task]:
    """The runs at every speed, coupled and decoupled (and mesh-aligned coupled with ``aligned``)."""
    st = ctx.settings
    tasks = []
    for speed in ctx.speeds:
        for coupling in ("full", "none"):
            tasks.append(Task(("speed", speed, coupling), run_speed, (ctx.run, speed, coupling, st.t_end, st.dt),
                              st.t_end * (3.0 if coupling == "full" else 1.5) + 0.5))
        if aligned:
            tasks.append(Task(("aligned", speed), run_speed,
                              (ctx.run, speed, "full", st.t_end, st.dt, "rk4-aligned"), st.t_end * 4.0 + 0.5))
    return tasks


def speed_runs(ctx, outputs) -> dict:
    """(f_r1, coupling) -> reduced run, of the runs in ``outputs``."""
    return {(s, c): outputs[("speed", s, c)] for s in ctx.speeds for c in ("full", "none")
            if ("speed", s, c) in outputs}


def speed_keys(ctx) -> list[tuple]:
    return [("speed", s, c) for s in ctx.speeds for c in ("full", "none")]


def run_speed(setup, speed_hz: float, coupling: str, t_end: float, dt: float, method: str = "rk4") -> dict:
    """One operating point of the run setup ``setup``, simulated and reduced in the worker
    (``{"error"}`` on failure)."""
    from exudyn_gearbox.simulation import with_overrides
    from exudyn_gearbox.sweep.engine import run_case

    p = with_overrides(setup, speed_hz=speed_hz, t_end=t_end, dt=dt, coupling=coupling, method=method)
    res = run_case(p, None, None, "numpy", reduce=partial(reduce_speed_run, p))
    if "error" in res:
        return {"error": res["error"]}
    return res["reduced"] | {"wall_time_s": res["wall_time_s"]}


def reduce_speed_run(p, r) -> dict:
    """What Fig. 6/8/10/11 and Tables 3/4 need of the run ``r`` of the run setup ``p``."""
    from exudyn_gearbox.model.system import build_system

    system = build_system(p.params, duration=p.solver.t_end)
    t0 = default_transient(float(r.time[-1]))
    f_r1 = system.input_speed
    f_m = system.mesh_frequency
    rev = 1.0 / f_r1
    keep = r.time >= t0 - 1e-12
    k = r["mesh_stiffness"][keep]
    k_nominal = system.mesh_table.stiffness(r["mesh_phase"][keep])
    # Koksma's inequality: |time average - phase average| <= V(k) D*, with V the total variation
    # of k over one mesh period (wrap included) and D* the star discrepancy of the sampled phases
    grid = np.linspace(0.0, 1.0, 20001)
    k_grid = system.mesh_table.stiffness(grid)
    variation = float(np.sum(np.abs(np.diff(k_grid))) + abs(k_grid[0] - k_grid[-1]))
    sampling_error = variation * analysis.star_discrepancy(r["mesh_phase"][keep])
    k_var = float(np.sqrt(np.mean((k_nominal - k_nominal.mean()) ** 2)))
    # k - k_nominal(phase): a smooth part, and isolated samples that lie between a nominal
    # and a shifted single/double-contact change (where the two differ by a whole jump)
    diff = k - k_nominal
    spikes = np.abs(diff) > 0.25 * float(k_nominal.max() - k_nominal.min())
    smooth_rms = float(np.sqrt(np.mean(diff[~spikes] ** 2))) if (~spikes).any() else 0.0
    spike_fraction = float(np.mean(spikes))
    one = (r.time >= t0 - 1e-12) & (r.time <= t0 + rev + 1e-12)
    orb = r.time >= max(t0, float(r.time[-1]) - 5 * rev) - 1e-12
    return {
        "speed_hz": float(p.params.operating.input_speed),
        "coupling": p.params.options.coupling,
        "method": p.solver.method,
        "t_end": float(p.solver.t_end),
        "dt": float(p.solver.dt),
        "transient_s": t0,
        "f_r1": f_r1,
        "f_r2": system.output_speed,
        "f_m": f_m,
        "teeth_pinion": p.params.gear.teeth_pinion,
        "bearing_frequencies": system.bearing_frequencies(),
        "bearing_shaft_speeds_hz": [c.info["shaft_speed_hz"] for c in system.bearing_components],
        "nominal_mean_stiffness": float(system.mesh_table.nominal_summary()["mean_n_per_m"]),
        "rms": {name: r.rms(name, t0) for name in ("delta_a", "misalignment", SIGNAL)},
        "mean": {name: float(r[name][keep].mean())
                 for name in ("delta_a", "misalignment", "mesh_stiffness", "mesh_force")},
        "mean_stiffness_sampling_error": sampling_error,
        "stiffness_feedback_rms": float(np.sqrt(np.mean(diff**2))),
        "stiffness_feedback_smooth_rms": smooth_rms,
        "stiffness_jump_sample_fraction": spike_fraction,
        "jump_shift_mean_s": spike_fraction / (2.0 * f_m),
        "stiffness_variation_rms": k_var,
        "peaks": {name: analysis.local_peaks_per_revolution(r.time, r[name], rev, t0)
                  for name in ("delta_a", "misalignment", "mesh_stiffness")},
        "dominant": {name: analysis.dominant_order(r.spectrum(name, t_start=t0))
                     for name in ("delta_a", "misalignment")},
        "orbit_axes": analysis.orbit_axes(r["x_p1"][keep], r["y_p1"][keep]),
        "orbit_irregularity": analysis.synchronous_residual(r.time, r["y_p1"], rev, t0),
        "one_rev": {"time": r.time[one] - t0,
                    **{n: r[n][one].copy() for n in ("delta_a", "misalignment", "mesh_stiffness")}},
        "segment": {"time": r.time[one] - t0, SIGNAL: r[SIGNAL][one].copy()},
        "orbit": {"x_p1": r["x_p1"][orb].copy(), "y_p1": r["y_p1"][orb].copy()},
        "spectrum": truncate(r.spectrum(SIGNAL, t_start=t0), SPEC_MESH_HARMONICS * f_m),
    }
