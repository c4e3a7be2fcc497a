"""Gear errors and tooth separation: the report case, plus the sideband levels against runout.

Run (about 1 min on this project's machine):

    python validation/gear_errors_study.py [--t-end 1.0]

The expected signatures are stated in :mod:`exudyn_gearbox.report.cases.gear_errors` (before the
numbers); this script runs that case's worker and prints its findings and table, then the
f_m +- f_r1 lines for a pinion runout at the ISO 1328-1 runout tolerance F_rT of classes 6, 7
and 8 (expected: in proportion to the runout, as a phase modulation of index 2 pi e / p_b).
"""

from __future__ import annotations

import argparse

from exudyn_gearbox.parameters import load_run
from exudyn_gearbox.physics.gear_errors import iso1328_tolerances
from exudyn_gearbox.report.cases.gear_errors import evaluate_runs, family, run_gear_errors, run_lines


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--t-end", type=float, default=1.0)
    parser.add_argument("--dt", type=float, default=1e-5)
    args = parser.parse_args()
    setup = load_run("default")
    case = evaluate_runs(run_gear_errors(setup, args.t_end, args.dt))
    print(f"{case.title}: {case.verdict} ({case.summary})")
    for text in case.findings:
        print(f"  {text}")
    table = case.tables[0]
    print("  " + " | ".join(table.header))
    for row in table.rows:
        print("  " + " | ".join(row))
    g = setup.params.gear
    print("pinion runout at the class's F_rT: f_m +- f_r1 and 2 f_m +- f_r1 of a_r1 [m/s^2]")
    for grade in (6, 7, 8):
        runout = iso1328_tolerances(g.module * g.teeth_pinion, g.module, grade)["runout"]
        sb = run_lines(setup, {"gear.errors.runout_pinion": runout}, args.t_end, args.dt)["sidebands"]
        print(f"  class {grade}, F_r = {runout * 1e6:.0f} um: f_m - f_r1 {sb['f_m - f_r1']:.3g}, "
              f"f_m + f_r1 {sb['f_m + f_r1']:.3g}, 2 f_m -+ f_r1 {family(sb, '2 f_m + f_r1'):.3g}")


if __name__ == "__main__":
    main()
