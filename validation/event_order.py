"""Convergence order of rk4 and rk4-aligned across state events and spall edges.

rk4-aligned locates the state events of separating teeth (a pair's deflection crossing 0 or
minus the backlash, the clipped force reaching 0) and the edges of a spall (a ball entering or
leaving it), and takes each sub-step with the switch states frozen (``docs/model.md`` section 8,
``docs/faults.md``). This script measures what that buys: for each case it runs both methods
at the steps ``DTS`` from the zero state to ``T_END`` and compares the state at ``T_END`` with a
rk4-aligned run at the finest step / ``REFERENCE_DIVISOR``. The observed order between two
steps is log2(e(dt) / e(dt / 2)).

    python validation/event_order.py            # writes validation/event_order.json (a few min)

Cases: the default set with ``gear.contact_loss = true``; with ``gear.backlash = 2e-5`` (the
regression case's gap, below e_o, so that the teeth also meet their back flanks); an outer-race
spall on bearing 1 (1 mm x 5 um, in the load zone, e_m = 1 um as in the fault-signature runs:
``fault_signatures.fault_parameters``), rectangular and half-sine, with the healthy set at
e_m = 1 um as their control; the healthy default set (no switches: both methods as before);
and the mesh cases and the healthy one with linear bearings (:data:`LINEAR_BEARINGS`).
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

DTS = (2e-5, 1e-5, 5e-6, 2.5e-6, 1.25e-6)
"""Steps [s]; a step the stability check refuses is left out."""
REFERENCE_DIVISOR = 8
T_END = 0.03
"""Fixed time of the comparison [s]: 41 mesh periods at 30 Hz, two or three ball passes over
an outer-race spall."""
CHANNELS = ("y_pin", "theta_pin", "y_p1")
"""Channels whose value at T_END is compared: pinion y [m] and rotation [rad], bearing 1's
outer ring y [m] (next to the spall)."""


def case_parameters(name: str, t_end: float = T_END):
    """Run setup of case ``name`` (see the module docstring)."""
    from exudyn_gearbox.report.fault_signatures import fault_parameters
    from exudyn_gearbox.parameters import load_run
    from exudyn_gearbox.simulation import with_overrides

    base = load_run("default")
    if name.endswith(LINEAR_SUFFIX):
        return with_overrides(case_parameters(name[:-len(LINEAR_SUFFIX)], t_end), LINEAR_BEARINGS)
    if name == "healthy":
        return with_overrides(base, t_end=t_end)
    if name == "healthy_e_m_1um":
        return with_overrides(base, {"gear.te_amplitude": 1e-6}, t_end=t_end)
    if name == "contact_loss":
        return with_overrides(base, {"gear.contact_loss": True}, t_end=t_end)
    if name == "backlash":
        return with_overrides(base, {"gear.backlash": 2e-5}, t_end=t_end)
    if name in ("outer_rectangular", "outer_half_sine"):
        return fault_parameters(base, "outer", t_end=t_end, profile=name.split("_", 1)[1])
    raise ValueError(f"case {name!r}: expected one of {CASES}")


LINEAR_SUFFIX = "_linear_bearings"
LINEAR_BEARINGS = {f"bearings.{j}.{key}": value for j in (1, 2, 3, 4) for key, value in
                   (("model", "linear"), ("linear_stiffness", 2e8), ("linear_damping", 200.0))}
"""Linear springs in place of the ball contacts (an assumed stand-in, 2e8 N/m and 200 N s/m):
the Hertz contact of a ball that enters or leaves the load zone is a switch rk4-aligned does
not locate (force ~ eps^1.5), and these cases measure the mesh's events without it."""
CASES = ("contact_loss", "contact_loss" + LINEAR_SUFFIX, "backlash", "backlash" + LINEAR_SUFFIX,
         "outer_rectangular", "outer_half_sine", "healthy_e_m_1um", "healthy", "healthy" + LINEAR_SUFFIX)


def end_state(setup, method: str, dt: float) -> dict | None:
    """{channel: value at t_end} of one run of the run setup ``setup`` with ``method`` and
    ``dt`` [s], and its switch statistics; None if refused."""
    from exudyn_gearbox.backends import numpy_backend
    from exudyn_gearbox.errors import StiffSystemError
    from exudyn_gearbox.model.system import build_system
    from exudyn_gearbox.simulation import with_overrides

    try:
        run = with_overrides(setup, dt=dt, method=method)
        r = numpy_backend.simulate(build_system(run.params, duration=run.solver.t_end), run.solver)
    except StiffSystemError:
        return None
    out = {ch: float(r[ch][-1]) for ch in CHANNELS}
    out["t_end"] = float(r.time[-1])
    out["teeth_apart_fraction"] = float(np.mean(r["mesh_contact"] == 0.0))
    out["back_flank_fraction"] = float(np.mean(r["mesh_contact"] < 0.0))
    out["wall_s"] = float(r.metadata.get("wall_time_s", math.nan))
    return out


def study(name: str, dts=DTS, t_end: float = T_END) -> dict:
    """Errors at t_end against the fine rk4-aligned reference, and observed orders."""
    setup = case_parameters(name, t_end)
    ref_dt = min(dts) / REFERENCE_DIVISOR
    ref = end_state(setup, "rk4-aligned", ref_dt)
    rows = {}
    for method in ("rk4", "rk4-aligned"):
        errors = {ch: [] for ch in CHANNELS}
        used = []
        for dt in dts:
            run = end_state(setup, method, dt)
            if run is None:
                continue
            assert abs(run["t_end"] - ref["t_end"]) < 1e-12
            used.append(dt)
            for ch in CHANNELS:
                errors[ch].append(abs(run[ch] - ref[ch]))
        orders = {ch: [float(math.log2(e[i] / e[i + 1])) if e[i + 1] > 0 else math.inf
                       for i in range(len(e) - 1)] for ch, e in errors.items()}
        rows[method] = {"dt_s": used, "error": errors, "order": orders}
    return {"t_end_s": t_end, "reference_dt_s": ref_dt, "reference": ref, "methods": rows}


def table(results: dict, channel: str = "y_pin") -> str:
    """Markdown table of the errors (and observed orders) of ``channel``."""
    lines = []
    for name, res in results.items():
        for method, row in res["methods"].items():
            cells = [f"{e:.2g}" for e in row["error"][channel]]
            orders = ", ".join(f"{o:.1f}" for o in row["order"][channel])
            lines.append(f"| {name} | {method} | {' / '.join(cells)} | {orders} |")
    dts = next(iter(results.values()))["methods"]["rk4"]["dt_s"]
    head = (f"| case | method | error of {channel} at t = {T_END} s, dt = "
            f"{' / '.join(f'{d:g}' for d in dts)} s | observed orders |\n|---|---|---|---|")
    return head + "\n" + "\n".join(lines)


def main(argv=None) -> dict:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--case", action="append", choices=CASES, help="only this case (repeatable)")
    parser.add_argument("--out", default=str(Path(__file__).with_name("event_order.json")))
    args = parser.parse_args(argv)
    results = {name: study(name) for name in (args.case or CASES)}
    Path(args.out).write_text(json.dumps(results, indent=1) + "\n")
    for ch in CHANNELS:
        print(table(results, ch))
        print()
    return results


if __name__ == "__main__":
    main()
