"""Rigid against beam shafts, and the paper's against the consistent mesh geometry (issue 11).

Runs the report job :func:`exudyn_gearbox.report.shafts_time.run_rigid_vs_beam`: for each of
four variants (default set: rigid shafts; ``flexible``: beam shafts; each with
``gear.mesh_geometry`` "paper" and "consistent"), coupled and decoupled, the paper's case
(30 Hz, 30 N m, RK4 at 1e-5 s, ``--t-end``, default 2 s) on the numpy backend, and prints,
after the start-up transient (25 %, at most 0.5 s): the RMS and mean of Delta a, the static
Delta a, the RMS of theta, the mean of the mesh stiffness, how much the coupled mean stiffness
differs from the decoupled one (the paper's central claim) beside its quasi-static prediction,
and the amplitudes of a_r1 at f_m and 2 f_m.

Usage::

    python validation/shafts_rigid_vs_beam.py [--t-end 2] [--json out.json]
"""

from __future__ import annotations

import argparse
import json

from exudyn_gearbox.report.shafts_time import run_rigid_vs_beam


def main(argv=None) -> dict:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--t-end", type=float, default=2.0)
    parser.add_argument("--json")
    args = parser.parse_args(argv)
    out = run_rigid_vs_beam(args.t_end, 1e-5)
    for label, c in out.items():
        c.pop("spectrum_hz", None)
        c.pop("spectrum_a_r1", None)
        print(f"{label:24s} RMS Delta a {c['rms_delta_a_um']:.4g} um (mean {c['mean_delta_a_um']:.4g}, static "
              f"{c['static_delta_a_um']:.4g}), RMS theta {c['rms_theta_urad']:.4g} urad, mean k "
              f"{c['mean_k_n_per_m']:.5g} N/m, coupled/decoupled - 1 = {c['coupled_minus_decoupled_mean_k_rel']:.3g} "
              f"(quasi-static {c['predicted_rel_change']:.3g}), a_r1 RMS {c['rms_a_r1']:.4g} m/s^2, at f_m "
              f"{c['a_r1_at_fm']:.4g}, at 2 f_m {c['a_r1_at_2fm']:.4g}")
    if args.json:
        with open(args.json, "w") as fh:
            json.dump(out, fh, indent=1)
    return out


if __name__ == "__main__":
    main()
