"""Plot the time-varying mesh stiffness of the paper's gear pair.

Top: the nominal mesh stiffness (Delta a = theta = 0, the decoupled "Sawalhi" baseline)
over two mesh periods, single- and double-contact zones shaded, with curves for
centre-distance errors of +-20 and +-50 um (the contact ratio, hence the zone boundaries,
move with Delta a). Bottom: the relative change k(theta) / k(0) - 1 for a few misalignment
angles (of order theta^2, and positive: the cos^2(theta) factors of Eq. 18-20 outweigh the
extra bending term of Eq. 17).

Usage::

    python examples/plot_mesh_stiffness.py --out DIR

writes ``DIR/mesh_stiffness.png`` (DIR defaults to the current directory).
"""

from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path

import numpy as np


def main(argv: list[str] | None = None) -> Path:
    """Make the figure; returns the path of the PNG written."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default=".", help="output directory (default: current)")
    args = parser.parse_args(argv)

    import matplotlib

    if "MPLBACKEND" not in os.environ:
        matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from exudyn_gearbox.parameters import load_parameters
    from exudyn_gearbox.physics.mesh_table_build import build_mesh_stiffness_table

    params = load_parameters("default")
    gear = params.gear
    table = build_mesh_stiffness_table(gear, delta_a_max=1e-4,
                                       tooth_model=params.options.tooth_model,
                                       tooth_torsion=params.options.tooth_torsion)
    eps = table.geometry.contact_ratio()
    phase = np.linspace(0.0, 2.0, 4001)
    k0 = table.stiffness(phase)
    pairs = table.contact_pairs(phase)

    fig, (ax1, ax2) = plt.subplots(2, 1, figsize=(9.0, 7.5), sharex=True,
                                   gridspec_kw={"height_ratios": [3, 2]})
    double = pairs >= 2
    ax1.fill_between(phase, 0, 1, where=double, transform=ax1.get_xaxis_transform(),
                     color="0.88", step="mid", label="double contact (nominal)")
    ax1.fill_between(phase, 0, 1, where=~double, transform=ax1.get_xaxis_transform(),
                     color="#fff4dc", step="mid", label="single contact (nominal)")
    ax1.plot(phase, k0 / 1e6, color="k", lw=1.6, zorder=5,
             label=rf"nominal, $\Delta a$ = 0 ($\varepsilon_\alpha$ = {eps:.3f})")
    colours = {-50e-6: "tab:blue", -20e-6: "tab:cyan", 20e-6: "tab:orange", 50e-6: "tab:red"}
    for da, colour in colours.items():
        k = table.stiffness(phase, delta_a=da)
        ax1.plot(phase, k / 1e6, color=colour, lw=1.1,
                 label=rf"$\Delta a$ = {da * 1e6:+.0f} um ($\varepsilon_\alpha$ = "
                       rf"{table.geometry.contact_ratio(da):.3f})")
    summary = table.nominal_summary()
    ax1.axhline(summary["mean_n_per_m"] / 1e6, color="k", ls=":", lw=1.0,
                label=f"nominal mean {summary['mean_n_per_m'] / 1e6:.0f} MN/m")
    ax1.set_ylabel("mesh stiffness k [MN/m]")
    ax1.set_ylim(0.0, 1.25 * np.nanmax(k0) / 1e6)
    ax1.set_title(f"Gear pair z1 = {gear.teeth_pinion}, z2 = {gear.teeth_gear}, "
                  f"m = {gear.module * 1e3:g} mm, W = {gear.face_width * 1e3:g} mm "
                  "(potential-energy method)")
    ax1.legend(loc="lower left", fontsize=8, ncol=2, framealpha=0.95)
    ax1.grid(True, alpha=0.3)

    for theta, colour in ((1e-3, "tab:green"), (1e-2, "tab:purple"), (5e-2, "tab:brown")):
        rel = table.stiffness(phase, theta=theta) / k0 - 1.0
        ax2.plot(phase, rel * 1e6, color=colour, lw=1.2,
                 label=rf"$\theta$ = {theta:g} rad")
    ax2.set_yscale("log")   # positive for this model (see the module docstring)
    ax2.set_ylim(1e-2, 1e4)
    ax2.set_ylabel(r"$k(\theta)/k(0) - 1$ [ppm]")
    ax2.set_xlabel("mesh phase [mesh periods]  (0 = a new tooth pair enters contact)")
    ax2.legend(loc="lower left", fontsize=8, ncol=3, framealpha=0.95)
    ax2.grid(True, which="both", alpha=0.3)
    ax2.set_xlim(0.0, 2.0)

    fig.tight_layout()
    out_dir = Path(args.out)
    out_dir.mkdir(parents=True, exist_ok=True)
    path = out_dir / "mesh_stiffness.png"
    fig.savefig(path, dpi=120)
    plt.close(fig)
    print(f"wrote {path}")
    return path


if __name__ == "__main__":
    main(sys.argv[1:])
