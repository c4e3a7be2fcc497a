"""Regression cases: short, deterministic runs whose arrays are stored in ``data/``.

These golden arrays pin the code against itself (not against the literature): a change that
moves them must be intended, reviewed and the arrays regenerated with
``python tests/regression/regenerate.py --write`` (which prints the differences first).
"""

from __future__ import annotations

import numpy as np

CHANNELS = ("a_r1", "y_pin", "theta_pin", "delta_a", "misalignment", "mesh_stiffness",
            "mesh_force", "x_p1", "y_p1", "F_y3")
STRIDE = 10  # keep every 10th step (1e-4 s): plenty to detect a change, small files


def run_case(name: str) -> dict[str, np.ndarray]:
    """The arrays of regression case ``name``."""
    from exudyn_gearbox.parameters import load_run
    from exudyn_gearbox.simulation import simulate, with_overrides

    base = load_run("default")
    if name == "mesh_stiffness_table":
        from exudyn_gearbox.model.system import build_system

        table = build_system(base.params).mesh_table
        phase = np.linspace(0.0, 1.0, 400, endpoint=False)
        return {"phase": phase,
                "nominal": table.stiffness(phase),
                "delta_a_20um": table.stiffness(phase, 20e-6, 0.0),
                "delta_a_m30um_theta_1mrad": table.stiffness(phase, -30e-6, 1e-3)}
    if name == "rk4_separation_30hz":
        # issue 12: teeth that separate and meet their back flanks, with ISO 1328-1 class 6
        # errors (runout and pitch deviations from seed 0); the cases above pin the model
        # before it (no separation, no errors)
        params = with_overrides(base, SEPARATION, t_end=0.03)
        channels = CHANNELS + SEPARATION_CHANNELS
    elif name == "rk4_aligned_coupled_30hz":
        # rk4-aligned on the healthy model without separation: no state events, so the event
        # location must leave it to the bit (stored before it was added)
        params = with_overrides(base, t_end=0.03, method="rk4-aligned")
        channels = CHANNELS
    else:
        coupling = {"rk4_coupled_30hz": "full", "rk4_decoupled_30hz": "none"}[name]
        params = with_overrides(base, t_end=0.03, coupling=coupling)
        channels = CHANNELS
    result = simulate(params)
    out = {"time": result.time[::STRIDE]}
    for ch in channels:
        out[ch] = result[ch][::STRIDE]
    return out


SEPARATION = {"gear.backlash": 2e-5, "gear.errors.iso1328_grade": 6}
"""20 um, below e_o = 30 um: the run starts on the back flanks (delta(0) = -e_o), so that the
case covers both flanks and the gap (the sourced backlash, 133 um, is never reached in 0.03 s)."""
SEPARATION_CHANNELS = ("mesh_contact", "mesh_deflection")
CASES = ("mesh_stiffness_table", "rk4_coupled_30hz", "rk4_decoupled_30hz", "rk4_separation_30hz",
         "rk4_aligned_coupled_30hz")
