"""Benchmark: the paper's case with beam shafts (``flexible``) against rigid ones (``default``).

Both 30 Hz, 2 s at dt = 1e-5 s, every step stored, numpy backend (compiled RK4 loop); the two
sets are run alternately, each run in a fresh process (``validation/benchmark.py``'s worker),
so that the load of the shared machine affects both alike; medians of ``--repeat`` runs.
Issue 11 asks for at most 2 x the rigid loop time. ``--exudyn`` adds the Exudyn backend
(RK44) for both sets over ``--exudyn-t-end``.

Usage::

    python validation/benchmark_shafts.py [--repeat 3] [--exudyn] [--out validation/benchmark_shafts.json]

The median loop times, each run's loop time and their ratio are printed and written to ``--out``.
"""

from __future__ import annotations

import argparse
import statistics
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from benchmark import _run_worker, write_results  # noqa: E402


def main(argv=None) -> dict:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--t-end", type=float, default=2.0)
    parser.add_argument("--exudyn", action="store_true")
    parser.add_argument("--exudyn-t-end", type=float, default=0.2)
    parser.add_argument("--out", default=str(Path(__file__).with_name("benchmark_shafts.json")))
    args = parser.parse_args(argv)
    for name in ("default", "flexible"):
        _run_worker("numpy", "numba", 0.01, name)  # fill numba's cache
    runs = {"default": [], "flexible": []}
    for _ in range(args.repeat):
        for name in runs:
            runs[name].append(_run_worker("numpy", "numba", args.t_end, name))
    out = {"case": f"30 Hz, {args.t_end} s at 1e-5 s, numpy compiled RK4, alternated runs",
           "repeat": args.repeat}
    for name, rs in runs.items():
        out[name] = {"median_loop_s": statistics.median(r["loop_s"] for r in rs),
                     "median_simulate_s": statistics.median(r["simulate_s"] for r in rs),
                     "runs_loop_s": [r["loop_s"] for r in rs]}
    out["loop_ratio_flexible_to_default"] = out["flexible"]["median_loop_s"] / out["default"]["median_loop_s"]
    if args.exudyn:
        for name in ("default", "flexible"):
            r = _run_worker("exudyn", "-", args.exudyn_t_end, name)
            out[f"exudyn_{name}_us_per_step"] = r["simulate_s"] / r["steps"] * 1e6
    write_results(out, args.out)
    return out


if __name__ == "__main__":
    main()
