"""Cracked tooth: single-pair and mesh stiffness against crack depth (prints, writes JSON and a
figure for docs/faults.md).

A root crack on pinion tooth 0 of the default set at nu = 45 deg (and 30, 60, 75 deg for the
depth curve), from 0 to 100 % of the deepest the model represents (crack tip on the centre
line, q_max = h_0 / sin nu; ``exudyn_gearbox.physics.tooth_crack``). The reduced section
depends on the depth and angle only through h_q = h_0 - q sin nu, so at equal fractions of
q_max all angles give the same ratios; in millimetres of depth they differ. Over the two mesh cycles
in which the pair with the cracked tooth is in contact (pair 0, cycles 0 and 1), the mesh
stiffness is the healthy table's k_pair for the other pairs and the cracked table's for pair 0.

Usage::

    python validation/crack_stiffness.py [--out validation/crack_stiffness.json]
        [--figure docs/crack_stiffness.png]
"""

from __future__ import annotations

import argparse
import json
import math
from pathlib import Path

import numpy as np

FRACTIONS = (0.0, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 1.0)
ANGLES_DEG = (30.0, 45.0, 60.0, 75.0)


def mesh_over_contact(healthy, cracked, n_phase: int = 400):
    """(phase over cycles 0 ... 2, k_t healthy, k_t with pair 0 cracked, k_pair of pair 0
    healthy and cracked, NaN where pair 0 is not in contact) [-, N/m]."""
    phase, k_h, k_c, p_h, p_c = [], [], [], [], []
    for cycle in (0, 1):
        for p in np.arange(n_phase) / n_phase:
            ns, kh = healthy.pairs(p)
            nc, kc = cracked.pairs(p)
            mine = ns == cycle           # pair number cycle - n = 0
            phase.append(cycle + p)
            k_h.append(kh.sum())
            k_c.append(np.where(mine, kc, kh).sum())
            p_h.append(kh[mine][0] if mine.any() else math.nan)
            p_c.append(kc[mine][0] if mine.any() else math.nan)
    return tuple(np.array(x) for x in (phase, k_h, k_c, p_h, p_c))


def main(argv=None) -> dict:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--out", default=str(Path(__file__).with_name("crack_stiffness.json")))
    parser.add_argument("--figure", default=str(Path(__file__).parents[1] / "docs" / "crack_stiffness.png"))
    args = parser.parse_args(argv)

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from exudyn_gearbox.files import write_text_atomically
    from exudyn_gearbox.parameters import load_parameters
    from exudyn_gearbox.parameters.core import ToothCrack
    from exudyn_gearbox.physics.mesh_table_build import build_mesh_stiffness_table
    from exudyn_gearbox.physics.tooth_crack import max_crack_depth, root_half_thickness

    params = load_parameters("default")
    g, o = params.gear, params.options
    table = dict(tooth_model=o.tooth_model, tooth_torsion=o.tooth_torsion)
    healthy = build_mesh_stiffness_table(g, **table)
    summary = {"set": "default", "member": "pinion", "h0_m": root_half_thickness(g, "pinion", o.tooth_model),
               "tooth_model": o.tooth_model, "angles": {}}
    fig, (ax_t, ax_d) = plt.subplots(1, 2, figsize=(11, 4.2))
    for angle in ANGLES_DEG:
        q_max = max_crack_depth(g, "pinion", math.radians(angle), o.tooth_model)
        rows = []
        for f in FRACTIONS:
            crack = ToothCrack(member="pinion", tooth=0, depth=f * q_max, angle=math.radians(angle))
            cracked = build_mesh_stiffness_table(g, crack=crack, **table)
            phase, k_h, k_c, p_h, p_c = mesh_over_contact(healthy, cracked)
            ok = np.isfinite(p_h)
            rows.append({"fraction": f, "depth_m": f * q_max,
                         "pair_mean_ratio": float(np.mean(p_c[ok]) / np.mean(p_h[ok])),
                         "pair_min_ratio": float(np.min(p_c[ok] / p_h[ok])),
                         "mesh_mean_ratio": float(np.mean(k_c) / np.mean(k_h)),
                         "mesh_min_ratio": float(np.min(k_c / k_h))})
            if angle == 45.0 and f in (0.0, 0.2, 0.5, 0.8, 1.0):
                ax_t.plot(phase, k_c / 1e6, lw=1.0, label=f"q = {f * 100:.0f} % ({f * q_max * 1e3:.2f} mm)")
        summary["angles"][f"{angle:g}"] = {"q_max_m": q_max, "rows": rows}
        ax_d.plot([r["depth_m"] * 1e3 for r in rows], [r["pair_mean_ratio"] for r in rows], "o-", ms=3,
                  label=f"pair, nu = {angle:g} deg (q_max {q_max * 1e3:.2f} mm)")
        if angle == 45.0:
            ax_d.plot([r["depth_m"] * 1e3 for r in rows], [r["mesh_min_ratio"] for r in rows], "k--",
                      label="mesh, smallest k_t ratio, nu = 45 deg")
    ax_t.set_xlabel("mesh cycles (pair with the cracked tooth in contact in 0 ... 1.71)")
    ax_t.set_ylabel("mesh stiffness k_t [MN/m]")
    ax_t.set_title("k_t while the cracked pair meshes (nu = 45 deg)", fontsize=9)
    ax_t.legend(fontsize=7)
    ax_d.set_xlabel("crack depth q [mm] (each curve ends at q_max = h_0 / sin nu)")
    ax_d.set_ylabel("cracked / healthy stiffness [-]")
    ax_d.set_title("mean single-pair stiffness over its contact; smallest mesh-stiffness ratio", fontsize=9)
    ax_d.grid(alpha=0.3)
    ax_d.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(args.figure, dpi=110)
    for angle, data in summary["angles"].items():
        print(f"nu = {angle} deg, q_max = {data['q_max_m'] * 1e3:.3f} mm")
        for r in data["rows"]:
            print(f"   q {r['fraction'] * 100:5.0f} %  {r['depth_m'] * 1e3:6.3f} mm"
                  f"  pair mean {r['pair_mean_ratio']:.4f}"
                  f"  pair min {r['pair_min_ratio']:.4f}  mesh mean {r['mesh_mean_ratio']:.4f}"
                  f"  mesh min {r['mesh_min_ratio']:.4f}")
    write_text_atomically(args.out, json.dumps(summary, indent=2) + "\n", True, "--out")
    return summary


if __name__ == "__main__":
    main()
